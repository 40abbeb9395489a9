//! A triangle mesh that changes under the four local operations of
//! isotropic remeshing (split, collapse, flip, move), with the feature
//! curves carried along as constrained edges.
//!
//! The halfedge mesh of [`crate::mesh`] is built once and read many times;
//! remeshing needs the opposite, so this is a plain face list with
//! vertex→face incidence lists (O(valence) adjacency queries, O(1)
//! amortized edits). Removed elements are only marked dead; [`DynamicMesh::compact`]
//! renumbers what is alive at the end.

use crate::mesh::Vec3;
use std::collections::HashMap;

/// How a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Constraint {
    /// On the surface, inside one patch (a region bounded by feature curves).
    Free,
    /// On feature curve `.0`: moves only along it.
    Curve(u32),
    /// A feature corner: never moves, never removed.
    Corner,
}

/// Sorted vertex pair: the key of an undirected edge.
pub(super) fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// The one or two faces of an edge ([`DynamicMesh::edge_faces`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct EdgeFaces {
    faces: [u32; 2],
    len: usize,
}

impl std::ops::Deref for EdgeFaces {
    type Target = [u32];
    fn deref(&self) -> &[u32] {
        &self.faces[..self.len]
    }
}

/// The mutable mesh; see the [module docs](self).
pub(super) struct DynamicMesh {
    pub positions: Vec<Vec3>,
    pub constraint: Vec<Constraint>,
    /// Target edge length at each vertex (the sizing field sampled there).
    pub size: Vec<f64>,
    pub vertex_alive: Vec<bool>,
    pub triangles: Vec<[u32; 3]>,
    /// The input patch each face lies on (faces never cross a feature curve).
    pub patch: Vec<u32>,
    pub face_alive: Vec<bool>,
    /// Alive faces around each vertex, in no order.
    pub incident: Vec<Vec<u32>>,
    /// Whether each vertex lies on the boundary (set once: a split of a
    /// boundary edge adds a boundary vertex, nothing else changes it).
    boundary: Vec<bool>,
    /// Constrained (feature) edges and the curve each belongs to.
    pub curve_edges: HashMap<(u32, u32), u32>,
}

impl DynamicMesh {
    pub fn new(
        positions: Vec<Vec3>,
        constraint: Vec<Constraint>,
        size: Vec<f64>,
        triangles: Vec<[u32; 3]>,
        patch: Vec<u32>,
        curve_edges: HashMap<(u32, u32), u32>,
    ) -> Self {
        let mut incident = vec![Vec::new(); positions.len()];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                incident[v as usize].push(t as u32);
            }
        }
        // A boundary edge is the one directed edge without its reverse.
        let mut directed: Vec<(u32, u32)> =
            triangles.iter().flat_map(|t| (0..3).map(move |i| (t[i], t[(i + 1) % 3]))).collect();
        directed.sort_unstable();
        let mut boundary = vec![false; positions.len()];
        for &(a, b) in &directed {
            if directed.binary_search(&(b, a)).is_err() {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }
        DynamicMesh {
            boundary,
            vertex_alive: vec![true; positions.len()],
            face_alive: vec![true; triangles.len()],
            positions,
            constraint,
            size,
            triangles,
            patch,
            incident,
            curve_edges,
        }
    }

    /// The curve edge `a`–`b` belongs to, if it is constrained. Both ends of
    /// a constrained edge are constrained, which answers most queries
    /// without hashing.
    pub fn curve_edge(&self, a: u32, b: u32) -> Option<u32> {
        if self.constraint[a as usize] == Constraint::Free || self.constraint[b as usize] == Constraint::Free {
            return None;
        }
        self.curve_edges.get(&edge_key(a, b)).copied()
    }

    /// Alive faces containing both `a` and `b` (at most two: the mesh stays
    /// a manifold), without allocating.
    pub fn edge_faces(&self, a: u32, b: u32) -> EdgeFaces {
        let mut out = EdgeFaces { faces: [u32::MAX; 2], len: 0 };
        for &t in &self.incident[a as usize] {
            if out.len < 2 && self.triangles[t as usize].contains(&b) {
                out.faces[out.len] = t;
                out.len += 1;
            }
        }
        out
    }

    /// The distinct neighbours of `v`.
    pub fn neighbors(&self, v: u32) -> Vec<u32> {
        let mut out: Vec<u32> =
            self.incident[v as usize].iter().flat_map(|&t| self.triangles[t as usize]).filter(|&u| u != v).collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Number of edges at `v`: one per face, and one more on the boundary
    /// (a manifold vertex has one fan). O(1).
    pub fn degree(&self, v: u32) -> usize {
        self.incident[v as usize].len() + self.boundary[v as usize] as usize
    }

    /// True when an edge at `v` has only one face. O(1).
    pub fn is_boundary_vertex(&self, v: u32) -> bool {
        self.boundary[v as usize]
    }

    /// Every edge of the alive faces once, as `edge_key`s, in face order.
    /// Without a sort: an interior edge runs from its smaller to its larger
    /// end in exactly one of its two (consistently oriented) faces, and a
    /// boundary edge has only one face.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::with_capacity(self.triangles.len() * 3 / 2 + 3);
        for (t, tri) in self.triangles.iter().enumerate() {
            if self.face_alive[t] {
                for i in 0..3 {
                    let (a, b) = (tri[i], tri[(i + 1) % 3]);
                    let boundary = self.boundary[a as usize] && self.boundary[b as usize] && self.edge_faces(a, b).len() == 1;
                    if a < b || boundary {
                        out.push(edge_key(a, b));
                    }
                }
            }
        }
        out
    }

    /// True when `a`–`b` is an edge of an alive face.
    pub fn has_edge(&self, a: u32, b: u32) -> bool {
        self.incident[a as usize].iter().any(|&t| self.triangles[t as usize].contains(&b))
    }

    /// The corners of face `t` rotated so that it reads `[x, y, c]` with
    /// `{x, y} = {a, b}` in the face's order.
    pub fn rotated(&self, t: u32, a: u32, b: u32) -> [u32; 3] {
        let tri = self.triangles[t as usize];
        let i = (0..3)
            .find(|&i| {
                let (x, y) = (tri[i], tri[(i + 1) % 3]);
                (x == a && y == b) || (x == b && y == a)
            })
            .expect("the face contains the edge");
        [tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]]
    }

    /// The corners of face `t` rotated to start at `v`.
    pub fn rotated_from(&self, t: u32, v: u32) -> [u32; 3] {
        let tri = self.triangles[t as usize];
        let i = (0..3).find(|&i| tri[i] == v).expect("the face contains the vertex");
        [tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]]
    }

    /// The unit normal of the triangle `[p, q, r]` and twice its area.
    pub fn normal_of(p: &Vec3, q: &Vec3, r: &Vec3) -> (Vec3, f64) {
        let n = (q - p).cross(&(r - p));
        let area2 = n.norm();
        (if area2 > 0.0 { n / area2 } else { Vec3::zeros() }, area2)
    }

    /// Unit normal of face `t`.
    pub fn face_normal(&self, t: u32) -> Vec3 {
        let [a, b, c] = self.triangles[t as usize].map(|v| self.positions[v as usize]);
        Self::normal_of(&a, &b, &c).0
    }

    fn push_vertex(&mut self, p: Vec3, constraint: Constraint, size: f64, boundary: bool) -> u32 {
        self.boundary.push(boundary);
        self.positions.push(p);
        self.constraint.push(constraint);
        self.size.push(size);
        self.vertex_alive.push(true);
        self.incident.push(Vec::new());
        (self.positions.len() - 1) as u32
    }

    fn push_face(&mut self, tri: [u32; 3], patch: u32) -> u32 {
        self.triangles.push(tri);
        self.patch.push(patch);
        self.face_alive.push(true);
        let t = (self.triangles.len() - 1) as u32;
        for v in tri {
            self.incident[v as usize].push(t);
        }
        t
    }

    /// Splits edge `a`–`b` at `p` (already on the surface); returns the new
    /// vertex. On a constrained edge it lies on the same curve and both
    /// halves stay constrained.
    pub fn split(&mut self, a: u32, b: u32, p: Vec3, size: f64) -> u32 {
        let faces = self.edge_faces(a, b);
        let constraint = match self.curve_edges.remove(&edge_key(a, b)) {
            Some(curve) => Constraint::Curve(curve),
            None => Constraint::Free,
        };
        let m = self.push_vertex(p, constraint, size, faces.len() == 1);
        if let Constraint::Curve(curve) = constraint {
            self.curve_edges.insert(edge_key(a, m), curve);
            self.curve_edges.insert(edge_key(m, b), curve);
        }
        for &t in faces.iter() {
            let [x, y, c] = self.rotated(t, a, b);
            self.triangles[t as usize] = [x, m, c];
            self.incident[y as usize].retain(|&s| s != t);
            self.incident[m as usize].push(t);
            let patch = self.patch[t as usize];
            self.push_face([m, y, c], patch);
        }
        m
    }

    /// Removes vertex `a` by moving it onto `b` (the caller has checked
    /// [`Self::can_collapse`] and the geometry). Constrained edges at `a`
    /// move to `b`.
    pub fn collapse(&mut self, a: u32, b: u32) {
        let around = self.neighbors(a);
        for &t in self.edge_faces(a, b).iter() {
            self.face_alive[t as usize] = false;
            for v in self.triangles[t as usize] {
                self.incident[v as usize].retain(|&s| s != t);
            }
        }
        for t in std::mem::take(&mut self.incident[a as usize]) {
            for v in &mut self.triangles[t as usize] {
                if *v == a {
                    *v = b;
                }
            }
            self.incident[b as usize].push(t);
        }
        self.curve_edges.remove(&edge_key(a, b));
        for x in around {
            if let Some(curve) = self.curve_edges.remove(&edge_key(a, x)) {
                self.curve_edges.insert(edge_key(b, x), curve);
            }
        }
        self.vertex_alive[a as usize] = false;
    }

    /// Whether removing `a` onto `b` keeps the constraints and the topology:
    /// a corner is never removed and a curve vertex only along its curve;
    /// the link condition (the common neighbours of `a` and `b` are exactly
    /// the tips of the edge's faces, Dey et al. 1999) keeps the surface a
    /// manifold of the same genus; no tip is left with fewer than three edges.
    pub fn can_collapse(&self, a: u32, b: u32) -> bool {
        match self.constraint[a as usize] {
            Constraint::Corner => return false,
            Constraint::Curve(curve) => {
                if self.curve_edge(a, b) != Some(curve) {
                    return false;
                }
            }
            Constraint::Free => {}
        }
        let faces = self.edge_faces(a, b);
        if faces.is_empty() {
            return false;
        }
        let tips: Vec<u32> = faces.iter().map(|&t| self.rotated(t, a, b)[2]).collect();
        let (na, nb) = (self.neighbors(a), self.neighbors(b));
        let common = na.iter().filter(|v| nb.binary_search(v).is_ok()).count();
        debug_assert_eq!(na.len(), self.degree(a));
        if common != tips.len() || tips.iter().any(|&c| self.degree(c) <= 3) {
            return false;
        }
        // An interior edge between two boundary vertices would pinch the surface.
        if faces.len() == 2 && self.is_boundary_vertex(a) && self.is_boundary_vertex(b) {
            return false;
        }
        // Two constrained edges of a tip would merge into one edge: only
        // when they are one curve's consecutive edges through `a` may they.
        tips.iter().all(|&c| {
            !(self.curve_edge(a, c).is_some() && self.curve_edge(b, c).is_some())
        }) && na.len() > 3
    }

    /// Whether edge `a`–`b` can be flipped: interior, not constrained, its
    /// tips distinct and not yet joined, both ends keeping three edges.
    /// Returns the tips `(c, d)` with faces `[a, b, c]` and `[b, a, d]`.
    pub fn flip_tips(&self, a: u32, b: u32) -> Option<(u32, u32, u32, u32)> {
        if self.curve_edge(a, b).is_some() {
            return None;
        }
        let faces = self.edge_faces(a, b);
        if faces.len() != 2 {
            return None;
        }
        // Orient: the face where a is followed by b.
        let first = |t: u32| {
            let tri = self.triangles[t as usize];
            (0..3).any(|i| tri[i] == a && tri[(i + 1) % 3] == b)
        };
        let (t1, t2) = if first(faces[0]) { (faces[0], faces[1]) } else { (faces[1], faces[0]) };
        let c = self.rotated(t1, a, b)[2];
        let d = self.rotated(t2, a, b)[2];
        if c == d || self.has_edge(c, d) || self.degree(a) <= 3 || self.degree(b) <= 3 {
            return None;
        }
        Some((t1, t2, c, d))
    }

    /// Flips edge `a`–`b` (faces `t1 = [a, b, c]`, `t2 = [b, a, d]` from
    /// [`Self::flip_tips`]) into `c`–`d`.
    pub fn flip(&mut self, a: u32, b: u32, (t1, t2, c, d): (u32, u32, u32, u32)) {
        self.triangles[t1 as usize] = [a, d, c];
        self.triangles[t2 as usize] = [d, b, c];
        self.incident[a as usize].retain(|&s| s != t2);
        self.incident[b as usize].retain(|&s| s != t1);
        self.incident[c as usize].push(t2);
        self.incident[d as usize].push(t1);
    }

    /// The alive part, renumbered: positions, triangles, and for each new
    /// vertex its old index.
    pub fn compact(&self) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>) {
        let mut new_index = vec![u32::MAX; self.positions.len()];
        let mut old_index = Vec::new();
        let mut triangles = Vec::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            if !self.face_alive[t] {
                continue;
            }
            triangles.push(tri.map(|v| {
                if new_index[v as usize] == u32::MAX {
                    new_index[v as usize] = old_index.len() as u32;
                    old_index.push(v);
                }
                new_index[v as usize]
            }));
        }
        let positions = old_index.iter().map(|&v| self.positions[v as usize]).collect();
        (positions, triangles, old_index)
    }
}
