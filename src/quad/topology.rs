//! Topology of a polygon mesh given as vertex lists: the validity check of
//! the extracted quad mesh (manifold, consistently oriented, boundary loops,
//! Euler characteristic, genus). Works on plain index lists, so it shares no
//! data structure with the extraction it checks.

use serde::Serialize;
use std::collections::HashMap;

/// Topological summary and defects of a polygon mesh.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PolyTopology {
    /// Vertices used by at least one face.
    pub vertices: usize,
    /// Vertices no face uses.
    pub unreferenced_vertices: usize,
    /// Faces.
    pub faces: usize,
    /// Undirected edges.
    pub edges: usize,
    /// Edges with exactly one face.
    pub boundary_edges: usize,
    /// Edges with more than two faces.
    pub non_manifold_edges: usize,
    /// Edges traversed twice in the same direction (inconsistent orientation).
    pub misoriented_edges: usize,
    /// Vertices whose faces form more than one fan.
    pub non_manifold_vertices: usize,
    /// Faces repeating a vertex or with fewer than three vertices.
    pub degenerate_faces: usize,
    /// Connected components (through shared vertices).
    pub components: usize,
    /// Boundary loops (cycles of boundary edges).
    pub boundary_loops: usize,
    /// χ = V − E + F over the used vertices.
    pub euler_characteristic: i64,
    /// (2·components − boundary_loops − χ) / 2.
    pub genus: i64,
}

impl PolyTopology {
    /// True for an oriented 2-manifold (with boundary) without degenerate faces.
    pub fn is_oriented_manifold(&self) -> bool {
        self.non_manifold_edges == 0
            && self.misoriented_edges == 0
            && self.non_manifold_vertices == 0
            && self.degenerate_faces == 0
    }
}

/// Topology of the polygon mesh on `vertex_count` vertices with `faces`. O(Σ|f| log).
pub fn poly_topology<'a>(vertex_count: usize, faces: impl IntoIterator<Item = &'a [u32]>) -> PolyTopology {
    let mut t = PolyTopology::default();
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    let mut used = vec![false; vertex_count];
    // corners[v]: (previous, next) around each face corner at v.
    let mut corners: Vec<Vec<(u32, u32)>> = vec![Vec::new(); vertex_count];
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    for f in faces {
        t.faces += 1;
        let n = f.len();
        let mut sorted = f.to_vec();
        sorted.sort_unstable();
        sorted.dedup();
        if n < 3 || sorted.len() != n || f.iter().any(|&v| v as usize >= vertex_count) {
            t.degenerate_faces += 1;
            continue;
        }
        for i in 0..n {
            let (p, v, q) = (f[(i + n - 1) % n], f[i], f[(i + 1) % n]);
            used[v as usize] = true;
            *directed.entry((v, q)).or_insert(0) += 1;
            corners[v as usize].push((p, q));
            union(&mut parent, v, q);
        }
    }
    let mut undirected: HashMap<(u32, u32), (u32, u32)> = HashMap::new();
    for (&(a, b), &count) in &directed {
        if count > 1 {
            t.misoriented_edges += 1;
        }
        let entry = undirected.entry((a.min(b), a.max(b))).or_insert((0, 0));
        if a < b {
            entry.0 += count;
        } else {
            entry.1 += count;
        }
    }
    t.edges = undirected.len();
    let mut boundary_next: HashMap<u32, Vec<u32>> = HashMap::new();
    for (&(a, b), &(forward, backward)) in &undirected {
        match forward + backward {
            1 => {
                t.boundary_edges += 1;
                // The boundary loop runs against the face's direction.
                let (from, to) = if forward == 1 { (b, a) } else { (a, b) };
                boundary_next.entry(from).or_default().push(to);
            }
            2 => {}
            _ => t.non_manifold_edges += 1,
        }
    }
    t.boundary_loops = count_loops(&boundary_next);
    t.non_manifold_vertices = corners.iter().filter(|cs| !cs.is_empty() && fans(cs) != 1).count();
    t.vertices = used.iter().filter(|&&u| u).count();
    t.unreferenced_vertices = vertex_count - t.vertices;
    let mut roots: Vec<u32> =
        (0..vertex_count as u32).filter(|&v| used[v as usize]).map(|v| find(&mut parent, v)).collect();
    roots.sort_unstable();
    roots.dedup();
    t.components = roots.len();
    t.euler_characteristic = t.vertices as i64 - t.edges as i64 + (t.faces - t.degenerate_faces) as i64;
    t.genus = (2 * t.components as i64 - t.boundary_loops as i64 - t.euler_characteristic) / 2;
    t
}

/// The root of `v` in the union–find forest `parent` (with path halving).
pub(super) fn find(parent: &mut [u32], mut v: u32) -> u32 {
    while parent[v as usize] != v {
        parent[v as usize] = parent[parent[v as usize] as usize];
        v = parent[v as usize];
    }
    v
}

/// Joins the sets of `a` and `b` in the union–find forest `parent`.
pub(super) fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        parent[ra as usize] = rb;
    }
}

/// Cycles of the boundary successor relation; a vertex with several
/// successors (a non-manifold boundary vertex) still counts each cycle once.
fn count_loops(next: &HashMap<u32, Vec<u32>>) -> usize {
    let mut remaining: HashMap<u32, Vec<u32>> = next.clone();
    let mut keys: Vec<u32> = remaining.keys().copied().collect();
    keys.sort_unstable();
    let mut loops = 0;
    for start in keys {
        while remaining.get(&start).is_some_and(|s| !s.is_empty()) {
            let mut v = start;
            while let Some(to) = remaining.get_mut(&v).and_then(|s| s.pop()) {
                v = to;
                if v == start {
                    break;
                }
            }
            loops += 1;
        }
    }
    loops
}

/// Number of fans the corners `(previous, next)` at one vertex form: two
/// corners are adjacent when one's next is the other's previous (they share
/// that edge).
fn fans(corners: &[(u32, u32)]) -> usize {
    let n = corners.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    for i in 0..n {
        for j in 0..n {
            if i != j && corners[i].1 == corners[j].0 {
                union(&mut parent, i as u32, j as u32);
            }
        }
    }
    (0..n as u32).filter(|&i| find(&mut parent, i) == i).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: u32) -> Vec<[u32; 4]> {
        let id = |i: u32, j: u32| j * (n + 1) + i;
        let mut q = Vec::new();
        for j in 0..n {
            for i in 0..n {
                q.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        q
    }

    #[test]
    fn a_quad_grid_is_a_disk() {
        let q = grid(3);
        let t = poly_topology(16, q.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.vertices, t.faces, t.edges, t.boundary_edges), (16, 9, 24, 12));
        assert_eq!((t.euler_characteristic, t.boundary_loops, t.genus, t.components), (1, 1, 0, 1));
    }

    #[test]
    fn a_cube_is_a_sphere_and_a_flipped_face_is_caught() {
        // Outward-oriented cube on vertices 0..8 (bit i of the index = coordinate i).
        let mut cube = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let t = poly_topology(8, cube.iter().map(|f| &f[..]));
        assert!(t.is_oriented_manifold());
        assert_eq!((t.euler_characteristic, t.genus, t.boundary_loops), (2, 0, 0));
        cube[0].reverse();
        let t = poly_topology(8, cube.iter().map(|f| &f[..]));
        assert_eq!(t.misoriented_edges, 4);
    }

    #[test]
    fn two_disks_sharing_a_vertex_are_non_manifold() {
        let faces = [[0u32, 1, 2, 3], [0, 4, 5, 6]];
        let t = poly_topology(7, faces.iter().map(|f| &f[..]));
        assert_eq!(t.non_manifold_vertices, 1);
        assert_eq!(t.components, 1);
    }
}
