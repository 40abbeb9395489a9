//! Stage 0, the re-tessellation: its guarantees checked on the result with
//! this file's own measures (topology from the triangles, closest points by
//! a grid over the input) on generated CAD-like meshes (fans, needles,
//! creases) and on shared ones.

mod common;

use ricciquad::features::{detect_features, FeatureOptions, Features};
use ricciquad::mesh::{face_components, shapes, topology, SurfaceMesh};
use ricciquad::pipeline::{remesh, RemeshOptions};
use ricciquad::quad::{hausdorff_distance, PrimitiveGrid, QuadMesh};
use ricciquad::retess::{min_angle_degrees, retessellate, RetessOptions, Retessellation};

fn retessellated(mesh: &SurfaceMesh, edge_length: f64) -> (Features, Retessellation) {
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    let result = retessellate(mesh, &features, &RetessOptions::with_edge_length(edge_length)).expect("re-tessellates");
    (features, result)
}

/// Every guarantee of the stage that holds on any input: the same topology,
/// the same corners and curves, every vertex on the input surface and every
/// feature vertex on an input feature edge, every boundary edge a feature.
fn assert_keeps_the_input(input: &SurfaceMesh, input_features: &Features, r: &Retessellation) {
    let (before, after) = (topology(input.connectivity()), topology(r.mesh.connectivity()));
    assert_eq!(
        (before.euler_characteristic, before.genus, before.boundary_loops),
        (after.euler_characteristic, after.genus, after.boundary_loops)
    );
    assert_eq!(face_components(r.mesh.connectivity()).1, face_components(input.connectivity()).1);

    let position = |m: &SurfaceMesh, v| m.positions()[v];
    let mut corners_before: Vec<[u64; 3]> =
        input_features.corners.iter().map(|&v| position(input, v).map(f64::to_bits).into()).collect();
    let mut corners_after: Vec<[u64; 3]> =
        r.features.corners.iter().map(|&v| position(&r.mesh, v).map(f64::to_bits).into()).collect();
    corners_before.sort_unstable();
    corners_after.sort_unstable();
    assert_eq!(corners_before, corners_after, "every corner kept, in place");
    assert_eq!(r.features.curves.len(), input_features.curves.len());
    let closed = |f: &Features| f.curves.iter().filter(|c| c.closed).count();
    assert_eq!(closed(&r.features), closed(input_features));

    let diagonal = input.bbox_diagonal();
    let p = input.positions();
    let faces = PrimitiveGrid::triangles(input.faces().map(|f| input.face_vertices(f).map(|v| p[v])).collect());
    let segments =
        PrimitiveGrid::segments(input_features.edges.iter().map(|&e| input.edge_vertices(e).map(|v| p[v])).collect());
    for v in r.mesh.vertices() {
        let q = r.mesh.positions()[v];
        let d = faces.closest(&q).unwrap().distance;
        assert!(d <= 1e-9 * diagonal, "vertex {v} is {d} off the input");
    }
    for &e in &r.features.edges {
        for v in r.mesh.edge_vertices(e) {
            let d = segments.closest(&r.mesh.positions()[v]).unwrap().distance;
            assert!(d <= 1e-9 * diagonal, "feature vertex {v} is {d} off the input's feature edges");
        }
    }
    for e in r.mesh.edges() {
        assert!(!r.mesh.is_boundary_edge(e) || r.features.is_feature[e]);
    }
    assert_eq!(r.report.triangles_after, r.mesh.face_count());
}

/// A CAD-style cylinder: two fans of valence 48 and side triangles of
/// 7° (height 1, width 0.13), the two rims sharp. Afterwards no triangle
/// has an angle under 20°, and the surface moved by under 0.1% of the
/// diagonal.
#[test]
fn a_fanned_cylinder_gets_well_shaped_triangles_on_the_same_surface() {
    let mesh = SurfaceMesh::new(&common::fanned_cylinder(48, 1)).unwrap();
    assert!(min_angle_degrees(&mesh) < 8.0);
    let (features, r) = retessellated(&mesh, 0.15);
    assert_keeps_the_input(&mesh, &features, &r);
    assert_eq!(r.report.small_angle_triangles, 0, "{:?}", r.report);
    assert!(r.report.min_angle_after >= 20.0, "{:?}", r.report);
    assert!(r.report.hausdorff <= 1e-3, "{:?}", r.report);
    let degree = |m: &SurfaceMesh| m.vertices().map(|v| m.vertex_degree(v)).max().unwrap();
    assert!(degree(&r.mesh) <= 12, "the fans are gone: valence {}", degree(&r.mesh));
}

/// A coarsely faceted cylinder (16 sides, each rim turning by 22.5° at
/// every vertex) at triangles a little shorter than its sides (0.3 against
/// 0.39), so that splits leave its kinks off-centre: a rim vertex may
/// slide along the rim or be collapsed only while the chords stay within
/// the deviation budget, so every kink of the input rims stays on the
/// re-tessellated rims (sliding them, as smoothing did, cut the corners of
/// the polygon by 0.5% of the diagonal and the quads followed the cut).
#[test]
fn a_faceted_rim_keeps_its_kinks() {
    let mesh = SurfaceMesh::new(&common::fanned_cylinder(16, 1)).unwrap();
    let (features, r) = retessellated(&mesh, 0.3);
    assert_keeps_the_input(&mesh, &features, &r);
    let budget = RetessOptions::with_edge_length(0.3).max_deviation * mesh.bbox_diagonal();
    let p = r.mesh.positions();
    let rims = PrimitiveGrid::segments(r.features.edges.iter().map(|&e| r.mesh.edge_vertices(e).map(|v| p[v])).collect());
    for &e in &features.edges {
        for v in mesh.edge_vertices(e) {
            let d = rims.closest(&mesh.positions()[v]).unwrap().distance;
            assert!(d <= budget, "input rim vertex {v} is {d} off the re-tessellated rims (budget {budget})");
        }
    }
}

/// A cube (eight corners, twelve straight creases) made coarser and finer:
/// the creases and corners stay, and the triangle count follows the
/// requested length.
#[test]
fn a_cube_keeps_its_corners_and_creases_at_any_length() {
    let mesh = SurfaceMesh::new(&shapes::cube(4)).unwrap();
    let mut counts = Vec::new();
    for length in [0.5, 0.2, 0.1] {
        let (features, r) = retessellated(&mesh, length);
        assert_keeps_the_input(&mesh, &features, &r);
        assert_eq!(r.features.corners.len(), 8);
        assert!(r.report.min_angle_after >= 20.0, "at {length}: {:?}", r.report);
        assert!(r.report.hausdorff <= 1e-9, "a cube's faces are flat: {:?}", r.report);
        counts.push(r.mesh.face_count());
    }
    assert!(counts[0] < counts[1] && counts[1] < counts[2], "{counts:?}");
}

/// A smooth closed surface of genus one, no features.
#[test]
fn a_torus_keeps_its_genus_and_stays_close() {
    let mesh = SurfaceMesh::new(&shapes::torus(48, 24, 2.0, 0.6)).unwrap();
    let (features, r) = retessellated(&mesh, 0.2);
    assert!(features.edges.is_empty());
    assert_keeps_the_input(&mesh, &features, &r);
    assert!(r.report.hausdorff <= 1e-3, "{:?}", r.report);
    assert_eq!(r.report.small_angle_triangles, 0, "{:?}", r.report);
}

/// Shared CAD meshes at the quad edge length of their default density.
#[test]
fn shared_cad_meshes_keep_topology_features_and_surface() {
    // Non-exempt triangles with an angle under 20° at most (measured:
    // fandisk 1, a sliver with its three vertices on constrained curves;
    // joint 0).
    for (name, small_angles) in [("fandisk.off", 1), ("joint.off", 0)] {
        let Some(mesh) = common::load_shared(name) else { return };
        let area: f64 = ricciquad::mesh::face_areas(mesh.connectivity(), &mesh.edge_lengths()).as_slice().iter().sum();
        let (features, r) = retessellated(&mesh, (area / mesh.vertex_count() as f64).sqrt());
        assert_keeps_the_input(&mesh, &features, &r);
        assert!(r.report.min_angle_after >= r.report.min_angle_before.min(10.0), "{name}: {:?}", r.report);
        assert!(r.report.small_angle_triangles <= small_angles, "{name}: {:?}", r.report);
        // Measured: fandisk 0.17%, joint 0.36%: the goal of 0.1% is not met on
        // every input yet (docs/ARCHITECTURE.md, "Current limits").
        assert!(r.report.hausdorff <= 4e-3, "{name}: {:?}", r.report);
        // The stage's own measure (early-break sampling) is the quality
        // report's dense two-sided distance, not an estimate of it.
        let dense = hausdorff_distance(&QuadMesh::from_triangles(&r.mesh), &mesh).relative;
        assert!((dense - r.report.hausdorff).abs() <= 1e-12, "{name}: {dense} vs {}", r.report.hausdorff);
    }
}

/// The whole pipeline with the stage on: a valid all-quad mesh, the stage
/// reported, and the quality report measured against the input (its
/// sample of the input is the input's, not the re-tessellated mesh's).
#[test]
fn the_pipeline_runs_on_the_retessellated_mesh_and_reports_against_the_input() {
    let mesh = SurfaceMesh::new(&common::fanned_cylinder(48, 4)).unwrap();
    let mut options = RemeshOptions::default();
    options.retessellate = true;
    options.param = options.param.with_target_faces(400);
    let result = remesh(&mesh, &options, &mut |_| {}).expect("remeshes");
    let component = &result.report.components[0];
    let stage = component.retessellation.as_ref().expect("stage 0 ran");
    assert_eq!(stage.triangles_before, mesh.face_count());
    assert_eq!(result.stages[0].input.face_count(), mesh.face_count());
    assert_ne!(result.stages[0].mesh.face_count(), mesh.face_count());
    assert!(result.quad_mesh.polygons.is_empty() && !result.quad_mesh.quads.is_empty());
    assert!(result.report.quad.hausdorff.relative < 0.01, "{:?}", result.report.quad.hausdorff);
    assert!(result.report.timings_ms.retessellation.is_some_and(|ms| ms > 0.0));
    options.retessellate = false;
    let off = remesh(&mesh, &options, &mut |_| {}).unwrap();
    assert!(off.report.components[0].retessellation.is_none());
    assert_eq!(off.stages[0].mesh.face_count(), mesh.face_count());
}

/// An open square (one boundary loop, four corners where the boundary
/// turns): the boundary stays one loop of feature edges through the same
/// corners, with no vertex off the plane.
#[test]
fn an_open_square_keeps_its_boundary_and_corners() {
    let mesh = SurfaceMesh::new(&shapes::square_grid(6)).unwrap();
    for length in [0.4, 0.1] {
        let (features, r) = retessellated(&mesh, length);
        assert_keeps_the_input(&mesh, &features, &r);
        assert_eq!(topology(r.mesh.connectivity()).boundary_loops, 1);
        assert!(r.report.min_angle_after >= 20.0, "at {length}: {:?}", r.report);
    }
}

/// Two components (a torus and a cube beside it) through the pipeline with
/// stage 0 on: each is re-tessellated on its own and comes out valid.
#[test]
fn every_component_is_retessellated_on_its_own() {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let torus = shapes::torus(32, 16, 2.0, 0.6);
    let cube = shapes::transformed(&shapes::cube(4), identity, [6.0, 0.0, 0.0]);
    let mesh = SurfaceMesh::new(&shapes::concatenate(&[torus, cube])).unwrap();
    let mut options = RemeshOptions::default();
    options.retessellate = true;
    options.param = options.param.with_target_faces(800);
    let result = remesh(&mesh, &options, &mut |_| {}).expect("remeshes");
    assert_eq!(result.report.components.len(), 2);
    assert!(result.report.components.iter().all(|c| c.retessellation.is_some()));
    assert!(result.quad_mesh.polygons.is_empty());
    for stage in &result.stages {
        let (before, after) = (topology(stage.input.connectivity()), topology(stage.mesh.connectivity()));
        assert_eq!((before.genus, before.boundary_loops), (after.genus, after.boundary_loops));
    }
}

/// An open square grid with two sharp ears on its lower side: triangles of
/// one face each whose tip, a boundary vertex, has a corner of 19°. On its
/// single face the field cannot turn at the tip, so it would be a cone of
/// angle 0 (2 quarters on the boundary). Stage 0 leaves no such spike (it
/// splits the edge opposite, [`RetessReport::opened_spikes`]) and the
/// method runs through; on the user's own triangles the tip is a typed
/// `impossible_cone`, never an internal error.
#[test]
fn boundary_spikes_get_an_interior_edge_and_the_method_runs_through() {
    let n = 8;
    let mut grid = shapes::square_grid(n);
    for i in [2, 5] {
        let (a, b) = (i as u32, i as u32 + 1);
        let apex = grid.positions.len() as u32;
        grid.positions.push([(i as f64 + 0.5) / n as f64, -3.0 / n as f64, 0.0]);
        grid.triangles.push([b, a, apex]);
    }
    let mesh = SurfaceMesh::new(&grid).unwrap();
    let (features, r) = retessellated(&mesh, 1.0 / n as f64);
    assert_keeps_the_input(&mesh, &features, &r);
    assert!(r.report.opened_spikes >= 2, "{:?}", r.report);
    let out = &r.mesh;
    for v in out.vertices().filter(|&v| out.is_boundary_vertex(v)) {
        let fan: Vec<_> = out.outgoing(v).filter_map(|h| out.face(h)).collect();
        if let [f] = fan[..] {
            let p = out.positions();
            let corner = out.face_vertices(f).iter().position(|&w| w == v).unwrap();
            let [a, b, c] = out.face_vertices(f);
            let [q, s] = [[b, c], [c, a], [a, b]][corner];
            let angle = (p[q] - p[v]).angle(&(p[s] - p[v])).to_degrees();
            assert!(angle >= 45.0, "boundary vertex {v} ({a:?} {b:?} {c:?}) is a spike of {angle:.1}° on one face");
        }
    }
    let result = remesh(&mesh, &RemeshOptions::default(), &mut |_| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(result.quad_mesh.polygons.is_empty() && !result.quad_mesh.quads.is_empty());
    let mut own_triangles = RemeshOptions::default();
    own_triangles.retessellate = false;
    match remesh(&mesh, &own_triangles, &mut |_| {}) {
        Ok(result) => assert!(result.quad_mesh.polygons.is_empty()),
        Err(error) => assert_eq!(error.code(), "impossible_cone", "{error}"),
    }
}
