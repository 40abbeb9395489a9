//! Seamless integer-grid parameterization on constructed meshes whose exact
//! answer is known (the cube: flat with eight π/2 cones and an axis-aligned
//! field), on a torus and a cube-sphere, and on the shared meshes once the
//! upstream stages exist.

mod common;

use common::orient;
use ricciquad::features::{detect_features, FeatureOptions};
use ricciquad::mesh::{FaceData, IndexedMesh, SurfaceMesh, Vec3, VertexData};
use ricciquad::param::comb::FaceFrames;
use ricciquad::param::{parameterize_with_angles, ParamOptions, Parameterization};
use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;

/// The cube [0, n]³ as an n × n grid of split squares per side, and per
/// triangle the axis (0, 1, 2) of its side's normal.
fn cube(n: u32) -> (IndexedMesh, Vec<usize>) {
    let mut index: HashMap<[i64; 3], u32> = HashMap::new();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut normal_axis = Vec::new();
    for axis in 0..3 {
        for side in [0, n as i64] {
            for i in 0..n as i64 {
                for j in 0..n as i64 {
                    let mut vertex = |a: i64, b: i64| {
                        let mut p = [0; 3];
                        p[axis] = side;
                        p[(axis + 1) % 3] = a;
                        p[(axis + 2) % 3] = b;
                        *index.entry(p).or_insert_with(|| {
                            positions.push(p.map(|c| c as f64));
                            (positions.len() - 1) as u32
                        })
                    };
                    let q = [vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1), vertex(i, j + 1)];
                    // Alternate the diagonal so no vertex is special.
                    if (i + j) % 2 == 0 {
                        triangles.extend([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]);
                    } else {
                        triangles.extend([[q[0], q[1], q[3]], [q[1], q[2], q[3]]]);
                    }
                    normal_axis.extend([axis, axis]);
                }
            }
        }
    }
    let h = n as f64 / 2.0;
    orient(&positions, &mut triangles, |_| Vec3::new(h, h, h));
    (IndexedMesh { positions, triangles }, normal_axis)
}

/// Face angles of the field along world axis `(normal + 1) % 3` projected into each face.
fn axis_field(mesh: &SurfaceMesh, normal_axis: &[usize]) -> FaceData<f64> {
    let frames = FaceFrames::new(mesh, mesh.positions());
    let n = frames.e1.len();
    FaceData::from_vec(
        (0..n)
            .map(|f| {
                let f = ricciquad::mesh::FaceId(f as u32);
                let mut d = Vec3::zeros();
                d[(normal_axis[f.idx()] + 1) % 3] = 1.0;
                frames.angle_of(f, d)
            })
            .collect(),
    )
}

fn run(mesh: &SurfaceMesh, theta: &FaceData<f64>, options: &ParamOptions) -> Parameterization {
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    let u = VertexData::filled(mesh.vertex_count(), 0.0);
    let p = parameterize_with_angles(mesh, &features, theta, &u, options).expect("parameterization");
    p.validate(mesh).expect("exact constraints");
    p
}

/// Lattice points inside (or on) the uv triangles, counted per face.
fn lattice_points(mesh: &SurfaceMesh, p: &Parameterization) -> usize {
    let mut count = 0;
    for f in mesh.faces() {
        let w = mesh.face_halfedges(f).map(|h| p.uv[h]);
        let (lo_u, hi_u) = (w.iter().map(|x| x[0]).fold(f64::INFINITY, f64::min), w.iter().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max));
        let (lo_v, hi_v) = (w.iter().map(|x| x[1]).fold(f64::INFINITY, f64::min), w.iter().map(|x| x[1]).fold(f64::NEG_INFINITY, f64::max));
        let area = (w[1][0] - w[0][0]) * (w[2][1] - w[0][1]) - (w[1][1] - w[0][1]) * (w[2][0] - w[0][0]);
        for i in (lo_u - 1e-9).ceil() as i64..=(hi_u + 1e-9).floor() as i64 {
            for j in (lo_v - 1e-9).ceil() as i64..=(hi_v + 1e-9).floor() as i64 {
                let x = [i as f64, j as f64];
                let inside = (0..3).all(|k| {
                    let (a, b) = (w[k], w[(k + 1) % 3]);
                    ((b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0])) * area.signum() >= -1e-9
                });
                count += inside as usize;
            }
        }
    }
    count
}

#[test]
fn cube_gets_the_exact_integer_grid() {
    let (indexed, axes) = cube(4);
    let mesh = SurfaceMesh::new(&indexed).unwrap();
    let theta = axis_field(&mesh, &axes);
    // Target = surface area, so one grid cell per unit square.
    let p = run(&mesh, &theta, &ParamOptions::default().with_target_faces(6 * 16).with_compare_cg(true));
    assert_eq!(p.cones.len(), 8);
    assert!(p.cones.iter().all(|c| c.index_quarters == 1), "{:?}", p.cones);
    let c = p.diagnostics.checks;
    assert_eq!(c.flipped_triangles, 0);
    // The cube unfolds isometrically onto unit squares: no distortion at all.
    assert!(c.angle_distortion_mean < 1e-6, "{c:?}");
    assert!(c.area_distortion_mean < 1e-6, "{c:?}");
    // Every vertex of the 4×4 grids lands on a lattice point.
    for h in mesh.interior_halfedges() {
        let uv = p.uv[h];
        assert!((uv[0] - uv[0].round()).abs() < 1e-6 && (uv[1] - uv[1].round()).abs() < 1e-6, "{uv:?}");
    }
    let cg = p.diagnostics.cg.as_ref().unwrap();
    assert!(cg.ricci_start.converged && cg.zero_start.converged);
    // The cube's immersion is the exact answer up to the similarity the start fits.
    assert!(cg.ricci_start_error < 1e-6, "Ricci start error {}", cg.ricci_start_error);
    eprintln!(
        "cube: cut {} edges, CG iterations ricci {} zero {}",
        p.cut.edges().count(),
        cg.ricci_start.iterations,
        cg.zero_start.iterations
    );
}

#[test]
fn raising_the_face_target_refines_the_grid() {
    let (indexed, axes) = cube(6);
    let mesh = SurfaceMesh::new(&indexed).unwrap();
    let theta = axis_field(&mesh, &axes);
    let coarse = lattice_points(&mesh, &run(&mesh, &theta, &ParamOptions::default().with_target_faces(6 * 9)));
    let fine = lattice_points(&mesh, &run(&mesh, &theta, &ParamOptions::default().with_target_faces(6 * 36)));
    let ratio = fine as f64 / coarse as f64;
    assert!(ratio > 2.5 && ratio < 6.0, "coarse {coarse}, fine {fine}");
}

#[test]
fn cube_sphere_has_eight_cones_and_no_flips() {
    let (mut indexed, axes) = cube(6);
    for p in &mut indexed.positions {
        let v = Vec3::new(p[0] - 3.0, p[1] - 3.0, p[2] - 3.0).normalize();
        *p = [v.x, v.y, v.z];
    }
    let mesh = SurfaceMesh::new(&indexed).unwrap();
    // The cube's axis field, pushed onto the sphere: each side's in-plane axis projected into the face.
    let theta = axis_field(&mesh, &axes);
    let p = run(&mesh, &theta, &ParamOptions::default().with_target_faces(200));
    assert_eq!(p.cones.len(), 8);
    assert_eq!(p.diagnostics.checks.flipped_triangles, 0, "{:?}", p.diagnostics.checks);
    eprintln!("cube-sphere: {:?}", p.diagnostics.checks);
}

#[test]
fn torus_without_cones_is_seamless_and_unflipped() {
    let (m, k) = (36, 12);
    let mesh = SurfaceMesh::new(&ricciquad::mesh::shapes::torus(m, k, 3.0, 1.0)).unwrap();
    let frames = FaceFrames::new(&mesh, mesh.positions());
    let theta = FaceData::from_vec(
        mesh.faces()
            .map(|f| {
                let c = mesh.face_vertices(f).iter().map(|&v| mesh.positions()[v]).sum::<Vec3>() / 3.0;
                frames.angle_of(f, Vec3::new(-c.y, c.x, 0.0))
            })
            .collect(),
    );
    let p = run(&mesh, &theta, &ParamOptions::default().with_target_faces(300));
    assert!(p.cones.is_empty(), "{:?}", p.cones);
    assert_eq!(p.diagnostics.checks.flipped_triangles, 0, "{:?}", p.diagnostics.checks);
    assert!(p.cut.edges().count() >= k);
    eprintln!("torus: {:?}", p.diagnostics.checks);
}

/// The full pipeline (features → field → Ricci → param) on the shared meshes:
/// exact constraints everywhere; zero flips required on sphere and torus; the
/// flip count is printed for the others.
/// Features, cross field, Ricci flow and parameterization with their
/// defaults (the pipeline's stages 1–5), the map with `options`.
fn stages_to_param(
    mesh: &SurfaceMesh,
    options: &ParamOptions,
) -> (ricciquad::features::Features, ricciquad::field::CrossField, Parameterization) {
    use ricciquad::field::{compute_cross_field, FieldOptions};
    use ricciquad::ricci::{ricci_flow, CurvatureTargets, RicciOptions};
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    let field = compute_cross_field(mesh, &features, &FieldOptions::default()).unwrap();
    let targets = CurvatureTargets::from_quarter_indices(mesh.connectivity(), &field.vertex_index);
    let metric = ricci_flow(mesh, &targets, &RicciOptions::default()).unwrap();
    let p = ricciquad::param::parameterize(mesh, &features, &field, &metric, options).unwrap();
    (features, field, p)
}

#[test]
fn shared_meshes_get_exact_integer_grid_maps() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes");
    if !std::path::Path::new(dir).exists() {
        eprintln!("skipped: {dir} not found");
        return;
    }
    for (name, must_not_flip) in [("sphere.obj", true), ("torus.off", true), ("fandisk.off", true), ("joint.off", false)] {
        let bytes = std::fs::read(format!("{dir}/{name}")).unwrap();
        let mesh = ricciquad::input::load_mesh(&bytes, None).unwrap();
        let (_, _, p) = stages_to_param(&mesh, &ParamOptions::default());
        let checks = p.validate(&mesh).expect("exact constraints");
        eprintln!("{name}: {} cones, {} cut edges, {checks:?}", p.cones.len(), p.cut.edges().count());
        if must_not_flip {
            assert_eq!(checks.flipped_triangles, 0, "{name}");
        }
    }
}

/// Around every interior vertex on feature curves, each sector between two
/// consecutive feature edges opens in uv to its surface angle rounded to
/// quarter turns, and to at least one: none collapses onto one iso-line
/// (fandisk has a 21.6° wedge between two creases), and the cone that
/// opening the wedge leaves behind does not bend a straight crease (it did,
/// by a quarter turn at fandisk's vertex 1033). block.obj is not in the
/// list: its field opens 10 such sectors, but its rounded map still folds,
/// which turns some sectors inside out.
#[test]
fn feature_sectors_open_to_their_rounded_surface_angle() {
    for name in ["fandisk.off", "joint.off", "smooth_feature.off"] {
        let Some(mesh) = common::load_shared(name) else { return };
        let (features, field, p) = stages_to_param(&mesh, &ParamOptions::default());
        let uv_corner_angle = |h| {
            let (o, a, b) = (p.uv[h], p.uv[mesh.next(h)], p.uv[mesh.prev(h)]);
            let (x, y) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
            (x[0] * y[1] - x[1] * y[0]).atan2(x[0] * y[0] + x[1] * y[1])
        };
        let surface_angles = ricciquad::mesh::corner_angles(mesh.connectivity(), &mesh.edge_lengths());
        let mut sectors = 0;
        for v in mesh.vertices().filter(|&v| !mesh.is_boundary_vertex(v)) {
            let fan: Vec<_> = mesh.outgoing(v).collect();
            let sharp: Vec<usize> = (0..fan.len()).filter(|&i| features.is_feature[mesh.edge(fan[i])]).collect();
            if sharp.len() < 2 {
                continue;
            }
            for (s, &start) in sharp.iter().enumerate() {
                let end = sharp[(s + 1) % sharp.len()];
                let count = (end + fan.len() - start) % fan.len();
                let angle: f64 = (0..count).map(|d| uv_corner_angle(fan[(start + d) % fan.len()])).sum();
                let surface: f64 = (0..count).map(|d| surface_angles[fan[(start + d) % fan.len()]]).sum();
                // The nearest multiple of a quarter turn, at least one.
                let quarters = (surface / FRAC_PI_2).round().max(1.0);
                assert!(
                    (angle - quarters * FRAC_PI_2).abs() < 1e-6,
                    "{name}: a sector of {:.1}° at vertex {v} has uv angle {:.1}°",
                    surface.to_degrees(),
                    angle.to_degrees()
                );
                sectors += 1;
            }
        }
        eprintln!("{name}: {sectors} feature sectors at interior vertices, {} opened by the field, all at their rounded angle", field.opened_sectors);
    }
}

/// Paper Fig. 9: the Ricci-flow immersion is a better starting value for
/// CG than zero. On the sphere and joint.off (where one similarity fits the
/// flat immersion onto the field well) it starts closer in the energy norm
/// and reaches a relative residual of 1e-2 in far fewer iterations.
#[test]
fn the_ricci_immersion_gives_cg_a_head_start() {
    for name in ["sphere.obj", "joint.off"] {
        let Some(mesh) = common::load_shared(name) else { return };
        let (_, _, p) = stages_to_param(&mesh, &ParamOptions::default().with_compare_cg(true));
        let cg = p.diagnostics.cg.as_ref().unwrap();
        let coarse = cg.milestones.iter().find(|m| m.tolerance == 1e-2).unwrap();
        let (ricci, zero) = (coarse.ricci_start.unwrap(), coarse.zero_start.unwrap());
        eprintln!("{name}: start error {:.3}, iterations to 1e-2: {ricci} (Ricci) vs {zero} (zero)", cg.ricci_start_error);
        assert!(cg.ricci_start_error < 0.5, "{name}: start error {}", cg.ricci_start_error);
        assert!(2 * ricci < zero, "{name}: {ricci} vs {zero} iterations to 1e-2");
    }
}
