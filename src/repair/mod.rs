//! Explicit, reported input repair (`--repair` in the CLI, `repair: true` in
//! JavaScript). Without it, every problem fixed here is a typed error from
//! [`SurfaceMesh::new`](crate::mesh::SurfaceMesh::new), except those every
//! load mends on its own ([`crate::input`]): faces with two corners on one
//! vertex, reversed faces and faces of three collinear corners.
//!
//! The steps, in order, each counted in the [`RepairReport`]:
//! 1. drop faces touching a vertex with a NaN or infinite coordinate;
//! 2. weld vertices closer than [`RepairOptions::weld_tolerance`] (relative to
//!    the bounding-box diagonal; 0 welds exactly coincident positions only)
//!    with [`weld_vertices`], the weld every load runs (so after a load at
//!    the same tolerance this step finds nothing left to merge);
//! 3. drop degenerate faces (a repeated vertex, or collinear corners);
//! 4. drop duplicate faces (the same three vertices), keeping the first;
//! 5. drop the faces beyond the second on every non-manifold edge;
//! 6. orient every component consistently ([`orient_consistently`], which
//!    every load runs too); a non-orientable component (a Möbius strip)
//!    stays an error;
//! 7. split non-manifold vertices: each extra fan of faces gets its own copy;
//! 8. remove vertices no face uses.
//!
//! ```
//! use ricciquad::mesh::{shapes, IndexedMesh, SurfaceMesh};
//! use ricciquad::repair::{repair, RepairOptions};
//! let mut tet = shapes::tetrahedron();
//! tet.triangles[2] = [1, 3, 2]; // one face flipped
//! tet.triangles.push([0, 1, 1]); // and a degenerate one
//! assert!(SurfaceMesh::new(&tet).is_err());
//! let (fixed, report) = repair(&tet, &RepairOptions::default()).unwrap();
//! assert!(SurfaceMesh::new(&fixed).is_ok());
//! assert_eq!((report.reoriented_faces, report.dropped_degenerate_faces), (1, 1));
//! ```

mod collinear;
mod weld;

pub use collinear::split_collinear_faces;
pub use weld::{weld_tolerance, weld_vertices, WeldReport, DEFAULT_WELD_TOLERANCE};

use crate::mesh::{has_repeated_vertex, is_collinear, IndexedMesh, MeshError};
use serde::Serialize;
use std::collections::HashMap;

/// How aggressively to repair.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct RepairOptions {
    /// Vertices closer than this fraction of the bounding-box diagonal are
    /// welded into one. Default [`DEFAULT_WELD_TOLERANCE`] (1e-9); 0 welds
    /// exact duplicates only.
    pub weld_tolerance: f64,
}

impl RepairOptions {
    /// The defaults.
    pub const DEFAULT: RepairOptions = RepairOptions { weld_tolerance: DEFAULT_WELD_TOLERANCE };
    /// Sets [`Self::weld_tolerance`].
    pub fn with_weld_tolerance(mut self, tolerance: f64) -> Self {
        self.weld_tolerance = tolerance;
        self
    }
}

impl Default for RepairOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What [`repair`] changed. All zero means the input was already valid.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RepairReport {
    pub dropped_non_finite_faces: usize,
    pub welded_vertices: usize,
    pub dropped_degenerate_faces: usize,
    pub dropped_duplicate_faces: usize,
    pub dropped_non_manifold_faces: usize,
    pub reoriented_faces: usize,
    pub split_vertices: usize,
    pub removed_unreferenced_vertices: usize,
}

impl RepairReport {
    /// True when nothing had to change.
    pub fn is_clean(&self) -> bool {
        *self == RepairReport::default()
    }
}

/// Repairs `input` as described in the [module docs](self).
///
/// # Errors
/// [`MeshError::InconsistentOrientation`] for a non-orientable component,
/// [`MeshError::IndexOutOfRange`] for an index past the vertex list (a
/// reader never produces one), and [`MeshError::Empty`] when no face survives.
pub fn repair(input: &IndexedMesh, options: &RepairOptions) -> Result<(IndexedMesh, RepairReport), MeshError> {
    let mut report = RepairReport::default();
    let vertex_count = input.positions.len();
    for (f, t) in input.triangles.iter().enumerate() {
        if let Some(&i) = t.iter().find(|&&i| i as usize >= vertex_count) {
            return Err(MeshError::IndexOutOfRange { face: f, index: i as u64, vertex_count });
        }
    }
    let finite = |i: u32| input.positions[i as usize].iter().all(|c| c.is_finite());
    let triangles: Vec<[u32; 3]> = input.triangles.iter().copied().filter(|t| t.iter().all(|&i| finite(i))).collect();
    report.dropped_non_finite_faces = input.triangles.len() - triangles.len();

    let mut welded = IndexedMesh { positions: input.positions.clone(), triangles };
    let weld = weld_vertices(&mut welded, options.weld_tolerance);
    report.welded_vertices = weld.merged_vertices;
    let IndexedMesh { mut positions, mut triangles } = welded;

    let before = triangles.len();
    triangles.retain(|t| !is_degenerate(&positions, t));
    report.dropped_degenerate_faces = weld.dropped_faces + before - triangles.len();

    let before = triangles.len();
    let mut seen = std::collections::HashSet::with_capacity(triangles.len());
    triangles.retain(|t| {
        let mut key = *t;
        key.sort_unstable();
        seen.insert(key)
    });
    report.dropped_duplicate_faces = before - triangles.len();

    report.dropped_non_manifold_faces = drop_non_manifold_edge_faces(&mut triangles);
    report.reoriented_faces = orient_consistently(&mut triangles)?;

    report.split_vertices = split_non_manifold_vertices(&mut positions, &mut triangles, |_| true, |_, _| None);

    let mut mesh = IndexedMesh { positions, triangles };
    report.removed_unreferenced_vertices = mesh.remove_unreferenced_vertices();
    if mesh.triangles.is_empty() {
        return Err(MeshError::Empty);
    }
    Ok((mesh, report))
}

/// A repeated vertex, or corners collinear to rounding (the test of
/// [`SurfaceMesh::new`](crate::mesh::SurfaceMesh::new)).
fn is_degenerate(positions: &[[f64; 3]], t: &[u32; 3]) -> bool {
    has_repeated_vertex(t) || is_collinear(positions, t)
}

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Keeps the first two faces of every edge; returns how many were dropped.
fn drop_non_manifold_edge_faces(triangles: &mut Vec<[u32; 3]>) -> usize {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 2);
    let before = triangles.len();
    triangles.retain(|t| {
        let keys = [0, 1, 2].map(|i| edge_key(t[i], t[(i + 1) % 3]));
        if keys.iter().any(|k| uses.get(k).copied().unwrap_or(0) >= 2) {
            return false;
        }
        for k in keys {
            *uses.entry(k).or_default() += 1;
        }
        true
    });
    before - triangles.len()
}

/// Flips faces so that neighbours traverse shared edges in opposite
/// directions, each component towards the orientation most of its faces
/// had (a file with a few reversed faces keeps the side its author chose);
/// returns the number flipped. Faces are compared across edges of at most
/// two faces each, as on a manifold.
///
/// # Errors
/// [`MeshError::InconsistentOrientation`] for a non-orientable component
/// (a Möbius strip), naming an edge where the two sides meet.
pub fn orient_consistently(triangles: &mut [[u32; 3]]) -> Result<usize, MeshError> {
    let mut faces_of_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::with_capacity(triangles.len() * 2);
    for (f, t) in triangles.iter().enumerate() {
        for i in 0..3 {
            faces_of_edge.entry(edge_key(t[i], t[(i + 1) % 3])).or_default().push(f);
        }
    }
    let traverses = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|i| t[i] == a && t[(i + 1) % 3] == b);
    let mut visited = vec![false; triangles.len()];
    let mut flipped = 0;
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..triangles.len() {
        if visited[seed] {
            continue;
        }
        visited[seed] = true;
        queue.push_back(seed);
        // The component's faces, each with whether it was turned over.
        let mut component: Vec<(usize, bool)> = vec![(seed, false)];
        while let Some(f) = queue.pop_front() {
            let t = triangles[f];
            for i in 0..3 {
                let (a, b) = (t[i], t[(i + 1) % 3]);
                for &g in &faces_of_edge[&edge_key(a, b)] {
                    if g == f {
                        continue;
                    }
                    // Consistent when g runs the edge b → a.
                    let consistent = !traverses(&triangles[g], a, b);
                    if visited[g] {
                        if !consistent {
                            return Err(MeshError::InconsistentOrientation { a, b });
                        }
                    } else {
                        if !consistent {
                            triangles[g].swap(1, 2);
                        }
                        component.push((g, !consistent));
                        visited[g] = true;
                        queue.push_back(g);
                    }
                }
            }
        }
        let turned = component.iter().filter(|&&(_, turned)| turned).count();
        if 2 * turned > component.len() {
            // The seed was among the few: turn the whole component over, so
            // that only the others changed.
            for &(f, _) in &component {
                triangles[f].swap(1, 2);
            }
            flipped += component.len() - turned;
        } else {
            flipped += turned;
        }
    }
    Ok(flipped)
}

/// True when every edge of `triangles` has at most two faces and no face
/// repeats a vertex: where [`orient_consistently`] can compare neighbours.
pub fn is_edge_manifold(triangles: &[[u32; 3]]) -> bool {
    let mut uses: HashMap<(u32, u32), u8> = HashMap::with_capacity(triangles.len() * 2);
    for t in triangles {
        if has_repeated_vertex(t) {
            return false;
        }
        for i in 0..3 {
            let count = uses.entry(edge_key(t[i], t[(i + 1) % 3])).or_default();
            *count += 1;
            if *count > 2 {
                return false;
            }
        }
    }
    true
}

/// Gives every fan of faces around a vertex `v` with `selected(v)` a vertex
/// of its own: `reuse(face, corner)` of the fan's first corner when that
/// names one, else `v` for the first such fan and a new copy of `v` for the
/// others. Returns the number of fans split off (all but one).
fn split_non_manifold_vertices(
    positions: &mut Vec<[f64; 3]>,
    triangles: &mut [[u32; 3]],
    selected: impl Fn(u32) -> bool,
    reuse: impl Fn(usize, usize) -> Option<u32>,
) -> usize {
    // Corners grouped by vertex: (vertex, face, corner).
    let mut corners: Vec<(u32, u32, u8)> = Vec::with_capacity(3 * triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        for (c, &v) in t.iter().enumerate() {
            corners.push((v, f as u32, c as u8));
        }
    }
    corners.sort_unstable();
    let mut copies = 0;
    let mut start = 0;
    while start < corners.len() {
        let v = corners[start].0;
        let mut end = start;
        while end < corners.len() && corners[end].0 == v {
            end += 1;
        }
        let group = &corners[start..end];
        if !selected(v) {
            start = end;
            continue;
        }
        // Two faces at v are in one fan when they share an edge v–w.
        let mut parent: Vec<usize> = (0..group.len()).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let mut by_neighbor: HashMap<u32, usize> = HashMap::new();
        for (k, &(_, f, c)) in group.iter().enumerate() {
            let t = triangles[f as usize];
            for w in [t[(c as usize + 1) % 3], t[(c as usize + 2) % 3]] {
                match by_neighbor.get(&w) {
                    Some(&other) => {
                        let (a, b) = (root(&mut parent, k), root(&mut parent, other));
                        parent[a] = b;
                    }
                    None => {
                        by_neighbor.insert(w, k);
                    }
                }
            }
        }
        // Each fan's vertex: `reuse` of its first corner if that names one;
        // the first fan without keeps `v`, later ones get copies.
        let mut vertex_of_root: HashMap<usize, u32> = HashMap::new();
        let mut keeps_v = false;
        for (k, &(_, f, c)) in group.iter().enumerate() {
            let r = root(&mut parent, k);
            let vertex = *vertex_of_root.entry(r).or_insert_with(|| match reuse(f as usize, c as usize) {
                Some(named) => named,
                None if !keeps_v => {
                    keeps_v = true;
                    v
                }
                None => {
                    positions.push(positions[v as usize]);
                    (positions.len() - 1) as u32
                }
            });
            triangles[f as usize][c as usize] = vertex;
        }
        copies += vertex_of_root.len() - 1;
        start = end;
    }
    copies
}
