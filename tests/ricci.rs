//! Stage 3, dynamic discrete Ricci flow: convergence, exact cases (flat torus,
//! cube and square already flat with their corner cones), invariances,
//! impossible cones, and the shared meshes with the cross field's cones.

mod common;

use ricciquad::features::{detect_features, FeatureOptions};
use ricciquad::field::{compute_cross_field, FieldOptions};
use ricciquad::mesh::{shapes, IndexedMesh, SurfaceMesh, VertexData, VertexId};
use ricciquad::ricci::{farthest_quarter_cones, ricci_flow, ConformalMetric, CurvatureTargets, Gauge, RicciOptions};
use ricciquad::Error;
use std::f64::consts::PI;

fn build(input: &IndexedMesh) -> SurfaceMesh {
    SurfaceMesh::new(input).unwrap()
}

fn quarter_cones(mesh: &SurfaceMesh) -> CurvatureTargets {
    CurvatureTargets::from_quarter_indices(mesh, &farthest_quarter_cones(mesh, &mesh.edge_lengths()))
}

/// The cross field's quarter indices with default features (what `ricciquad ricci` uses).
fn field_quarters(mesh: &SurfaceMesh, options: &FieldOptions) -> VertexData<i32> {
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    compute_cross_field(mesh, &features, options).unwrap().vertex_index
}

/// Whether a quarter index leaves no positive cone angle: π/2·(4 − q) inside,
/// π/2·(2 − q) on the boundary.
fn impossible(mesh: &SurfaceMesh, v: VertexId, q: i32) -> bool {
    q >= if mesh.is_boundary_vertex(v) { 2 } else { 4 }
}

/// Runs the flow and checks the stage's guarantees on the result.
fn converge(mesh: &SurfaceMesh, targets: &CurvatureTargets, options: &RicciOptions) -> ConformalMetric {
    let metric = ricci_flow(mesh, targets, options).unwrap_or_else(|e| panic!("{e}"));
    metric.validate(options.tolerance).unwrap();
    assert!(metric.u.as_slice().iter().all(|u| u.is_finite()));
    assert_eq!(metric.diagnostics.residuals.len(), metric.diagnostics.iterations + 1);
    assert!(*metric.diagnostics.residuals.last().unwrap() < options.tolerance);
    // The convention l_ij = e^{(u_i+u_j)/2}·l̄_ij on the output triangulation.
    for e in metric.triangulation.edges() {
        let [a, b] = metric.triangulation.edge_vertices(e);
        let expected = (0.5 * (metric.u[a] + metric.u[b])).exp() * metric.base_lengths[e];
        assert!((metric.lengths[e] - expected).abs() <= 1e-12 * expected);
    }
    metric
}

fn spread(values: &VertexData<f64>) -> f64 {
    let s = values.as_slice();
    s.iter().copied().fold(f64::NEG_INFINITY, f64::max) - s.iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn torus_without_cones_becomes_flat() {
    let mesh = build(&shapes::torus(30, 12, 2.0, 0.8));
    let metric = converge(&mesh, &CurvatureTargets::flat(&mesh), &RicciOptions::DEFAULT);
    assert!(metric.curvature().as_slice().iter().all(|k| k.abs() < 1e-9));
    // The inner side of a torus of revolution is shrunk less than the outer one is: u must vary.
    assert!(spread(&metric.u) > 0.1, "u spread {}", spread(&metric.u));
    assert!(metric.diagnostics.iterations > 0);
}

#[test]
fn cube_with_its_eight_corner_cones_keeps_its_metric() {
    let input = shapes::cube(5);
    let mesh = build(&input);
    let corner = |p: &[f64; 3]| p.iter().all(|&c| c == 0.0 || c == 1.0);
    let quarters = VertexData::from_vec(input.positions.iter().map(|p| i32::from(corner(p))).collect());
    assert_eq!(quarters.as_slice().iter().sum::<i32>(), 8);
    let targets = CurvatureTargets::from_quarter_indices(&mesh, &quarters);
    let metric = converge(&mesh, &targets, &RicciOptions::DEFAULT);
    assert!(spread(&metric.u) < 1e-9, "u is not constant: spread {}", spread(&metric.u));
    assert!(metric.u.as_slice().iter().all(|u| u.abs() < 1e-9), "zero-mean gauge");
}

#[test]
fn square_with_four_corners_is_already_flat_and_a_disk_maps_to_a_circle() {
    let input = shapes::square_grid(8);
    let mesh = build(&input);
    let corner = |p: &[f64; 3]| (p[0] == 0.0 || p[0] == 1.0) && (p[1] == 0.0 || p[1] == 1.0);
    let quarters = VertexData::from_vec(input.positions.iter().map(|p| i32::from(corner(p))).collect());
    let metric = converge(&mesh, &CurvatureTargets::from_quarter_indices(&mesh, &quarters), &RicciOptions::DEFAULT);
    assert!(spread(&metric.u) < 1e-9);

    // "No cones": the boundary curvature 2π is spread by length, so the
    // corners must open up (large u change) while the interior stays flat.
    let targets = CurvatureTargets::no_cones(&mesh, &mesh.edge_lengths());
    assert!(targets.gauss_bonnet_error(&mesh) < 1e-12);
    let round = converge(&mesh, &targets, &RicciOptions::DEFAULT);
    let k = round.curvature();
    for v in mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)) {
        assert!(k[v].abs() < 1e-9);
    }
    assert!(spread(&round.u) > 0.5);
}

#[test]
fn scaling_the_input_shifts_u_by_exactly_the_gauge_constant() {
    let input = shapes::sphere(2);
    let scaled = IndexedMesh { positions: input.positions.iter().map(|p| p.map(|c| 10.0 * c)).collect(), ..input.clone() };
    let (mesh, big) = (build(&input), build(&scaled));
    let targets = quarter_cones(&mesh);
    assert_eq!(targets, quarter_cones(&big), "cone placement is scale-free");
    for gauge in [Gauge::ZeroMean, Gauge::UnitArea] {
        let options = RicciOptions::DEFAULT.with_gauge(gauge);
        let (a, b) = (converge(&mesh, &targets, &options), converge(&big, &targets, &options));
        // u_i ↦ u_i + c scales lengths by e^c: Σu = 0 keeps u and scales the
        // result by 10; unit area keeps the result and shifts u by −log 10.
        let (shift, scale) = if gauge == Gauge::ZeroMean { (0.0, 10.0) } else { (-(10.0_f64).ln(), 1.0) };
        for v in mesh.vertices() {
            assert!((b.u[v] - a.u[v] - shift).abs() < 1e-8, "{gauge:?} vertex {v}: {} vs {}", b.u[v], a.u[v]);
        }
        assert_eq!(a.triangulation.triangles(), b.triangulation.triangles(), "same flips");
        for e in a.triangulation.edges() {
            assert!((b.lengths[e] - scale * a.lengths[e]).abs() < 1e-8 * b.lengths[e]);
        }
    }
}

#[test]
fn pinned_gauge_fixes_the_vertex() {
    let mesh = build(&shapes::sphere(1));
    let options = RicciOptions::DEFAULT.with_gauge(Gauge::Pin(VertexId(5)));
    let metric = converge(&mesh, &quarter_cones(&mesh), &options);
    assert_eq!(metric.u[VertexId(5)], 0.0);
    let out_of_range = RicciOptions::DEFAULT.with_gauge(Gauge::Pin(VertexId(10_000)));
    assert!(matches!(ricci_flow(&mesh, &quarter_cones(&mesh), &out_of_range), Err(Error::InvalidOption { .. })));
}

#[test]
fn targets_violating_gauss_bonnet_are_rejected_before_solving() {
    let mesh = build(&shapes::torus(12, 6, 2.0, 0.8));
    let targets = CurvatureTargets::flat(&mesh).with_overrides(&[(VertexId(3), 1e-9)]).unwrap();
    assert!((targets.gauss_bonnet_error(&mesh) - 1e-9).abs() < 1e-15);
    match ricci_flow(&mesh, &targets, &RicciOptions::DEFAULT) {
        Err(Error::InvalidOption { name, message }) => {
            assert_eq!(name, "targets");
            assert!(message.contains("Gauss"), "{message}");
        }
        other => panic!("expected a Gauss–Bonnet error, got {other:?}"),
    }
}

#[test]
fn cones_from_the_stand_in_placement_satisfy_gauss_bonnet_exactly() {
    for input in [shapes::sphere(2), shapes::torus(12, 6, 2.0, 0.8), shapes::square_grid(6), shapes::cube(3)] {
        let mesh = build(&input);
        let quarters = farthest_quarter_cones(&mesh, &mesh.edge_lengths());
        let chi = ricciquad::mesh::topology(&mesh).euler_characteristic;
        assert_eq!(quarters.as_slice().iter().map(|&q| q as i64).sum::<i64>(), 4 * chi);
        assert!(CurvatureTargets::from_quarter_indices(&mesh, &quarters).gauss_bonnet_error(&mesh) < 1e-12);
        assert!(CurvatureTargets::no_cones(&mesh, &mesh.edge_lengths()).gauss_bonnet_error(&mesh) < 1e-12);
    }
}

#[test]
fn fewer_cones_mean_more_area_distortion() {
    // Paper Fig. 1: 8 cones of π/2 spread like a cube's corners distort area
    // far less than the 3 cones of 4π/3 of the no-cones run.
    let mesh = build(&shapes::sphere(3));
    let cones = converge(&mesh, &quarter_cones(&mesh), &RicciOptions::DEFAULT);
    let few = converge(&mesh, &CurvatureTargets::no_cones(&mesh, &mesh.edge_lengths()), &RicciOptions::DEFAULT);
    assert!(
        few.diagnostics.area_scale_ratio > 2.0 * cones.diagnostics.area_scale_ratio,
        "{} vs {}",
        few.diagnostics.area_scale_ratio,
        cones.diagnostics.area_scale_ratio
    );
}

#[test]
fn newton_converges_quadratically_on_a_smooth_problem() {
    let mesh = build(&shapes::sphere(3));
    let metric = converge(&mesh, &quarter_cones(&mesh), &RicciOptions::DEFAULT);
    let r = &metric.diagnostics.residuals;
    assert!(metric.diagnostics.iterations <= 15, "{r:?}");
    assert!(r.windows(2).all(|w| w[1] < w[0]), "residual must decrease: {r:?}");
    assert_eq!(metric.diagnostics.times_ms.len(), r.len());
}

/// Every shared mesh with the cross field's singularities as cones: indices
/// ±1 and ±2 quarters inside (feature corners, noisy organic scans) and ±1
/// on boundaries (camelhead, beetle).
#[test]
fn converges_on_every_shared_mesh_with_the_field_cones() {
    let Some(_) = common::shared_meshes() else { return };
    for &(name, ..) in common::SHARED_MESHES {
        let mesh = common::load_shared(name).unwrap();
        let quarters = field_quarters(&mesh, &FieldOptions::DEFAULT);
        assert!(mesh.vertices().all(|v| !impossible(&mesh, v, quarters[v])), "{name}: the field asks for a cone angle ≤ 0");
        let targets = CurvatureTargets::from_quarter_indices(&mesh, &quarters);
        let gauss_bonnet = targets.gauss_bonnet_error(&mesh);
        assert!(gauss_bonnet < 1e-12, "{name}: Gauss–Bonnet error {gauss_bonnet:e}");
        let cones = quarters.as_slice().iter().filter(|&&q| q != 0).count();
        assert!(cones > 0, "{name}: every shared mesh has singularities");
        let metric = converge(&mesh, &targets, &RicciOptions::DEFAULT);
        let d = &metric.diagnostics;
        assert_eq!(d.gauss_bonnet_error, gauss_bonnet);
        // The symbolic analysis is redone only after steps that flipped, and
        // the factorization only when CG with the previous factors is slow.
        assert!(d.symbolic_analyses >= 1 && d.symbolic_analyses <= d.factorizations, "{name}");
        assert!(d.factorizations <= d.iterations.max(1), "{name}");
        if d.flow_flips == 0 {
            assert_eq!(d.symbolic_analyses, 1, "{name}: pattern never changed");
        }
        assert!(d.u_min <= d.u_max && d.area_scale_ratio >= 1.0, "{name}");
        eprintln!(
            "{name}: {cones} cones, {} iterations ({} factored), residual {:.1e}, {} flips, u in [{:.2}, {:.2}], area ratio {:.1}, {:.0} ms",
            d.iterations,
            d.factorizations,
            d.residuals.last().unwrap(),
            d.flips,
            d.u_min,
            d.u_max,
            d.area_scale_ratio,
            d.ms
        );
    }
}

/// The stand-in cones (Σ q = 4χ, each ±1, farthest apart) on the meshes
/// with boundary or genus, where they differ most from the field's.
#[test]
fn converges_with_stand_in_cones() {
    for name in ["camelhead.off", "fertility.off", "block.obj"] {
        let Some(mesh) = common::load_shared(name) else { return };
        let targets = quarter_cones(&mesh);
        assert!(targets.gauss_bonnet_error(&mesh) < 1e-12, "{name}");
        converge(&mesh, &targets, &RicciOptions::DEFAULT);
    }
}

#[test]
fn block_needs_the_flips() {
    let Some(mesh) = common::load_shared("block.obj") else { return };
    let targets = CurvatureTargets::from_quarter_indices(&mesh, &field_quarters(&mesh, &FieldOptions::DEFAULT));
    let metric = converge(&mesh, &targets, &RicciOptions::DEFAULT);
    assert!(metric.diagnostics.flips > 0);
    let fixed = RicciOptions::DEFAULT.with_flips(false).with_max_iterations(60);
    match ricci_flow(&mesh, &targets, &fixed) {
        Err(Error::NotConverged { .. }) | Err(Error::Linear(_)) => {}
        Err(other) => panic!("unexpected error {other}"),
        Ok(m) => panic!("converged without flips in {} iterations", m.diagnostics.iterations),
    }
}

#[test]
fn cone_angles_of_zero_are_a_typed_error_before_solving() {
    // Interior: q = 4 quarters (index +1) is a cone angle 2π − 2π = 0.
    let sphere = build(&shapes::sphere(1));
    let mut quarters = VertexData::filled(sphere.vertex_count(), 0);
    quarters.as_mut_slice()[0] = 4;
    quarters.as_mut_slice()[1] = 4;
    let degenerate = CurvatureTargets::from_quarter_indices(&sphere, &quarters);
    assert!(degenerate.gauss_bonnet_error(&sphere) < 1e-12);
    match ricci_flow(&sphere, &degenerate, &RicciOptions::DEFAULT) {
        Err(Error::ImpossibleCone { vertex: 0, boundary: false, .. }) => {}
        other => panic!("expected an impossible cone at vertex 0, got {other:?}"),
    }
    // Boundary: q = 2 (no quad corner at a spike) is a boundary angle π − π = 0.
    let input = shapes::square_grid(4);
    let square = build(&input);
    let corners: Vec<usize> = (0..input.positions.len())
        .filter(|&i| input.positions[i][..2].iter().all(|&c| c == 0.0 || c == 1.0))
        .collect();
    assert_eq!(corners.len(), 4);
    let mut quarters = VertexData::filled(square.vertex_count(), 0);
    for (&i, q) in corners.iter().zip([2, 1, 1, 0]) {
        quarters.as_mut_slice()[i] = q;
    }
    let targets = CurvatureTargets::from_quarter_indices(&square, &quarters);
    assert!(targets.gauss_bonnet_error(&square) < 1e-12);
    match ricci_flow(&square, &targets, &RicciOptions::DEFAULT) {
        Err(e @ Error::ImpossibleCone { boundary: true, .. }) => {
            assert!(matches!(e, Error::ImpossibleCone { vertex, .. } if vertex as usize == corners[0]));
            assert_eq!((e.code(), e.exit_code()), ("impossible_cone", 2));
        }
        other => panic!("expected an impossible boundary cone, got {other:?}"),
    }
}

/// A fan-triangulated polar cap with the field following the latitudes has
/// an index +1 singularity at the pole (the curvature-aligned field on
/// sphere.obj): the field spreads it onto the pole's one-ring, so the flow
/// gets only cones it can reach, and converges.
#[test]
fn field_cones_of_index_one_are_spread_before_the_flow() {
    let Some(mesh) = common::load_shared("sphere.obj") else { return };
    let quarters = field_quarters(&mesh, &FieldOptions::DEFAULT.with_curvature_alignment(1.0));
    assert!(mesh.vertices().all(|v| !impossible(&mesh, v, quarters[v])));
    converge(&mesh, &CurvatureTargets::from_quarter_indices(&mesh, &quarters), &RicciOptions::DEFAULT);
}

/// Stages 1–3 on the CAD parts whose circular faces are fanned from a hub
/// of valence 126–127 (the field put index +1 there, a cone of angle 0,
/// `impossible_cone`), and on a generated fanned cylinder: the field's
/// cones are all possible and the flow reaches them to its tolerance.
#[test]
fn fanned_circular_faces_get_possible_cones_and_converge() {
    let mut meshes = vec![("fanned cylinder".to_string(), build(&common::fanned_cylinder(48, 4)))];
    if let Some(dir) = common::shared_meshes() {
        for name in ["wild/abc4.stl", "wild/abc9.stl"] {
            if dir.join(name).exists() {
                meshes.push((name.to_string(), common::load_shared(name).unwrap()));
            } else {
                eprintln!("note: {name} not found; skipping it");
            }
        }
    }
    for (name, mesh) in meshes {
        let quarters = field_quarters(&mesh, &FieldOptions::DEFAULT);
        assert!(mesh.vertices().all(|v| !impossible(&mesh, v, quarters[v])), "{name}: the field asks for a cone angle ≤ 0");
        let metric = converge(&mesh, &CurvatureTargets::from_quarter_indices(&mesh, &quarters), &RicciOptions::DEFAULT);
        eprintln!("{name}: {} iterations, residual {:.1e}", metric.diagnostics.iterations, metric.diagnostics.residuals.last().unwrap());
    }
}

#[test]
fn curvature_targets_count_cone_angles_like_the_paper() {
    // K̄ = q·π/2: valence 3 ↔ +π/2, valence 5 ↔ −π/2.
    let mesh = build(&shapes::tetrahedron());
    let targets = CurvatureTargets::from_quarter_indices(&mesh, &VertexData::from_vec(vec![1, -1, 2, 6]));
    assert_eq!(targets.target.as_slice(), &[PI / 2.0, -PI / 2.0, PI, 3.0 * PI]);
}

fn ricciquad_cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ricciquad")).args(args).output().expect("the binary runs")
}

#[test]
fn cli_prints_the_documented_json_and_exits_3_without_convergence() {
    let Some(dir) = common::shared_meshes() else { return };
    let sphere = dir.join("sphere.obj");
    let out = ricciquad_cli(&["ricci", sphere.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["converged"], true);
    assert!(json["max_curvature_error"].as_f64().unwrap() < 1e-9);
    assert!(json["gauss_bonnet_error"].as_f64().unwrap() < 1e-12);
    let residuals = json["residuals"].as_array().unwrap();
    assert_eq!(residuals.len(), json["iterations"].as_u64().unwrap() as usize + 1);
    assert!(json["u_min"].as_f64().unwrap() <= json["u_max"].as_f64().unwrap());
    // Default cones: the cross field's singularities (8 corners of a cube-like field on a sphere).
    assert_eq!(json["cone_source"], "field");
    let mesh = common::load_shared("sphere.obj").unwrap();
    let singular = field_quarters(&mesh, &FieldOptions::DEFAULT).as_slice().iter().filter(|&&q| q != 0).count();
    assert_eq!(json["cones"].as_u64().unwrap() as usize, singular);
    let farthest = ricciquad_cli(&["ricci", sphere.to_str().unwrap(), "--cones", "farthest"]);
    let farthest: serde_json::Value = serde_json::from_slice(&farthest.stdout).unwrap();
    assert_eq!((farthest["cone_source"].as_str(), farthest["cones"].as_u64()), (Some("farthest"), Some(8)));
    // The field options are those of `ricciquad field`; its index +1 pole is spread, so the flow runs.
    let aligned = ricciquad_cli(&["ricci", sphere.to_str().unwrap(), "--curvature-alignment", "1"]);
    assert!(aligned.status.success(), "{}", String::from_utf8_lossy(&aligned.stderr));
    for key in ["flips", "ms"] {
        assert!(json[key].is_number(), "{key}");
    }

    let block = dir.join("block.obj");
    let out = ricciquad_cli(&["ricci", block.to_str().unwrap(), "--no-flips", "--max-iterations", "20"]);
    assert_eq!(out.status.code(), Some(3));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("not_converged") && message.lines().count() == 1, "{message}");

    let out = ricciquad_cli(&["ricci", sphere.to_str().unwrap(), "--no-cones", "--cones", "farthest"]);
    assert_eq!(out.status.code(), Some(2));
}
