//! Welding vertices that are the same point up to rounding: the first step
//! of every load ([`crate::input`]) and of [`repair`](super::repair).
//!
//! CAD exporters write the corners of adjacent facets separately, and their
//! coordinates can differ in the last bits (y = −1.7e−17 against 0.0 in
//! trimesh's `angle_block.STL`); an exact weld leaves these as cracks and
//! pinched vertices. A distance weld relative to the bounding-box diagonal
//! closes them: on the thirteen raw CAD and scan exports of the test set,
//! every tolerance between 2e−15 and 4e−7 of the diagonal gives the right
//! topology (below, cracks stay; at 1e−6 real edges of 6e−8 on a 0.11
//! diagonal collapse), hence the default [`DEFAULT_WELD_TOLERANCE`] of 1e−9.

use serde::Serialize;
use std::collections::HashMap;

use crate::mesh::{has_repeated_vertex, IndexedMesh};

/// The default weld tolerance, as a fraction of the bounding-box diagonal.
pub const DEFAULT_WELD_TOLERANCE: f64 = 1e-9;

/// Checks a user's weld tolerance: a fraction of the bounding-box diagonal
/// in [0, 1) (0 welds exactly coincident positions only).
///
/// # Errors
/// The reason, for a negative, non-finite or too large value.
pub fn weld_tolerance(fraction: f64) -> Result<f64, String> {
    if (0.0..1.0).contains(&fraction) {
        Ok(fraction)
    } else {
        Err(format!("must be a fraction of the bounding-box diagonal in [0, 1) (0: exact duplicates only), got {fraction}"))
    }
}

/// What [`weld_vertices`] changed: the `weld` record of the input summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WeldReport {
    /// The tolerance used, as a fraction of the bounding-box diagonal.
    pub tolerance: f64,
    /// Vertices used by a face that were merged into another one (the drop
    /// in the number of used vertices).
    pub merged_vertices: usize,
    /// Faces with two corners on one vertex, removed: the weld merged them,
    /// or the file named the vertex twice (an STL facet with two equal
    /// corners). Such a face has no area, and its two other edges run
    /// between the same two vertices both ways, so removing it leaves the
    /// faces around it joined: it opens no hole.
    pub dropped_faces: usize,
    /// Vertex copies kept apart because merging them would have joined
    /// separate fans of faces at one point (a pinch, which no manifold has).
    pub kept_apart: usize,
    /// Faces turned over after the weld so that every component is
    /// consistently oriented, towards the side most of its faces had
    /// ([`super::orient_consistently`]; left to `repair` when it runs).
    pub reoriented_faces: usize,
    /// Faces with three distinct but collinear corners (zero area) taken
    /// out by splitting the neighbour across their long edge at the middle
    /// corner ([`super::split_collinear_faces`]; `repair` drops them instead).
    pub collinear_faces: usize,
}

/// Welds the vertices of `mesh` closer than `tolerance × diagonal` (through
/// chains of close pairs) into the one with the smallest index, drops the
/// faces this collapses and undoes merges that would pinch, as reported.
/// Positions are not moved and not removed (unused ones stay unused).
pub fn weld_vertices(mesh: &mut IndexedMesh, tolerance: f64) -> WeldReport {
    let used_before = used_vertex_count(mesh);
    let representative = weld_representatives(&mesh.positions, tolerance);
    let merged: Vec<bool> = (0..mesh.positions.len()).map(|i| representative[i] as usize != i).collect();
    let mut targets = vec![false; mesh.positions.len()];
    for (i, &r) in representative.iter().enumerate() {
        if merged[i] {
            targets[r as usize] = true;
        }
    }
    let before = mesh.triangles.len();
    // The faces kept, as they were: a merge that would pinch is undone by
    // giving a fan back the vertex its faces named.
    let mut original = Vec::with_capacity(before);
    mesh.triangles.retain_mut(|t| {
        let welded = t.map(|i| representative[i as usize]);
        let collapsed = has_repeated_vertex(&welded);
        if !collapsed {
            original.push(*t);
        }
        *t = welded;
        !collapsed
    });
    let dropped_faces = before - mesh.triangles.len();
    let merged_away = |f: usize, c: usize| {
        let named = original[f][c];
        (representative[named as usize] != named).then_some(named)
    };
    let kept_apart =
        super::split_non_manifold_vertices(&mut mesh.positions, &mut mesh.triangles, |v| targets[v as usize], merged_away);
    WeldReport {
        tolerance,
        merged_vertices: used_before.saturating_sub(used_vertex_count(mesh)),
        dropped_faces,
        kept_apart,
        reoriented_faces: 0,
        collinear_faces: 0,
    }
}

fn used_vertex_count(mesh: &IndexedMesh) -> usize {
    let mut used = vec![false; mesh.positions.len()];
    for &i in mesh.triangles.iter().flatten() {
        if let Some(slot) = used.get_mut(i as usize) {
            *slot = true;
        }
    }
    used.iter().filter(|&&u| u).count()
}

/// For every vertex, the vertex it is welded into (itself if none): the
/// smallest index within `tolerance × diagonal` through a chain of close
/// pairs. Non-finite positions weld with nothing and do not count towards
/// the diagonal.
fn weld_representatives(positions: &[[f64; 3]], tolerance: f64) -> Vec<u32> {
    let n = positions.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    let finite: Vec<usize> = (0..n).filter(|&i| positions[i].iter().all(|c| c.is_finite())).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &i in &finite {
        for k in 0..3 {
            lo[k] = lo[k].min(positions[i][k]);
            hi[k] = hi[k].max(positions[i][k]);
        }
    }
    let diagonal = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    let radius = tolerance * diagonal;
    // Hash grid with cells of the weld radius; close pairs lie in adjacent
    // cells. Exact welding keys on the bits (with −0 as 0).
    let cell = |p: &[f64; 3]| -> [i64; 3] {
        if radius > 0.0 {
            p.map(|c| (c / radius).floor() as i64)
        } else {
            p.map(|c| (if c == 0.0 { 0.0 } else { c }).to_bits() as i64)
        }
    };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::with_capacity(finite.len());
    for &i in &finite {
        grid.entry(cell(&positions[i])).or_default().push(i as u32);
    }
    let offsets: &[i64] = if radius > 0.0 { &[-1, 0, 1] } else { &[0] };
    for &i in &finite {
        let c = cell(&positions[i]);
        for dx in offsets {
            for dy in offsets {
                for dz in offsets {
                    let Some(bucket) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else { continue };
                    for &j in bucket {
                        let d2: f64 = (0..3).map(|k| (positions[i][k] - positions[j as usize][k]).powi(2)).sum();
                        if j as usize != i && d2 <= radius * radius {
                            let (a, b) = (find(&mut parent, i as u32), find(&mut parent, j));
                            parent[a.max(b) as usize] = a.min(b);
                        }
                    }
                }
            }
        }
    }
    (0..n as u32).map(|i| find(&mut parent, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{shapes, topology, SurfaceMesh};

    /// `mesh` as a triangle soup (three own corners per face), every corner
    /// moved by a pseudo-random offset of at most `noise` per coordinate.
    fn noisy_soup(mesh: &IndexedMesh, noise: f64) -> IndexedMesh {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut jitter = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * noise
        };
        IndexedMesh {
            positions: mesh.triangles.iter().flat_map(|t| t.map(|i| mesh.positions[i as usize].map(|c| c + jitter()))).collect(),
            triangles: (0..mesh.triangles.len() as u32).map(|f| [3 * f, 3 * f + 1, 3 * f + 2]).collect(),
        }
    }

    #[test]
    fn a_soup_with_rounding_noise_welds_into_one_closed_manifold() {
        let cube = shapes::cube(3);
        let mut soup = noisy_soup(&cube, 1e-16);
        assert_ne!(weld_representatives(&soup.positions, 0.0), (0..soup.positions.len() as u32).collect::<Vec<_>>());
        let report = weld_vertices(&mut soup, DEFAULT_WELD_TOLERANCE);
        soup.remove_unreferenced_vertices();
        let mesh = SurfaceMesh::new(&soup).expect("welded soup is a valid mesh");
        let t = topology(mesh.connectivity());
        assert_eq!((t.components, t.genus, t.boundary_loops), (1, 0, 0));
        assert_eq!(mesh.vertex_count(), cube.positions.len());
        assert_eq!(report.merged_vertices, 3 * cube.triangles.len() - cube.positions.len());
        assert_eq!((report.dropped_faces, report.kept_apart), (0, 0));
    }

    #[test]
    fn exact_welding_leaves_rounding_noise_as_cracks() {
        let cube = shapes::cube(3);
        let mut soup = noisy_soup(&cube, 1e-16);
        let report = weld_vertices(&mut soup, 0.0);
        soup.remove_unreferenced_vertices();
        assert!(report.merged_vertices < 3 * cube.triangles.len() - cube.positions.len(), "{report:?}");
        if let Ok(mesh) = SurfaceMesh::new(&soup) {
            let t = topology(mesh.connectivity());
            assert!(t.boundary_loops > 0 || t.components > 1, "cracks stay: {t:?}");
        }
    }

    #[test]
    fn short_real_edges_are_not_merged() {
        // A 0.1-size tetrahedron with one vertex split into two 6e-8 apart
        // (abc4.stl has real edges of 6e-8 on a 0.11 diagonal): a thin sliver.
        let mut tet = shapes::tetrahedron();
        for p in &mut tet.positions {
            *p = p.map(|c| c * 0.1);
        }
        tet.positions.push([tet.positions[3][0] + 6e-8, tet.positions[3][1], tet.positions[3][2]]);
        tet.triangles[1] = tet.triangles[1].map(|i| if i == 3 { 4 } else { i });
        let original = tet.clone();
        let report = weld_vertices(&mut tet, DEFAULT_WELD_TOLERANCE);
        assert_eq!(tet, original);
        assert_eq!((report.merged_vertices, report.dropped_faces, report.kept_apart), (0, 0, 0));
    }

    #[test]
    fn faces_on_two_equal_corners_are_dropped_and_counted() {
        let mut square = shapes::square_grid(2);
        let original = square.triangles.clone();
        let n = square.positions.len() as u32;
        // A sliver on the edge 4–5 whose apex is vertex 4 again, 1e-13 away.
        square.positions.push([0.5 + 1e-13, 0.5, 0.0]);
        square.triangles.push([4, 5, n]);
        // And a face that repeats a vertex in the file (an STL facet with
        // two equal corners): no area either, dropped the same way.
        square.triangles.push([0, 0, 1]);
        let report = weld_vertices(&mut square, DEFAULT_WELD_TOLERANCE);
        assert_eq!((report.merged_vertices, report.dropped_faces), (1, 2));
        assert_eq!(square.triangles, original, "the grid's own faces, untouched");
    }

    #[test]
    fn a_merge_that_would_pinch_two_fans_is_undone() {
        // Two triangles touching at one point through coincident vertices 0 and 3.
        let mut bowtie = IndexedMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]],
            triangles: vec![[0, 1, 2], [3, 4, 5]],
        };
        let original = bowtie.clone();
        let report = weld_vertices(&mut bowtie, DEFAULT_WELD_TOLERANCE);
        assert_eq!((report.merged_vertices, report.kept_apart), (0, 1));
        assert_eq!(bowtie, original, "each fan keeps the vertex it named");
        bowtie.remove_unreferenced_vertices();
        assert!(SurfaceMesh::new(&bowtie).is_ok());
    }

    #[test]
    fn tolerances_outside_zero_to_one_are_rejected() {
        assert_eq!(weld_tolerance(0.0), Ok(0.0));
        assert_eq!(weld_tolerance(1e-9), Ok(1e-9));
        for bad in [-1e-9, 1.0, 2.0, f64::NAN, f64::INFINITY] {
            assert!(weld_tolerance(bad).is_err(), "{bad}");
        }
    }
}
