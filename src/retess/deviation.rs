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
use crate::quad::{PrimitiveGrid, SurfaceSamples};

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
    // The quality report's dense samples, in their order (triangle by
    // triangle, so that consecutive samples are near each other).
    SurfaceSamples::of(triangles).points.iter().for_each(&mut visit);
    largest
}
