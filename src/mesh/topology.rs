//! Global topology: connected components, Euler characteristic, genus.

use super::halfedge::HalfedgeMesh;
use super::ids::{FaceData, FaceId};
use serde::Serialize;

/// Topological summary of a mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Topology {
    /// Number of connected components (by faces sharing edges).
    pub components: usize,
    /// χ = V − E + F.
    pub euler_characteristic: i64,
    /// Number of boundary loops.
    pub boundary_loops: usize,
    /// Total genus: (2·components − boundary_loops − χ) / 2 for an orientable surface.
    pub genus: i64,
}

/// Connected component label of every face, and the number of components.
/// Two faces are connected when they share an edge (vertices are manifold,
/// so this equals connectivity through vertices).
pub fn face_components(mesh: &HalfedgeMesh) -> (FaceData<u32>, usize) {
    const UNSET: u32 = u32::MAX;
    let mut label = FaceData::filled(mesh.face_count(), UNSET);
    let mut count = 0u32;
    let mut stack: Vec<FaceId> = Vec::new();
    for seed in mesh.faces() {
        if label[seed] != UNSET {
            continue;
        }
        label[seed] = count;
        stack.push(seed);
        while let Some(f) = stack.pop() {
            for h in mesh.face_halfedges(f) {
                if let Some(g) = mesh.face(mesh.twin(h)) {
                    if label[g] == UNSET {
                        label[g] = count;
                        stack.push(g);
                    }
                }
            }
        }
        count += 1;
    }
    (label, count as usize)
}

/// Components, χ, boundary loops and genus of `mesh`. O(V + E + F).
pub fn topology(mesh: &HalfedgeMesh) -> Topology {
    let (_, components) = face_components(mesh);
    let euler_characteristic =
        mesh.vertex_count() as i64 - mesh.edge_count() as i64 + mesh.face_count() as i64;
    let boundary_loops = mesh.boundary_loops().len();
    let genus = (2 * components as i64 - boundary_loops as i64 - euler_characteristic) / 2;
    Topology { components, euler_characteristic, boundary_loops, genus }
}
