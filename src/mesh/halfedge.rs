//! Halfedge connectivity of a manifold, oriented triangle mesh.
//!
//! Every face `f` owns three interior halfedges; every edge on the boundary
//! also has an explicit *boundary halfedge* (one with no face), so that
//! `twin` is total and boundary loops are walked with `next` like faces are.
//! Connectivity is stored as flat arrays (struct of arrays), which keeps it
//! cheap to clone: the Ricci-flow stage clones it and flips edges in the
//! copy (an intrinsic triangulation on the same vertex set).
//!
//! Conventions:
//! - faces are counter-clockwise: `next` walks a face CCW when seen from the
//!   side its normal points to;
//! - rotating CCW around a vertex is `twin(prev(h))` for an outgoing `h`;
//! - for a boundary vertex, [`HalfedgeMesh::vertex_halfedge`] is its outgoing
//!   boundary halfedge, so [`HalfedgeMesh::is_boundary_vertex`] is O(1) and
//!   [`HalfedgeMesh::outgoing`] starts at the boundary.

use super::error::MeshError;
use super::ids::{ids, EdgeId, FaceId, HalfedgeId, VertexId};

const NONE: u32 = u32::MAX;

/// Connectivity of a triangle mesh; see the [module docs](self).
#[derive(Clone, Debug)]
pub struct HalfedgeMesh {
    // Per halfedge.
    next: Vec<u32>,
    prev: Vec<u32>,
    twin: Vec<u32>,
    tail: Vec<u32>,
    face: Vec<u32>,
    edge: Vec<u32>,
    // Per element: one incident halfedge.
    vertex_halfedge: Vec<u32>,
    edge_halfedge: Vec<u32>,
    face_halfedge: Vec<u32>,
    interior_halfedge_count: usize,
}

impl HalfedgeMesh {
    /// Builds connectivity from indexed triangles over `vertex_count` vertices.
    ///
    /// # Errors
    /// [`MeshError`] naming the first defect found: no faces, an index out of
    /// range, a face repeating a vertex, two faces on the same vertices, an
    /// edge with more than two faces, two faces traversing an edge the same
    /// way, a vertex whose faces form more than one fan, or an unused vertex.
    /// Geometric degeneracy (collinear corners) is checked by
    /// [`SurfaceMesh::new`](super::SurfaceMesh::new), which has positions.
    pub fn from_triangles(vertex_count: usize, triangles: &[[u32; 3]]) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        let limit = (u32::MAX / 8) as usize;
        if triangles.len() > limit {
            return Err(MeshError::TooLarge { what: "faces", count: triangles.len(), limit });
        }
        if vertex_count > limit {
            return Err(MeshError::TooLarge { what: "vertices", count: vertex_count, limit });
        }
        for (f, tri) in triangles.iter().enumerate() {
            for &i in tri {
                if i as usize >= vertex_count {
                    return Err(MeshError::IndexOutOfRange { face: f, index: i as u64, vertex_count });
                }
            }
            if super::has_repeated_vertex(tri) {
                return Err(MeshError::DegenerateFace { face: f });
            }
        }
        check_duplicate_faces(triangles)?;

        let face_count = triangles.len();
        let interior = 3 * face_count;
        let mut tail = Vec::with_capacity(interior);
        let mut next = Vec::with_capacity(interior);
        let mut prev = Vec::with_capacity(interior);
        let mut face = Vec::with_capacity(interior);
        for (f, tri) in triangles.iter().enumerate() {
            let base = 3 * f as u32;
            for i in 0..3u32 {
                tail.push(tri[i as usize]);
                next.push(base + (i + 1) % 3);
                prev.push(base + (i + 2) % 3);
                face.push(f as u32);
            }
        }

        // Pair halfedges by sorting undirected vertex-pair keys (no hashing).
        let mut keyed: Vec<(u64, u32)> = (0..interior)
            .map(|h| {
                let (a, b) = (tail[h], tail[next[h] as usize]);
                let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
                (key, h as u32)
            })
            .collect();
        keyed.sort_unstable();

        let mut twin = vec![NONE; interior];
        let mut edge = vec![NONE; interior];
        let mut edge_halfedge = Vec::with_capacity(interior / 2 + 1);
        let mut boundary_of: Vec<u32> = Vec::new(); // interior halfedges without a twin
        let mut run_start = 0;
        while run_start < keyed.len() {
            let key = keyed[run_start].0;
            let mut run_end = run_start + 1;
            while run_end < keyed.len() && keyed[run_end].0 == key {
                run_end += 1;
            }
            let (a, b) = ((key >> 32) as u32, key as u32);
            let e = edge_halfedge.len() as u32;
            match run_end - run_start {
                1 => {
                    let h = keyed[run_start].1;
                    edge[h as usize] = e;
                    boundary_of.push(h);
                    edge_halfedge.push(h);
                }
                2 => {
                    let (h, t) = (keyed[run_start].1, keyed[run_start + 1].1);
                    if tail[h as usize] == tail[t as usize] {
                        return Err(MeshError::InconsistentOrientation { a, b });
                    }
                    twin[h as usize] = t;
                    twin[t as usize] = h;
                    edge[h as usize] = e;
                    edge[t as usize] = e;
                    edge_halfedge.push(h);
                }
                n => return Err(MeshError::NonManifoldEdge { a, b, faces: n }),
            }
            run_start = run_end;
        }

        // Explicit boundary halfedges, one per boundary edge.
        let mut boundary_out = vec![NONE; vertex_count];
        for &h in &boundary_of {
            let b = tail.len() as u32;
            let from = tail[next[h as usize] as usize];
            tail.push(from);
            face.push(NONE);
            twin.push(h);
            twin[h as usize] = b;
            edge.push(edge[h as usize]);
            next.push(NONE);
            prev.push(NONE);
            if boundary_out[from as usize] != NONE {
                return Err(MeshError::NonManifoldVertex { vertex: from });
            }
            boundary_out[from as usize] = b;
        }
        // A boundary halfedge b→a continues with the boundary halfedge leaving a.
        for b in interior..tail.len() {
            let to = tail[twin[b] as usize];
            let n = boundary_out[to as usize];
            next[b] = n;
            prev[n as usize] = b as u32;
        }

        let mut vertex_halfedge = vec![NONE; vertex_count];
        let mut out_degree = vec![0u32; vertex_count];
        for h in 0..tail.len() {
            let v = tail[h] as usize;
            out_degree[v] += 1;
            if vertex_halfedge[v] == NONE {
                vertex_halfedge[v] = h as u32;
            }
        }
        for v in 0..vertex_count {
            if boundary_out[v] != NONE {
                vertex_halfedge[v] = boundary_out[v];
            }
        }
        let mut face_halfedge = Vec::with_capacity(face_count);
        for f in 0..face_count {
            face_halfedge.push(3 * f as u32);
        }

        let mesh = HalfedgeMesh {
            next,
            prev,
            twin,
            tail,
            face,
            edge,
            vertex_halfedge,
            edge_halfedge,
            face_halfedge,
            interior_halfedge_count: interior,
        };
        // Every vertex must be used, and its outgoing halfedges must form one cycle.
        for v in mesh.vertices() {
            let degree = out_degree[v.idx()] as usize;
            if degree == 0 {
                return Err(MeshError::IsolatedVertex { vertex: v.0 });
            }
            if mesh.outgoing(v).take(degree + 1).count() != degree {
                return Err(MeshError::NonManifoldVertex { vertex: v.0 });
            }
        }
        Ok(mesh)
    }

    // ----- counts -------------------------------------------------------------------------

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertex_halfedge.len()
    }
    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_halfedge.len()
    }
    /// Number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.edge_halfedge.len()
    }
    /// Number of halfedges, boundary halfedges included.
    pub fn halfedge_count(&self) -> usize {
        self.tail.len()
    }
    /// Number of halfedges that belong to a face (`3 × faces`).
    pub fn interior_halfedge_count(&self) -> usize {
        self.interior_halfedge_count
    }

    // ----- element ranges -----------------------------------------------------------------

    /// All vertices.
    pub fn vertices(&self) -> impl DoubleEndedIterator<Item = VertexId> + ExactSizeIterator + Clone {
        ids(self.vertex_count())
    }
    /// All faces.
    pub fn faces(&self) -> impl DoubleEndedIterator<Item = FaceId> + ExactSizeIterator + Clone {
        ids(self.face_count())
    }
    /// All edges.
    pub fn edges(&self) -> impl DoubleEndedIterator<Item = EdgeId> + ExactSizeIterator + Clone {
        ids(self.edge_count())
    }
    /// All halfedges, boundary ones last.
    pub fn halfedges(&self) -> impl DoubleEndedIterator<Item = HalfedgeId> + ExactSizeIterator + Clone {
        ids(self.halfedge_count())
    }
    /// Halfedges that belong to a face.
    pub fn interior_halfedges(&self) -> impl DoubleEndedIterator<Item = HalfedgeId> + ExactSizeIterator + Clone {
        ids(self.interior_halfedge_count)
    }

    // ----- navigation (all O(1)) ----------------------------------------------------------

    /// The next halfedge around the same face (or boundary loop).
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId(self.next[h.idx()])
    }
    /// The previous halfedge around the same face (or boundary loop).
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId(self.prev[h.idx()])
    }
    /// The opposite halfedge of the same edge.
    #[inline]
    pub fn twin(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId(self.twin[h.idx()])
    }
    /// The vertex `h` leaves.
    #[inline]
    pub fn tail(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.tail[h.idx()])
    }
    /// The vertex `h` points to.
    #[inline]
    pub fn head(&self, h: HalfedgeId) -> VertexId {
        VertexId(self.tail[self.next[h.idx()] as usize])
    }
    /// The face of `h`, `None` for a boundary halfedge.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> Option<FaceId> {
        let f = self.face[h.idx()];
        (f != NONE).then_some(FaceId(f))
    }
    /// True for a halfedge with no face.
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.face[h.idx()] == NONE
    }
    /// The edge `h` is half of.
    #[inline]
    pub fn edge(&self, h: HalfedgeId) -> EdgeId {
        EdgeId(self.edge[h.idx()])
    }
    /// One halfedge of `e`; an interior one when `e` is on the boundary.
    #[inline]
    pub fn edge_halfedge(&self, e: EdgeId) -> HalfedgeId {
        HalfedgeId(self.edge_halfedge[e.idx()])
    }
    /// One outgoing halfedge of `v`; the boundary one when `v` is on the boundary.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> HalfedgeId {
        HalfedgeId(self.vertex_halfedge[v.idx()])
    }
    /// One halfedge of `f`.
    #[inline]
    pub fn face_halfedge(&self, f: FaceId) -> HalfedgeId {
        HalfedgeId(self.face_halfedge[f.idx()])
    }
    /// True when `v` lies on the boundary.
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.is_boundary_halfedge(self.vertex_halfedge(v))
    }
    /// True when `e` has only one face.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        let h = self.edge_halfedge(e);
        self.is_boundary_halfedge(h) || self.is_boundary_halfedge(self.twin(h))
    }
    /// The two endpoints of `e`, tail then head of [`Self::edge_halfedge`].
    #[inline]
    pub fn edge_vertices(&self, e: EdgeId) -> [VertexId; 2] {
        let h = self.edge_halfedge(e);
        [self.tail(h), self.head(h)]
    }
    /// The three halfedges of `f`, starting at [`Self::face_halfedge`].
    #[inline]
    pub fn face_halfedges(&self, f: FaceId) -> [HalfedgeId; 3] {
        let h0 = self.face_halfedge(f);
        let h1 = self.next(h0);
        [h0, h1, self.next(h1)]
    }
    /// The three vertices of `f`, CCW, the tails of [`Self::face_halfedges`].
    #[inline]
    pub fn face_vertices(&self, f: FaceId) -> [VertexId; 3] {
        self.face_halfedges(f).map(|h| self.tail(h))
    }
    /// The faces on both sides of `e` (the second is `None` on the boundary).
    pub fn edge_faces(&self, e: EdgeId) -> (Option<FaceId>, Option<FaceId>) {
        let h = self.edge_halfedge(e);
        (self.face(h), self.face(self.twin(h)))
    }

    // ----- neighbourhoods ----------------------------------------------------------------

    /// Outgoing halfedges of `v` in CCW order, starting at [`Self::vertex_halfedge`]
    /// (so a boundary vertex starts with its boundary halfedge). O(degree).
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let start = self.vertex_halfedge(v);
        Outgoing { mesh: self, start, current: Some(start) }
    }
    /// Neighbouring vertices of `v` in CCW order.
    pub fn vertex_neighbors(&self, v: VertexId) -> impl Iterator<Item = VertexId> + '_ {
        self.outgoing(v).map(move |h| self.head(h))
    }
    /// Faces around `v` in CCW order.
    pub fn vertex_faces(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v).filter_map(move |h| self.face(h))
    }
    /// Number of edges at `v`.
    pub fn vertex_degree(&self, v: VertexId) -> usize {
        self.outgoing(v).count()
    }

    /// Every boundary loop as its boundary halfedges in `next` order. O(boundary).
    pub fn boundary_loops(&self) -> Vec<Vec<HalfedgeId>> {
        let mut seen = vec![false; self.halfedge_count() - self.interior_halfedge_count];
        let mut loops = Vec::new();
        for b in self.interior_halfedge_count..self.halfedge_count() {
            if seen[b - self.interior_halfedge_count] {
                continue;
            }
            let mut cycle = Vec::new();
            let mut h = HalfedgeId(b as u32);
            loop {
                seen[h.idx() - self.interior_halfedge_count] = true;
                cycle.push(h);
                h = self.next(h);
                if h.idx() == b {
                    break;
                }
            }
            loops.push(cycle);
        }
        loops
    }

    // ----- edits -------------------------------------------------------------------------

    /// Flips interior edge `e` inside the quadrilateral of its two faces:
    /// with faces (a, b, c) and (b, a, d) on `e` = a–b, afterwards the faces are
    /// (c, d, b) and (d, c, a) and `e` = c–d. Handles and the edge's id stay
    /// valid. Returns `false` (and changes nothing) for a boundary edge or an
    /// edge with the same face on both sides.
    ///
    /// This is a combinatorial flip: it may create an edge between already
    /// adjacent vertices, which is what intrinsic triangulations need
    /// (Gillespie, Springborn, Crane 2021, §3). Geometry is the caller's.
    pub fn flip_edge(&mut self, e: EdgeId) -> bool {
        let h = self.edge_halfedge(e);
        let t = self.twin(h);
        let (Some(f0), Some(f1)) = (self.face(h), self.face(t)) else {
            return false;
        };
        if f0 == f1 {
            return false;
        }
        let (h1, h2) = (self.next(h), self.prev(h)); // b→c, c→a
        let (t1, t2) = (self.next(t), self.prev(t)); // a→d, d→b
        let (a, b) = (self.tail(h), self.tail(t));
        let (c, d) = (self.tail(h2), self.tail(t2));
        if self.vertex_halfedge[a.idx()] == h.0 {
            self.vertex_halfedge[a.idx()] = t1.0;
        }
        if self.vertex_halfedge[b.idx()] == t.0 {
            self.vertex_halfedge[b.idx()] = h1.0;
        }
        self.tail[h.idx()] = c.0;
        self.tail[t.idx()] = d.0;
        self.link_face(f0, [h, t2, h1]);
        self.link_face(f1, [t, h2, t1]);
        true
    }

    fn link_face(&mut self, f: FaceId, hs: [HalfedgeId; 3]) {
        for i in 0..3 {
            let (h, n) = (hs[i].idx(), hs[(i + 1) % 3].0);
            self.next[h] = n;
            self.prev[n as usize] = h as u32;
            self.face[h] = f.0;
        }
        self.face_halfedge[f.idx()] = hs[0].0;
    }

    /// The triangles as vertex-index triples, in face order.
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.faces().map(|f| self.face_vertices(f).map(|v| v.0)).collect()
    }
}

/// Iterator over the outgoing halfedges of a vertex; see [`HalfedgeMesh::outgoing`].
pub struct Outgoing<'a> {
    mesh: &'a HalfedgeMesh,
    start: HalfedgeId,
    current: Option<HalfedgeId>,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfedgeId;
    fn next(&mut self) -> Option<HalfedgeId> {
        let h = self.current?;
        let rotated = self.mesh.twin(self.mesh.prev(h));
        self.current = (rotated != self.start).then_some(rotated);
        Some(h)
    }
}

fn check_duplicate_faces(triangles: &[[u32; 3]]) -> Result<(), MeshError> {
    let mut sorted: Vec<([u32; 3], u32)> = triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let mut k = *t;
            k.sort_unstable();
            (k, f as u32)
        })
        .collect();
    sorted.sort_unstable();
    for pair in sorted.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(MeshError::DuplicateFace { first: pair[0].1 as usize, second: pair[1].1 as usize });
        }
    }
    Ok(())
}
