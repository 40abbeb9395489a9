//! Cap triangles: one corner of nearly 180°, its apex almost on the
//! opposite edge.
//!
//! A cap's normal is set by a height of a fraction of a percent of its long
//! edge, so where a tessellator closed a T-junction on a crease with one
//! (block.obj has 205 caps over 179°, all along its box edges) it points
//! between the two faces, and both of its short edges read as sharp. The
//! crease is then doubled, with a sector of 0.1–0.2° between the two copies
//! that the cross field would have to open into a quarter turn
//! ([`crate::field`]'s sector opening). Flipping the cap's long edge joins
//! the apex to the far corner of the neighbouring triangle: both new
//! triangles lie in the neighbour's plane (the apex is on its edge, to the
//! cap's height), so the surface moves by at most that height and the
//! crease runs once, through the apex.

use super::{IndexedMesh, SurfaceMesh, Vec3};
use std::collections::HashSet;

/// A triangle with a corner above this angle is a cap.
pub const CAP_ANGLE: f64 = 179.0 * std::f64::consts::PI / 180.0;

/// Passes over the faces at most (a flip can leave a new cap next to it).
const MAX_PASSES: usize = 8;

/// `mesh` with the long edge of every cap ([`CAP_ANGLE`]) flipped where the
/// flip is valid: the edge is interior and not one of `fixed` (a user's
/// feature edges, as vertex pairs), the apex and the far corner are not
/// adjacent yet, and both new triangles face the way the neighbour did.
/// Returns the mesh and the number of flips (0: `mesh` itself, unchanged).
pub fn flip_caps(mesh: SurfaceMesh, fixed: &[[u32; 2]]) -> (SurfaceMesh, usize) {
    let fixed: HashSet<[u32; 2]> = fixed.iter().map(|&[i, j]| [i.min(j), i.max(j)]).collect();
    let p = mesh.positions();
    let mut connectivity = mesh.connectivity().clone();
    let mut flips = 0;
    for _ in 0..MAX_PASSES {
        let before = flips;
        for f in connectivity.faces() {
            let corner = |h| {
                let (a, b, c) = (p[connectivity.tail(h)], p[connectivity.head(h)], p[connectivity.tail(connectivity.prev(h))]);
                (b - a).angle(&(c - a))
            };
            let Some(apex) = connectivity.face_halfedges(f).into_iter().find(|&h| corner(h) > CAP_ANGLE) else { continue };
            // The long edge is opposite the apex; the neighbour is beyond it.
            let long = connectivity.next(apex);
            let beyond = connectivity.twin(long);
            if connectivity.is_boundary_halfedge(beyond) {
                continue;
            }
            let (a, b) = (connectivity.tail(long), connectivity.head(long));
            if fixed.contains(&[a.0.min(b.0), a.0.max(b.0)]) {
                continue;
            }
            let (c, d) = (connectivity.tail(apex), connectivity.tail(connectivity.prev(beyond)));
            if c == d || connectivity.outgoing(c).any(|h| connectivity.head(h) == d) {
                continue;
            }
            let normal = |x: Vec3, y: Vec3, z: Vec3| (y - x).cross(&(z - x));
            let neighbour = normal(p[b], p[a], p[d]);
            // After the flip: (c, d, b) and (d, c, a), with `long` = c–d.
            let faces_along = |n: Vec3| n.dot(&neighbour) > 0.0;
            if faces_along(normal(p[c], p[d], p[b])) && faces_along(normal(p[d], p[c], p[a])) {
                connectivity.flip_edge(connectivity.edge(long));
                flips += 1;
            }
        }
        if flips == before {
            break;
        }
    }
    if flips == 0 {
        return (mesh, 0);
    }
    let positions = p.as_slice().iter().map(|x| [x.x, x.y, x.z]).collect();
    let flipped = IndexedMesh { positions, triangles: connectivity.triangles() };
    // The flips keep the surface manifold and oriented; a mesh the checks
    // would still reject (a new triangle collinear to rounding) stays as it was.
    match SurfaceMesh::new(&flipped) {
        Ok(flipped) => (flipped, flips),
        Err(_) => (mesh, 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::features::{detect_features, FeatureOptions};
    use crate::mesh::corner_angles;

    /// A crease along the x axis between a top face (towards −y) and a side
    /// face (towards −z), the top one meeting it at vertex 4, 1.4e-4 off the
    /// crease's midpoint, with the cap 0-1-4 closing the T-junction. The cap
    /// makes three interior sharp edges (the crease doubled: 0-1 on the
    /// side, 0-4-1 on the top); after its long edge 0-1 is flipped the crease
    /// is 0-4-1 alone and no corner is near 180°.
    #[test]
    fn a_cap_on_a_crease_is_flipped_into_the_face_beside_it() {
        let mesh = SurfaceMesh::new(&IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, -1.0, 0.0], [1.0, 0.0, -1.0], [1.0, -1e-4, 1e-4]],
            triangles: vec![[0, 4, 2], [4, 1, 2], [0, 1, 4], [1, 0, 3]],
        })
        .unwrap();
        let interior_sharp = |m: &SurfaceMesh| {
            let f = detect_features(m, &FeatureOptions::default().with_min_curve_edges(0)).unwrap();
            m.edges().filter(|&e| f.is_feature[e] && !m.is_boundary_edge(e)).count()
        };
        let largest_corner =
            |m: &SurfaceMesh| corner_angles(m.connectivity(), &m.edge_lengths()).iter().fold(0.0, |l, (_, &a)| f64::max(l, a));
        assert_eq!(interior_sharp(&mesh), 3);
        assert!(largest_corner(&mesh) > CAP_ANGLE);
        let faces = mesh.face_count();
        // A user's feature edge is never flipped.
        let (kept, none) = flip_caps(mesh.clone(), &[[1, 0]]);
        assert_eq!((none, kept.connectivity().triangles()), (0, mesh.connectivity().triangles()));
        let (flipped, flips) = flip_caps(mesh, &[]);
        assert_eq!(flips, 1);
        assert_eq!(flipped.face_count(), faces);
        assert_eq!(interior_sharp(&flipped), 2);
        assert!(largest_corner(&flipped) < CAP_ANGLE);
        // A mesh without caps comes back unchanged.
        let triangles = flipped.connectivity().triangles();
        let (same, none) = flip_caps(flipped, &[]);
        assert_eq!((none, same.connectivity().triangles()), (0, triangles));
    }
}
