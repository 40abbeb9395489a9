//! How far the re-tessellation strayed from the input: the two-sided
//! Hausdorff distance measured as the quality report measures it (Metro
//! sampling: every vertex and dense area-uniform samples of each surface
//! against the other, Cignoni, Rocchini, Scopigno 1998), with the early
//! break of Taha & Hanbury 2015 ("An efficient algorithm for calculating
//! the exact Hausdorff distance", §4.2): a directed maximum only needs the
//! samples that are farther than the largest distance found so far, and a
//! sample near the previous one is usually within it of the previous
//! sample's closest primitive, which one distance test shows. The maximum
//! is the same as without the break; most samples cost one triangle test
//! instead of a grid search.

use crate::mesh::{SurfaceMesh, Vec3};
use crate::quad::PrimitiveGrid;

/// Samples per face of each surface, at least [`MIN_SAMPLES`] and at most
/// [`MAX_SAMPLES`] per surface: the quality report's density
/// (`quad::report`'s `HAUSDORFF_SAMPLES_PER_FACE` and its bounds), so that
/// the stage reports the distance the report would measure.
const SAMPLES_PER_FACE: usize = 20;
const MIN_SAMPLES: usize = 100_000;
const MAX_SAMPLES: usize = 400_000;

/// Two-sided Hausdorff distance between `output` and `input` (absolute),
/// `input_grid` being the grid over the input's faces in face order.
pub(super) fn hausdorff(output: &SurfaceMesh, input: &SurfaceMesh, input_grid: &PrimitiveGrid) -> f64 {
    let output_triangles = triangles(output);
    let forward = directed(input_grid, &face_neighbors(input), output.positions().as_slice(), &output_triangles);
    let output_grid = PrimitiveGrid::triangles(output_triangles);
    let backward = directed(&output_grid, &face_neighbors(output), input.positions().as_slice(), &triangles(input));
    forward.max(backward)
}

fn triangles(mesh: &SurfaceMesh) -> Vec<[Vec3; 3]> {
    let p = mesh.positions();
    mesh.faces().map(|f| mesh.face_vertices(f).map(|v| p[v])).collect()
}

/// The faces across the three edges of every face (itself across a boundary edge).
fn face_neighbors(mesh: &SurfaceMesh) -> Vec<[u32; 3]> {
    mesh.faces()
        .map(|f| {
            let mut out = [f.0; 3];
            for (slot, h) in out.iter_mut().zip(mesh.face_halfedges(f)) {
                if let Some(g) = mesh.face(mesh.twin(h)) {
                    *slot = g.0;
                }
            }
            out
        })
        .collect()
}

/// The largest distance from `vertices` and the samples of `triangles` to
/// the primitives of `grid` (faces, `neighbors` their adjacency), with the
/// early break (see the module docs): a sample within the largest distance
/// so far of the previous sample's closest face or of a face next to it
/// needs no search.
fn directed(grid: &PrimitiveGrid, neighbors: &[[u32; 3]], vertices: &[Vec3], triangles: &[[Vec3; 3]]) -> f64 {
    let mut largest = 0.0f64;
    let mut seed: Option<usize> = None;
    let mut visit = |p: &Vec3| {
        if let Some(k) = seed {
            let near = |k: usize| grid.distance_to_primitive(k, p) <= largest;
            if near(k) {
                return;
            }
            if let Some(&next) = neighbors[k].iter().find(|&&g| near(g as usize)) {
                seed = Some(next as usize);
                return;
            }
        }
        if let Some(hit) = grid.closest_unless_within(p, largest) {
            largest = largest.max(hit.distance);
            seed = Some(hit.index);
        }
    };
    vertices.iter().for_each(&mut visit);
    let area = |t: &[Vec3; 3]| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm();
    let total: f64 = triangles.iter().map(area).sum();
    let budget = (SAMPLES_PER_FACE * triangles.len()).clamp(MIN_SAMPLES, MAX_SAMPLES);
    let per_area = if total > 0.0 { budget as f64 / total } else { 0.0 };
    for t in triangles {
        let m = ((area(t) * per_area).sqrt().round() as usize).max(1);
        sub_triangle_centroids(t, m, &mut visit);
    }
    largest
}

/// The centroids of the `m²` sub-triangles of `t` cut by lines parallel to
/// its sides at steps of 1/m: the quality report's stratified samples.
fn sub_triangle_centroids(t: &[Vec3; 3], m: usize, visit: &mut impl FnMut(&Vec3)) {
    let (e1, e2) = (t[1] - t[0], t[2] - t[0]);
    let step = 1.0 / m as f64;
    for i in 0..m {
        for j in 0..m - i {
            let (u, v) = (i as f64, j as f64);
            visit(&(t[0] + e1 * ((u + 1.0 / 3.0) * step) + e2 * ((v + 1.0 / 3.0) * step)));
            if i + j + 1 < m {
                visit(&(t[0] + e1 * ((u + 2.0 / 3.0) * step) + e2 * ((v + 2.0 / 3.0) * step)));
            }
        }
    }
}
