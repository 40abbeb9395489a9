//! Cross field tests (issue 3): Poincaré–Hopf on every mesh, cube corners,
//! feature alignment, rigid-motion invariance, torus with curvature alignment.

mod common;

use ricciquad::features::{detect_features, FeatureOptions, Features};
use ricciquad::field::{compute_cross_field, cross_directions, face_frames, halfedge_angles, CrossField, FieldOptions};
use ricciquad::mesh::shapes::{cube, sphere, torus};
use ricciquad::mesh::{topology, IndexedMesh, SurfaceMesh, Vec3, VertexId};
use std::f64::consts::{FRAC_PI_2, PI};

// ----- generated meshes --------------------------------------------------------------------

/// A flat grid on [0, n]² (a disk with a square boundary), optionally with
/// the middle `hole` × `hole` squares removed (an annulus).
fn grid(n: u32, hole: u32) -> IndexedMesh {
    let mut mesh = IndexedMesh::default();
    for j in 0..=n {
        for i in 0..=n {
            // A slight in-plane shear keeps it from being too symmetric.
            mesh.positions.push([i as f64 + 0.1 * j as f64, j as f64, 0.0]);
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let lo = (n - hole) / 2;
    for j in 0..n {
        for i in 0..n {
            if hole > 0 && (lo..lo + hole).contains(&i) && (lo..lo + hole).contains(&j) {
                continue;
            }
            mesh.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            mesh.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    mesh.remove_unreferenced_vertices();
    mesh
}

// ----- shared meshes ------------------------------------------------------------------------

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes");

/// Loads `../shared/meshes/<name>`, or `None` (with a note) when the folder is missing.
fn shared_mesh(name: &str) -> Option<SurfaceMesh> {
    let path = format!("{SHARED}/{name}");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("note: {path} not found; skipping");
        return None;
    };
    let format = ricciquad::io::Format::from_path(name);
    Some(ricciquad::input::load_mesh(&bytes, format).unwrap_or_else(|e| panic!("{name}: {e}")))
}

fn shared_names() -> Vec<String> {
    let Ok(dir) = std::fs::read_dir(SHARED) else {
        eprintln!("note: {SHARED} not found; skipping the shared meshes");
        return Vec::new();
    };
    let mut names: Vec<String> = dir
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".off") || n.ends_with(".obj"))
        .collect();
    names.sort();
    names
}

// ----- helpers ------------------------------------------------------------------------------

fn surface(m: &IndexedMesh) -> SurfaceMesh {
    SurfaceMesh::new(m).expect("valid generated mesh")
}

fn field_of(mesh: &SurfaceMesh, options: &FieldOptions) -> (Features, CrossField) {
    let features = detect_features(mesh, &FeatureOptions::default()).unwrap();
    let field = compute_cross_field(mesh, &features, options).unwrap();
    (features, field)
}

fn assert_poincare_hopf(name: &str, mesh: &SurfaceMesh, field: &CrossField) {
    let chi = topology(mesh.connectivity()).euler_characteristic;
    let sum: i64 = field.vertex_index.as_slice().iter().map(|&q| q as i64).sum();
    assert_eq!(sum, 4 * chi, "{name}: Σ q = {sum}, 4χ = {}", 4 * chi);
    field.validate(mesh).unwrap();
}

/// Misalignment (radians, in [0, π/4]) between the cross θ and a line at angle a.
fn misalignment(theta: f64, a: f64) -> f64 {
    let q = PI / 2.0;
    let d = (theta - a).rem_euclid(q);
    d.min(q - d)
}

/// A deterministic pseudo-random rotation (from a unit quaternion) and translation.
fn rigid_motion(seed: u64) -> (nalgebra::Rotation3<f64>, Vec3) {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let q = nalgebra::Quaternion::new(next(), next(), next(), next());
    let rotation = nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix();
    let translation = Vec3::new(next(), next(), next()) * 10.0;
    (rotation, translation)
}

fn moved(mesh: &SurfaceMesh, seed: u64) -> SurfaceMesh {
    let (rotation, translation) = rigid_motion(seed);
    let mut indexed = mesh.to_indexed();
    for p in &mut indexed.positions {
        let v = rotation * Vec3::new(p[0], p[1], p[2]) + translation;
        *p = [v.x, v.y, v.z];
    }
    SurfaceMesh::new(&indexed).unwrap()
}

// ----- tests --------------------------------------------------------------------------------

#[test]
fn cube_has_eight_quarter_singularities_at_its_corners() {
    let mesh = surface(&cube(4));
    let (_, field) = field_of(&mesh, &FieldOptions::default());
    assert_poincare_hopf("cube", &mesh, &field);
    assert_eq!(field.singularities.len(), 8, "{:?}", field.singularities);
    for s in &field.singularities {
        assert_eq!(s.index_quarters, 1);
        let p = mesh.positions()[s.vertex];
        assert!(p.iter().all(|&c| c == 0.0 || c == 1.0), "singularity at {p:?} is not a corner");
    }
    // Every face's cross runs along the cube's axes.
    for (f, d) in cross_directions(&mesh, &field).iter() {
        let mut c = [d.x.abs(), d.y.abs(), d.z.abs()];
        c.sort_by(f64::total_cmp);
        assert!(c[0] < 1e-9 && c[1] < 1e-9, "face {f}: direction {d:?} is not along an axis");
    }
    assert!(field.energy < 1e-18, "a cube's aligned field has zero energy, got {}", field.energy);
}

#[test]
fn poincare_hopf_on_generated_meshes() {
    let cases: Vec<(&str, IndexedMesh, f64)> = vec![
        ("cube 2", cube(2), 0.0),
        ("cube 5", cube(5), 0.0),
        ("sphere", sphere(3), 0.0),
        ("sphere curvature", sphere(3), 0.5),
        ("torus", torus(40, 16, 3.0, 1.0), 0.0),
        ("torus curvature", torus(40, 16, 3.0, 1.0), 0.5),
        ("grid (disk)", grid(8, 0), 0.0),
        ("grid with hole (annulus)", grid(9, 3), 0.0),
    ];
    for (name, indexed, lambda) in cases {
        let mesh = surface(&indexed);
        let (_, field) = field_of(&mesh, &FieldOptions::default().with_curvature_alignment(lambda));
        assert_poincare_hopf(name, &mesh, &field);
    }
}

#[test]
fn smoothest_field_on_a_sphere_has_eight_quarter_singularities() {
    // The round sphere's smallest eigenspace is degenerate; a generic member
    // has 8 simple zeros of index +1/4 (not, say, two index-1 poles).
    let mesh = surface(&sphere(3));
    let (features, field) = field_of(&mesh, &FieldOptions::default());
    assert!(features.edges.is_empty());
    assert_eq!(field.singularities.len(), 8, "{:?}", field.singularities);
    assert!(field.singularities.iter().all(|s| s.index_quarters == 1));
}

#[test]
fn flat_square_has_four_convex_corners() {
    let mesh = surface(&grid(6, 0));
    let (features, field) = field_of(&mesh, &FieldOptions::default());
    // The sheared grid is a parallelogram with angles 84.3° and 95.7°: near
    // orthogonal, so each corner takes one quad corner, index +1 each.
    assert_eq!(features.corners.len(), 4);
    let corners: Vec<VertexId> = field.singularities.iter().map(|s| s.vertex).collect();
    assert_eq!(corners, features.corners);
    assert!(field.singularities.iter().all(|s| s.index_quarters == 1));
}

#[test]
fn smooth_torus_has_no_singularities_with_curvature_alignment() {
    let generated = surface(&torus(48, 16, 3.0, 1.0));
    let options = FieldOptions::default().with_curvature_alignment(1.0);
    let (_, field) = field_of(&generated, &options);
    assert!(field.singularities.is_empty(), "generated torus: {:?}", field.singularities);
    if let Some(mesh) = shared_mesh("torus.off") {
        let (_, field) = field_of(&mesh, &options);
        assert_poincare_hopf("torus.off", &mesh, &field);
        assert!(field.singularities.is_empty(), "torus.off: {:?}", field.singularities);
    }
}

#[test]
fn fandisk_faces_align_with_their_feature_edges() {
    let Some(mesh) = shared_mesh("fandisk.off") else { return };
    let (features, field) = field_of(&mesh, &FieldOptions::default());
    assert_poincare_hopf("fandisk", &mesh, &field);
    let angles = halfedge_angles(&mesh, &face_frames(&mesh));
    let mut checked = 0;
    for f in mesh.faces() {
        let sharp: Vec<f64> = mesh
            .face_halfedges(f)
            .into_iter()
            .filter(|&h| features.is_feature[mesh.edge(h)])
            .map(|h| misalignment(field.angle[f], angles[h]))
            .collect();
        match sharp.len() {
            0 => {}
            1 => {
                assert!(sharp[0] < 1e-9, "face {f}: misaligned by {} rad", sharp[0]);
                checked += 1;
            }
            // Corner faces: exactly on one edge, or a compromise within 10° of both.
            _ => assert!(
                sharp.iter().any(|&m| m < 1e-9) || sharp.iter().all(|&m| m < 10f64.to_radians()),
                "corner face {f}: misalignments {sharp:?}"
            ),
        }
    }
    assert!(checked > 500, "only {checked} faces on feature edges");
}

#[test]
fn singularities_are_invariant_under_rigid_motion() {
    let mut meshes: Vec<(String, SurfaceMesh)> =
        vec![("cube".into(), surface(&cube(3))), ("torus".into(), surface(&torus(30, 12, 3.0, 1.2)))];
    for name in ["fandisk.off", "bunny.off"] {
        if let Some(m) = shared_mesh(name) {
            meshes.push((name.into(), m));
        }
    }
    for (k, (name, mesh)) in meshes.iter().enumerate() {
        let (_, field) = field_of(mesh, &FieldOptions::default());
        let other = moved(mesh, 17 + k as u64);
        let (_, field_moved) = field_of(&other, &FieldOptions::default());
        assert_eq!(field.singularities, field_moved.singularities, "{name}");
        if topology(mesh.connectivity()).euler_characteristic != 0 {
            assert!(!field.singularities.is_empty(), "{name}: χ ≠ 0 needs singularities");
        }
    }
}

#[test]
fn poincare_hopf_on_every_shared_mesh() {
    for name in shared_names() {
        let Some(mesh) = shared_mesh(&name) else { continue };
        let (_, field) = field_of(&mesh, &FieldOptions::default());
        assert_poincare_hopf(&name, &mesh, &field);
        let s = field.summary();
        eprintln!("{name}: valence3 {} valence5 {} other {} energy {:.3}", s.valence3, s.valence5, s.other, s.energy);
    }
}

#[test]
fn cli_prints_the_field_summary() {
    // A cube as OBJ text in a temporary file.
    let cube = cube(3);
    let mut text = String::new();
    for p in &cube.positions {
        text += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for t in &cube.triangles {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let path = std::env::temp_dir().join(format!("ricciquad-field-cli-{}.obj", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ricciquad"))
        .args(["field", path.to_str().unwrap(), "--curvature-alignment", "0.5"])
        .output()
        .unwrap();
    std::fs::remove_file(&path).ok();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["valence3"], 8);
    assert_eq!(json["valence5"], 0);
    assert_eq!(json["other"], 0);
    assert_eq!(json["index_sum"].as_f64(), Some(2.0));
    let singularities = json["singularities"].as_array().unwrap();
    assert_eq!(singularities.len(), 8);
    assert!(singularities.iter().all(|s| s["index"].as_f64() == Some(0.25) && s["vertex"].is_u64()));
    assert!(json["energy"].as_f64().unwrap() >= 0.0);
    assert!(json["ms"].as_f64().unwrap() >= 0.0);

    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_ricciquad"))
        .args(["field", "nonexistent.obj", "--curvature-alignment", "-1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn bad_options_and_mismatched_features_are_rejected() {
    let mesh = surface(&cube(2));
    let features = detect_features(&mesh, &FeatureOptions::default()).unwrap();
    for w in [-1.0, f64::NAN, f64::INFINITY] {
        let e = compute_cross_field(&mesh, &features, &FieldOptions::default().with_curvature_alignment(w)).unwrap_err();
        assert_eq!(e.code(), "invalid_option", "weight {w}");
    }
    let e = compute_cross_field(&mesh, &features, &FieldOptions::default().with_max_eigen_iterations(0)).unwrap_err();
    assert_eq!(e.code(), "invalid_option");
    let other = surface(&cube(3));
    let e = compute_cross_field(&other, &features, &FieldOptions::default()).unwrap_err();
    assert_eq!(e.code(), "invalid_option");
}

/// Whether the cone angle 2π − q·π/2 (boundary: π − q·π/2) of `v` is positive.
fn cone_angle_positive(mesh: &SurfaceMesh, v: VertexId, quarters: i32) -> bool {
    quarters < if mesh.is_boundary_vertex(v) { 2 } else { 4 }
}

/// A circular face fanned from its centre (abc4.stl, abc9.stl): every cap
/// triangle is fixed tangent to the rim, so the field winds once around
/// the hub, index +1, a cone of angle 0. The hub (flat) keeps no cone and
/// its four quarters go to four rim vertices a quarter turn apart, the
/// corners of a square cap.
#[test]
fn a_fanned_disk_spreads_its_hub_onto_the_rim() {
    let (around, rows) = (48, 4);
    let mesh = surface(&common::fanned_cylinder(around, rows));
    let (_, field) = field_of(&mesh, &FieldOptions::default());
    assert_poincare_hopf("fanned cylinder", &mesh, &field);
    assert!(mesh.vertices().all(|v| cone_angle_positive(&mesh, v, field.vertex_index[v])));
    assert_eq!(field.spread_cones, 2);
    let hubs = [VertexId((rows + 1) * around), VertexId((rows + 1) * around + 1)];
    for (hub, ring) in hubs.into_iter().zip([0, rows]) {
        assert_eq!(field.vertex_index[hub], 0, "the flat hub keeps no cone");
        let cones: Vec<u32> = (0..around).filter(|&i| field.vertex_index[VertexId(ring * around + i)] != 0).collect();
        assert_eq!(cones.len(), 4, "ring {ring}: {cones:?}");
        assert!(cones.iter().all(|&i| field.vertex_index[VertexId(ring * around + i)] == 1), "ring {ring}: {cones:?}");
        for pair in cones.windows(2) {
            assert_eq!(pair[1] - pair[0], around / 4, "ring {ring}: cones {cones:?} not a quarter turn apart");
        }
    }
}

/// A flat disk, fanned from its centre into 72 spokes of 5° with 6 rings,
/// and ten user creases from the centre to the rim leaving sectors of
/// 10°–80° (five of them ≤ 30°): every sector maps to its surface angle
/// rounded to quarter turns and at least one (Bommes et al. 2009 §4), so
/// the centre's cone angle is the sum of those turns; every cone angle is
/// positive and Σ q = 4χ.
#[test]
fn a_corner_of_many_narrow_sectors_opens_every_one() {
    let (spokes, rings) = (72u32, 6u32);
    let mut disk = IndexedMesh { positions: vec![[0.0, 0.0, 0.0]], triangles: Vec::new() };
    for j in 1..=rings {
        for i in 0..spokes {
            let a = 2.0 * PI * i as f64 / spokes as f64;
            disk.positions.push([j as f64 * a.cos(), j as f64 * a.sin(), 0.0]);
        }
    }
    let id = |i: u32, j: u32| if j == 0 { 0 } else { 1 + (j - 1) * spokes + i % spokes };
    for i in 0..spokes {
        disk.triangles.push([0, id(i, 1), id(i + 1, 1)]);
        for j in 1..rings {
            disk.triangles.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
            disk.triangles.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
        }
    }
    let mesh = surface(&disk);
    let sectors_in_spokes = [2, 4, 6, 3, 5, 12, 16, 8, 10, 6];
    assert_eq!(sectors_in_spokes.iter().sum::<u32>(), spokes);
    let crease_spokes: Vec<u32> = sectors_in_spokes.iter().scan(0, |at, &s| Some(std::mem::replace(at, *at + s))).collect();
    let creases = crease_spokes.iter().flat_map(|&i| (0..rings).map(move |j| [id(i, j), id(i, j + 1)])).collect();
    let features = detect_features(&mesh, &FeatureOptions::default().with_user_edges(creases, true)).unwrap();
    let field = compute_cross_field(&mesh, &features, &FieldOptions::default()).unwrap();
    assert_poincare_hopf("many-crease corner", &mesh, &field);
    assert!(mesh.vertices().all(|v| cone_angle_positive(&mesh, v, field.vertex_index[v])));
    let rounded_turns: i32 = sectors_in_spokes
        .iter()
        .map(|&s| ((s as f64 * 5f64.to_radians() / FRAC_PI_2).round() as i32).max(1))
        .sum();
    assert_eq!(field.vertex_index[VertexId(0)], 4 - rounded_turns, "cone angle at the corner, in quarters: 4 − q");
    assert!(field.opened_sectors >= sectors_in_spokes.iter().filter(|&&s| s * 5 < 45).count());
}

/// idler_riser.STL: two feature curves end inside a face, where the smooth
/// field gives the end five quarters (index −1) and the vertex beside it
/// +1, a dipole across one edge that no integer grid can hold. Both pairs
/// are joined (`field::cones`): afterwards no interior cone is one
/// non-feature edge from a feature vertex of opposite index, and Σ q = 4χ.
#[test]
fn a_cone_beside_a_feature_vertex_of_opposite_index_is_joined_to_it() {
    let Some(mesh) = shared_mesh("wild/idler_riser.STL") else { return };
    let (features, field) = field_of(&mesh, &FieldOptions::default());
    assert_poincare_hopf("idler_riser", &mesh, &field);
    assert_eq!(field.cancelled_dipoles, 2);
    let mut on_feature = vec![false; mesh.vertex_count()];
    for &e in &features.edges {
        for v in mesh.edge_vertices(e) {
            on_feature[v.idx()] = true;
        }
    }
    let q = &field.vertex_index;
    for c in mesh.vertices().filter(|&c| q[c] != 0 && !on_feature[c.idx()] && !mesh.is_boundary_vertex(c)) {
        for h in mesh.outgoing(c) {
            let w = mesh.head(h);
            let beside = on_feature[w.idx()] && !mesh.is_boundary_vertex(w) && !features.is_feature[mesh.edge(h)];
            assert!(!beside || q[c] * q[w] >= 0, "cone {c} ({}) beside feature vertex {w} ({})", q[c], q[w]);
        }
    }
}
