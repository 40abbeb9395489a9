//! Faces of zero area with three distinct corners, taken out without
//! opening the surface.
//!
//! CAD exporters write such faces where they mend a T-junction (a vertex
//! `c` on the edge `ab` of a neighbour) or where float32 coordinates round
//! a thin facet flat. Dropping the face would leave a slit: its two short
//! edges `ac`, `cb` and the long edge `ab` would all be boundary. Instead
//! the neighbour across the long edge, `(b, a, x)`, is split at the middle
//! corner into `(b, c, x)` and `(c, a, x)`: the slit closes, the surface
//! keeps its topology and no vertex moves. The neighbour's new faces can
//! be collinear in turn (a stack of flat faces), so the pass repeats, a
//! bounded number of times; what is left is the validation's
//! `degenerate_face`.

use crate::mesh::{has_repeated_vertex, is_collinear, IndexedMesh};
use std::collections::HashMap;

/// Rounds of splits; a stack of flat faces deeper than this stays an error.
const MAX_ROUNDS: usize = 8;

/// Takes out every collinear face of `mesh` with three distinct corners
/// (see the [module docs](self)); returns how many. `mesh` must be
/// consistently oriented with at most two faces per edge (the faces across
/// an edge are found by its reversed direction).
pub fn split_collinear_faces(mesh: &mut IndexedMesh) -> usize {
    let mut taken_out = 0;
    for _ in 0..MAX_ROUNDS {
        let flat: Vec<usize> = (0..mesh.triangles.len())
            .filter(|&f| {
                let t = mesh.triangles[f];
                !has_repeated_vertex(&t) && is_collinear(&mesh.positions, &t)
            })
            .collect();
        if flat.is_empty() {
            break;
        }
        let mut face_of: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * mesh.triangles.len());
        for (f, t) in mesh.triangles.iter().enumerate() {
            for k in 0..3 {
                face_of.insert((t[k], t[(k + 1) % 3]), f);
            }
        }
        // Each face takes part in one split per round: a split changes the
        // neighbour's edges, which the map no longer describes.
        let mut touched = vec![false; mesh.triangles.len()];
        let mut removed = vec![false; mesh.triangles.len()];
        let mut added = Vec::new();
        for f in flat {
            if touched[f] {
                continue;
            }
            let t = mesh.triangles[f];
            let length = |k: usize| {
                let (p, q) = (mesh.positions[t[(k + 1) % 3] as usize], mesh.positions[t[(k + 2) % 3] as usize]);
                (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>()
            };
            // The middle corner `c` lies opposite the longest edge a → b.
            let k = (0..3).max_by(|&i, &j| length(i).total_cmp(&length(j))).unwrap_or(0);
            let (c, a, b) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            match face_of.get(&(b, a)).copied() {
                Some(g) if !touched[g] => {
                    let n = mesh.triangles[g];
                    let x = n.into_iter().find(|&v| v != a && v != b).unwrap_or(c);
                    if x == c {
                        // The neighbour is the same three vertices: a flat pillow, left to the validation.
                        continue;
                    }
                    mesh.triangles[g] = [b, c, x];
                    added.push([c, a, x]);
                    touched[g] = true;
                }
                Some(_) => continue,
                // The long edge is on the boundary: the face only filled a notch of it.
                None => {}
            }
            touched[f] = true;
            removed[f] = true;
            taken_out += 1;
        }
        let mut f = 0;
        mesh.triangles.retain(|_| {
            f += 1;
            !removed[f - 1]
        });
        mesh.triangles.extend(added);
    }
    taken_out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit square as two triangles, with a vertex at the middle of its
    /// bottom edge and the flat face that mends the T-junction there.
    fn square_with_a_flat_face() -> IndexedMesh {
        IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.0, 0.0]],
            triangles: vec![[0, 1, 2], [0, 2, 3], [1, 0, 4]],
        }
    }

    #[test]
    fn the_neighbour_across_the_long_edge_is_split_at_the_middle_corner() {
        let mut mesh = square_with_a_flat_face();
        assert_eq!(split_collinear_faces(&mut mesh), 1);
        assert_eq!(mesh.triangles.len(), 3);
        assert!(mesh.triangles.iter().all(|t| !is_collinear(&mesh.positions, t)), "{:?}", mesh.triangles);
        // The square's area is kept and every edge but the boundary has two faces.
        let area: f64 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum();
        assert!((area - 1.0).abs() < 1e-12, "area {area}");
        assert!(crate::mesh::SurfaceMesh::new(&mesh).is_ok());
    }

    #[test]
    fn a_flat_face_on_the_boundary_is_dropped() {
        // The flat face alone on its long edge: the square's bottom edge is 0 → 4 → 1.
        let mut mesh = IndexedMesh {
            positions: square_with_a_flat_face().positions,
            triangles: vec![[0, 4, 2], [4, 1, 2], [0, 2, 3], [0, 1, 4]],
        };
        assert_eq!(split_collinear_faces(&mut mesh), 1);
        assert_eq!(mesh.triangles, vec![[0, 4, 2], [4, 1, 2], [0, 2, 3]]);
    }
}
