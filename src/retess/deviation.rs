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
use crate::quad::{directed_distance, face_neighbors, PrimitiveGrid, SurfaceSamples};

/// Two-sided Hausdorff distance between `output` and `input` (absolute),
/// `input_grid` being the grid over the input's faces in face order.
pub(super) fn hausdorff(output: &SurfaceMesh, input: &SurfaceMesh, input_grid: &PrimitiveGrid) -> f64 {
    let output_triangles = output.face_triangles();
    let forward = directed(input_grid, &face_neighbors(input), output.positions().as_slice(), &output_triangles);
    let output_grid = PrimitiveGrid::triangles(output_triangles);
    let backward = directed(&output_grid, &face_neighbors(output), input.positions().as_slice(), &input.face_triangles());
    forward.max(backward)
}

/// The largest distance from `vertices` and the quality report's dense
/// samples of `triangles` (in their order, triangle by triangle, so that
/// consecutive samples are near each other) to `grid`.
fn directed(grid: &PrimitiveGrid, neighbors: &[[u32; 3]], vertices: &[Vec3], triangles: &[[Vec3; 3]]) -> f64 {
    let samples = SurfaceSamples::of(triangles);
    directed_distance(grid, neighbors, vertices.iter().chain(&samples.points).copied(), 0).max
}
