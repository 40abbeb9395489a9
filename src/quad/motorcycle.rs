//! The motorcycle graph (paper §3.5, Fig. 5): "the trajectories aligned
//! parameterization axes radiate outward from the singularities until they
//! intersect at another trajectory", giving a quad-patch partition of the
//! surface with T-junctions allowed.
//!
//! Cones sit at grid points and separatrices run along integer iso-lines,
//! so on the extracted quad mesh a separatrix is a chain of quad edges that
//! goes "straight on" (the opposite edge at every regular vertex). All
//! separatrices advance one edge per step, in a fixed order; one stops when
//! it reaches a vertex another (or itself) has already passed, the boundary,
//! a feature curve, or another irregular vertex. The patches are the
//! components of quads separated by separatrices, features and the boundary.

use super::QuadMesh;
use serde::Serialize;
use std::collections::{HashMap, HashSet};

/// Why a separatrix ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// Met a vertex already on a separatrix.
    Separatrix,
    /// Reached the boundary.
    Boundary,
    /// Reached a feature curve.
    Feature,
    /// Reached another irregular vertex.
    Cone,
    /// The quad mesh is not a regular manifold grid there.
    Defect,
}

/// One trajectory from a cone.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Separatrix {
    /// Quad-mesh vertices from the cone to the stop.
    pub vertices: Vec<u32>,
    /// Why it stopped.
    pub stop: Stop,
}

/// The motorcycle graph of a quad mesh and the patch partition it induces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotorcycleGraph {
    /// Every traced separatrix.
    pub separatrices: Vec<Separatrix>,
    /// The separatrices as 3D polylines (for viewers and `--stages`).
    pub polylines: Vec<Vec<[f64; 3]>>,
    /// Number of quad patches.
    pub patch_count: usize,
    /// Patch of every quad of [`QuadMesh::quads`].
    pub patch_of_quad: Vec<u32>,
}

/// Directed-edge connectivity of the quads.
struct QuadHalfedges {
    /// (a, b) → (quad, corner of a).
    directed: HashMap<(u32, u32), (u32, u8)>,
    valence: Vec<u32>,
    boundary: Vec<bool>,
}

impl QuadHalfedges {
    fn new(quad: &QuadMesh) -> Self {
        let n = quad.positions.len();
        let mut directed = HashMap::with_capacity(4 * quad.quads.len());
        let mut valence = vec![0u32; n];
        for (f, q) in quad.quads.iter().enumerate() {
            for i in 0..4 {
                directed.insert((q[i], q[(i + 1) % 4]), (f as u32, i as u8));
                valence[q[i] as usize] += 1;
            }
        }
        let mut boundary = vec![false; n];
        for &(a, b) in directed.keys() {
            if !directed.contains_key(&(b, a)) {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }
        // Non-quad faces border the quads like a boundary.
        for p in &quad.polygons {
            for &v in p {
                boundary[v as usize] = true;
            }
        }
        QuadHalfedges { directed, valence, boundary }
    }

    fn regular(&self, v: u32) -> bool {
        !self.boundary[v as usize] && self.valence[v as usize] == 4
    }

    /// The next outgoing edge counter-clockwise after `a → b` around `a`:
    /// `a → (vertex before a in the quad of a → b)`.
    fn ccw_next(&self, quad: &QuadMesh, a: u32, b: u32) -> Option<u32> {
        let &(f, i) = self.directed.get(&(a, b))?;
        Some(quad.quads[f as usize][(i as usize + 3) % 4])
    }

    /// Outgoing neighbours of an interior vertex in counter-clockwise order.
    fn fan(&self, quad: &QuadMesh, v: u32, first: u32) -> Vec<u32> {
        let mut out = vec![first];
        let mut b = first;
        while let Some(c) = self.ccw_next(quad, v, b) {
            if c == first || out.len() > self.valence[v as usize] as usize {
                break;
            }
            out.push(c);
            b = c;
        }
        out
    }
}

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// Traces the motorcycle graph of `quad`. Separatrices start at every
/// irregular vertex (interior valence ≠ 4; boundary vertices with more than
/// two quads), along every edge that is neither on the boundary nor in
/// `feature_edges` (pairs of quad-mesh vertices, either order), and stop as
/// described in the [module docs](self). O(quads).
pub fn motorcycle_graph(quad: &QuadMesh, feature_edges: &[[u32; 2]]) -> MotorcycleGraph {
    let he = QuadHalfedges::new(quad);
    let features: HashSet<(u32, u32)> = feature_edges.iter().map(|e| edge_key(e[0], e[1])).collect();
    let mut on_feature = vec![false; quad.positions.len()];
    for &(a, b) in &features {
        on_feature[a as usize] = true;
        on_feature[b as usize] = true;
    }
    let is_boundary_edge = |a: u32, b: u32| !(he.directed.contains_key(&(a, b)) && he.directed.contains_key(&(b, a)));

    // Cones and the separatrices leaving them.
    let mut claimed = vec![false; quad.positions.len()];
    let mut active: Vec<(Vec<u32>, Option<Stop>)> = Vec::new();
    let mut starts: Vec<(u32, u32)> = he.directed.keys().copied().collect();
    starts.sort_unstable();
    for &(a, b) in &starts {
        let irregular = if he.boundary[a as usize] { he.valence[a as usize] > 2 } else { he.valence[a as usize] != 4 };
        if !irregular || quad.positions.is_empty() {
            continue;
        }
        claimed[a as usize] = true;
        if is_boundary_edge(a, b) || features.contains(&edge_key(a, b)) {
            continue;
        }
        active.push((vec![a, b], None));
    }

    // Advance all separatrices one edge per round (the "motorcycles").
    let mut running = active.len();
    while running > 0 {
        for (path, stop) in active.iter_mut() {
            if stop.is_some() {
                continue;
            }
            let n = path.len();
            let (u, v) = (path[n - 2], path[n - 1]);
            let reason = if claimed[v as usize] {
                Some(if he.regular(v) || he.boundary[v as usize] { Stop::Separatrix } else { Stop::Cone })
            } else if he.boundary[v as usize] {
                Some(Stop::Boundary)
            } else if on_feature[v as usize] {
                Some(Stop::Feature)
            } else if !he.regular(v) {
                Some(Stop::Cone)
            } else {
                None
            };
            claimed[v as usize] = true;
            if let Some(r) = reason {
                *stop = Some(r);
                running -= 1;
                continue;
            }
            // Straight on: two steps counter-clockwise from v → u.
            let fan = he.fan(quad, v, u);
            if fan.len() != 4 {
                *stop = Some(Stop::Defect);
                running -= 1;
                continue;
            }
            path.push(fan[2]);
        }
    }

    let separatrices: Vec<Separatrix> = active
        .into_iter()
        .map(|(vertices, stop)| Separatrix { vertices, stop: stop.unwrap_or(Stop::Defect) })
        .collect();
    let polylines =
        separatrices.iter().map(|s| s.vertices.iter().map(|&v| quad.positions[v as usize]).collect()).collect();

    // Patches: quads joined across edges that no separatrix, feature or boundary cuts.
    let mut cut: HashSet<(u32, u32)> = features;
    for s in &separatrices {
        for w in s.vertices.windows(2) {
            cut.insert(edge_key(w[0], w[1]));
        }
    }
    let mut parent: Vec<u32> = (0..quad.quads.len() as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for (&(a, b), &(f, _)) in &he.directed {
        if a < b && !cut.contains(&(a, b)) {
            if let Some(&(g, _)) = he.directed.get(&(b, a)) {
                let (rf, rg) = (find(&mut parent, f), find(&mut parent, g));
                if rf != rg {
                    parent[rf as usize] = rg;
                }
            }
        }
    }
    let mut label = HashMap::new();
    let patch_of_quad: Vec<u32> = (0..quad.quads.len() as u32)
        .map(|f| {
            let r = find(&mut parent, f);
            let next = label.len() as u32;
            *label.entry(r).or_insert(next)
        })
        .collect();
    MotorcycleGraph { separatrices, polylines, patch_count: label.len(), patch_of_quad }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An n × n grid of unit quads.
    fn grid(n: u32) -> QuadMesh {
        let id = |i: u32, j: u32| j * (n + 1) + i;
        let mut m = QuadMesh::default();
        for j in 0..=n {
            for i in 0..=n {
                m.positions.push([i as f64, j as f64, 0.0]);
            }
        }
        for j in 0..n {
            for i in 0..n {
                m.quads.push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        m
    }

    #[test]
    fn a_regular_grid_is_one_patch() {
        let g = motorcycle_graph(&grid(4), &[]);
        assert!(g.separatrices.is_empty());
        assert_eq!(g.patch_count, 1);
    }

    #[test]
    fn a_feature_line_splits_the_grid() {
        // The iso-line x = 2 of a 4 × 4 grid as a feature: two patches.
        let id = |i: u32, j: u32| j * 5 + i;
        let features: Vec<[u32; 2]> = (0..4).map(|j| [id(2, j), id(2, j + 1)]).collect();
        let g = motorcycle_graph(&grid(4), &features);
        assert_eq!(g.patch_count, 2);
    }

    #[test]
    fn a_valence_three_cone_sends_three_separatrices() {
        // An interior valence-3 vertex: 3 quads around a centre (a "Y"), with
        // a 6-vertex boundary; each separatrix reaches the boundary in one edge.
        let m = QuadMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [-1.0, 1.0, 0.0],
                [-1.0, -1.0, 0.0],
                [0.0, -1.0, 0.0],
            ],
            quads: vec![[0, 1, 2, 3], [0, 3, 4, 5], [0, 5, 6, 1]],
            polygons: vec![],
        };
        let g = motorcycle_graph(&m, &[]);
        assert_eq!(g.separatrices.len(), 3);
        assert!(g.separatrices.iter().all(|s| s.stop == Stop::Boundary && s.vertices.len() == 2));
        assert_eq!(g.patch_count, 3);
    }
}
