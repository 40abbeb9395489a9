//! The isometric immersion of the cut disk (paper §3.3, pipeline step 3):
//! triangles unfolded one after another across the uncut edges, with the
//! Ricci flow's flat metric carried to the input triangulation.
//!
//! The metric is the conformal scaling `l_ij = e^{(u_i+u_j)/2}·l̄_ij` of the
//! input edge lengths `l̄` (the discrete conformal vertex scaling of the
//! paper, §3.2). Where the Ricci flow kept the input triangulation this is
//! exactly its flat cone metric and the unfolding is isometric; where it
//! flipped edges, some input triangles under these lengths are not flat
//! around their vertices (or even violate the triangle inequality, in which
//! case that face keeps its input shape scaled by `e^{mean u}`), and the
//! unfolding accumulates the angle error along the breadth-first tree. That
//! is acceptable because the immersion is only the *starting value* of the
//! Poisson solve (paper §4, Fig. 9), never its result.

use crate::cut::CutMesh;
use crate::mesh::{angle_from_lengths, triangle_area_from_lengths, EdgeData, FaceData, FaceId, HalfedgeMesh, VertexData};
use std::collections::VecDeque;

/// Per face, the lengths of its three edges (in `face_halfedges` order) under
/// the conformal factors `u`; the input shape scaled by `e^{mean u}` where
/// the scaled lengths are not a triangle.
pub fn conformal_face_lengths(mesh: &HalfedgeMesh, input_lengths: &EdgeData<f64>, u: &VertexData<f64>) -> FaceData<[f64; 3]> {
    FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let hs = mesh.face_halfedges(f);
                let scaled = hs.map(|h| {
                    let (a, b) = (mesh.tail(h), mesh.head(h));
                    ((u[a] + u[b]) / 2.0).exp() * input_lengths[mesh.edge(h)]
                });
                if triangle_area_from_lengths(scaled[0], scaled[1], scaled[2]) > 0.0 {
                    scaled
                } else {
                    let mean = mesh.face_vertices(f).iter().map(|&v| u[v]).sum::<f64>() / 3.0;
                    hs.map(|h| mean.exp() * input_lengths[mesh.edge(h)])
                }
            })
            .collect(),
    )
}

/// Planar position of every cut-mesh vertex: the first face is placed at the
/// origin along the x axis, every further face is unfolded from an already
/// placed neighbour across an uncut edge (breadth first). O(F).
pub fn immerse(cut: &CutMesh, face_lengths: &FaceData<[f64; 3]>) -> Vec<[f64; 2]> {
    let disk = &cut.disk;
    let mut position: Vec<Option<[f64; 2]>> = vec![None; cut.vertex_count()];
    let mut placed = FaceData::filled(disk.face_count(), false);
    let mut queue = VecDeque::new();
    for seed in disk.faces() {
        if placed[seed] {
            continue;
        }
        place_seed(disk, face_lengths, seed, &mut position);
        placed[seed] = true;
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            for h in disk.face_halfedges(f) {
                let Some(g) = disk.face(disk.twin(h)) else { continue };
                if placed[g] {
                    continue;
                }
                unfold(disk, face_lengths, g, &mut position);
                placed[g] = true;
                queue.push_back(g);
            }
        }
    }
    position.into_iter().map(|p| p.unwrap_or([0.0, 0.0])).collect()
}

/// Index of halfedge `h` within its face (0, 1, 2 in `face_halfedges` order).
fn slot(disk: &HalfedgeMesh, f: FaceId, h: crate::mesh::HalfedgeId) -> usize {
    disk.face_halfedges(f).iter().position(|&x| x == h).expect("halfedge of its face")
}

fn place_seed(disk: &HalfedgeMesh, lengths: &FaceData<[f64; 3]>, f: FaceId, position: &mut [Option<[f64; 2]>]) {
    let [l0, l1, l2] = lengths[f];
    let [a, b, c] = disk.face_vertices(f);
    let alpha = angle_from_lengths(l0, l2, l1);
    position[a.idx()].get_or_insert([0.0, 0.0]);
    position[b.idx()].get_or_insert([l0, 0.0]);
    position[c.idx()].get_or_insert([l2 * alpha.cos(), l2 * alpha.sin()]);
}

/// Places the vertices of `g` that are not placed yet, from two that are.
fn unfold(disk: &HalfedgeMesh, lengths: &FaceData<[f64; 3]>, g: FaceId, position: &mut [Option<[f64; 2]>]) {
    let hs = disk.face_halfedges(g);
    // Find a halfedge a→b of g with both ends placed; its opposite corner is c.
    let Some(&h) = hs.iter().find(|&&h| position[disk.tail(h).idx()].is_some() && position[disk.head(h).idx()].is_some())
    else {
        return;
    };
    let i = slot(disk, g, h);
    let l = lengths[g];
    let (l_ab, l_bc, l_ca) = (l[i], l[(i + 1) % 3], l[(i + 2) % 3]);
    let c = disk.tail(disk.prev(h));
    if position[c.idx()].is_some() {
        return;
    }
    let pa = position[disk.tail(h).idx()].expect("placed");
    let pb = position[disk.head(h).idx()].expect("placed");
    let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
    let base = dy.atan2(dx);
    // The face is CCW a → b → c, so c lies at the corner angle of a, turned left from a→b.
    let alpha = angle_from_lengths(l_ab, l_ca, l_bc);
    position[c.idx()] = Some([pa[0] + l_ca * (base + alpha).cos(), pa[1] + l_ca * (base + alpha).sin()]);
}
