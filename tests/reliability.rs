//! Reliability (issue 8): every bad input gets a clear typed error, every
//! good input a valid quad mesh; never a panic, never a hang.
//!
//! - the bad corpus `tests/data/bad/` through `ricciquad remesh`: the code
//!   of `EXPECTED`, exit code 2, one line on stderr, in bounded time;
//! - several components in one file: one valid quad component per input
//!   component, with its genus; tiny ones dropped or copied and reported;
//! - random small meshes (jittered, with holes, flipped faces, duplicated
//!   vertices): a valid quad mesh or a typed error;
//! - extreme scales and slivers: no NaN reaches the output.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use common::XorShift;

use proptest::prelude::*;
use ricciquad::mesh::{shapes, IndexedMesh, SurfaceMesh};
use ricciquad::pipeline::{remesh, RemeshOptions, RemeshResult, SmallComponents};
use ricciquad::quad::{poly_topology, QuadMesh};
use ricciquad::repair::{repair, RepairOptions};
use ricciquad::Error;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn ricciquad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricciquad")).args(args).output().expect("the binary runs")
}

fn tempdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ricciquad-rel-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bad_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad")
}

/// `(file, code)` pairs of `tests/data/bad/EXPECTED`.
fn expected_codes() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(bad_dir().join("EXPECTED")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let mut fields = l.split_whitespace();
            (fields.next().unwrap().to_string(), fields.next().expect("a code after the file").to_string())
        })
        .collect()
}

/// Every bad file fails `remesh` with its code, exit 2 and one stderr line,
/// and no output file; the slowest time is printed (the goal is < 1 s, the
/// assertion is generous so a loaded machine does not fail it).
#[test]
fn every_bad_file_fails_remesh_with_its_expected_code() {
    let out_dir = tempdir("bad");
    let expected = expected_codes();
    let mut slowest = (Duration::ZERO, String::new());
    for (file, code) in &expected {
        let output = out_dir.join(format!("{file}.out.obj"));
        let start = Instant::now();
        let out = ricciquad(&["remesh", bad_dir().join(file).to_str().unwrap(), "-o", output.to_str().unwrap()]);
        let took = start.elapsed();
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(stderr.starts_with(&format!("error [{code}]: ")), "{file}: expected {code}, got {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{file}: {stderr}");
        assert!(!stderr.contains("panicked"), "{file}: {stderr}");
        assert!(!output.exists(), "{file}: no output on failure");
        assert!(took < Duration::from_secs(5), "{file}: {took:?}");
        if took > slowest.0 {
            slowest = (took, file.clone());
        }
    }
    eprintln!("bad corpus: {} files, slowest {} in {:?}", expected.len(), slowest.1, slowest.0);
    let files = std::fs::read_dir(bad_dir()).unwrap().filter(|e| e.as_ref().unwrap().file_name() != "EXPECTED").count();
    assert_eq!(expected.len(), files, "every file in tests/data/bad has a line in EXPECTED");
}

/// Files that are valid surfaces but too small to remesh load fine: `info`
/// succeeds, only `remesh` refuses them. Everything else fails `info` too.
#[test]
fn bad_files_that_load_are_exactly_the_too_small_ones() {
    for (file, code) in expected_codes() {
        let out = ricciquad(&["info", bad_dir().join(&file).to_str().unwrap()]);
        assert_eq!(out.status.success(), code == "too_small", "{file}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

/// `--repair` cannot make a surface from what is not one (a Möbius strip,
/// bytes that do not parse), but fixes the rest of the corpus to a mesh.
#[test]
fn repair_fixes_the_fixable_part_of_the_corpus() {
    for (file, code) in expected_codes() {
        let out = ricciquad(&["info", bad_dir().join(&file).to_str().unwrap(), "--repair"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let fixable = matches!(
            code.as_str(),
            "non_finite" | "degenerate_face" | "duplicate_face" | "non_manifold_vertex" | "non_manifold_edge"
                | "inconsistent_orientation" | "too_small"
        ) && file != "moebius.obj"
            && file != "repeated_vertex_face.obj";
        assert_eq!(out.status.success(), fixable, "{file}: {stderr}");
        assert!(!stderr.contains("panicked"), "{file}: {stderr}");
    }
}

#[test]
fn max_faces_limit_is_a_typed_error() {
    let dir = tempdir("limit");
    let path = dir.join("cube.obj");
    let cube = shapes::cube(3);
    std::fs::write(&path, ricciquad::io::write_obj(&cube.positions, &cube.triangles)).unwrap();
    let out = ricciquad(&["info", path.to_str().unwrap(), "--max-faces", "50"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("error [limit_exceeded]: too many faces: 108 (the limit is 50)"), "{stderr}");
    let out = ricciquad(&["info", path.to_str().unwrap(), "--max-vertices", "10", "--repair"]);
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("error [limit_exceeded]: too many vertices"));
    assert!(ricciquad(&["info", path.to_str().unwrap(), "--max-faces", "108"]).status.success());
}

// ---------------------------------------------------------------------------
// Several components

/// Components of a polygon mesh (faces sharing a vertex), each renumbered.
fn poly_components(positions: usize, faces: &[Vec<u32>]) -> Vec<Vec<Vec<u32>>> {
    let mut parent: Vec<usize> = (0..positions).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for f in faces {
        for w in f.windows(2) {
            let (a, b) = (root(&mut parent, w[0] as usize), root(&mut parent, w[1] as usize));
            parent[a] = b;
        }
    }
    let mut groups: std::collections::BTreeMap<usize, Vec<Vec<u32>>> = Default::default();
    for f in faces {
        let r = root(&mut parent, f[0] as usize);
        groups.entry(r).or_default().push(f.clone());
    }
    groups
        .into_values()
        .map(|faces| {
            let mut local = std::collections::HashMap::new();
            faces
                .iter()
                .map(|f| {
                    f.iter()
                        .map(|&v| {
                            let n = local.len() as u32;
                            *local.entry(v).or_insert(n)
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// Faces of an OBJ file (1-based `f a b c d` lines, plain indices).
fn obj_faces(text: &str) -> (usize, Vec<Vec<u32>>) {
    let vertices = text.lines().filter(|l| l.starts_with("v ")).count();
    let faces = text
        .lines()
        .filter_map(|l| l.strip_prefix("f "))
        .map(|l| l.split_whitespace().map(|t| t.split('/').next().unwrap().parse::<u32>().unwrap() - 1).collect())
        .collect();
    (vertices, faces)
}

fn shared_indexed(name: &str) -> Option<IndexedMesh> {
    let dir = common::shared_meshes()?;
    let bytes = std::fs::read(dir.join(name)).unwrap();
    Some(ricciquad::io::read_mesh(&bytes, ricciquad::io::Format::from_path(name)).unwrap())
}

/// sphere.obj + torus.off + a generated cube in one OBJ: `remesh` gives
/// three valid quad components with genus 0, 1, 0 (read back from the file).
#[test]
fn three_concatenated_meshes_remesh_to_three_quad_components() {
    let (Some(sphere), Some(torus)) = (shared_indexed("sphere.obj"), shared_indexed("torus.off")) else { return };
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let cube = shapes::transformed(&shapes::cube(6), identity, [10.0, 0.0, 0.0]);
    // torus.off is 100 times larger than the others: each part must still get quads.
    let torus = shapes::transformed(&torus, identity, [-300.0, 0.0, 0.0]);
    let all = shapes::concatenate(&[sphere, torus, cube]);
    let dir = tempdir("three");
    let (input, output, report) = (dir.join("three.obj"), dir.join("quads.obj"), dir.join("report.json"));
    std::fs::write(&input, ricciquad::io::write_obj(&all.positions, &all.triangles)).unwrap();
    let out = ricciquad(&[
        "remesh",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(report["components"].as_array().unwrap().len(), 3);
    assert_eq!(report["skipped_components"].as_array().unwrap().len(), 0);

    let (vertices, faces) = obj_faces(&std::fs::read_to_string(&output).unwrap());
    assert!(faces.iter().all(|f| f.len() == 4), "all quads");
    let components = poly_components(vertices, &faces);
    assert_eq!(components.len(), 3);
    let mut genera: Vec<i64> = components
        .iter()
        .map(|c| {
            let n = c.iter().flatten().max().unwrap() + 1;
            let t = poly_topology(n as usize, c.iter().map(Vec::as_slice));
            assert!(t.is_oriented_manifold(), "{t:?}");
            assert_eq!(t.boundary_loops, 0);
            t.genus
        })
        .collect();
    genera.sort_unstable();
    assert_eq!(genera, [0, 0, 1]);
}

/// A tetrahedron next to a cube is below `min_component_faces`: dropped
/// (not in the output) or copied (its 4 triangles in the output), and
/// reported either way.
#[test]
fn tiny_components_are_dropped_or_copied_and_reported() {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let tet = shapes::transformed(&shapes::tetrahedron(), identity, [5.0, 0.0, 0.0]);
    let mesh = SurfaceMesh::new(&shapes::concatenate(&[shapes::cube(6), tet])).unwrap();
    for action in [SmallComponents::Drop, SmallComponents::Copy] {
        let mut options = small_options(200);
        options.small_components = action;
        let result = remesh(&mesh, &options, &mut |_| {}).unwrap_or_else(|e| panic!("{action:?}: {e}"));
        let skipped = &result.report.skipped_components;
        assert_eq!(skipped.len(), 1);
        assert_eq!((skipped[0].faces, skipped[0].action), (4, action));
        assert_eq!(result.report.components.len(), 1);
        let triangles = result.quad_mesh.polygons.iter().filter(|p| p.len() == 3).count();
        assert_eq!(triangles, if action == SmallComponents::Copy { 4 } else { 0 });
        let far = result.quad_mesh.positions.iter().filter(|p| p[0] > 4.0).count();
        assert_eq!(far, if action == SmallComponents::Copy { 4 } else { 0 });
    }
}

/// User feature edges are vertex pairs of the whole input; each component
/// takes the ones among its own vertices, in its own numbering (two tori
/// side by side, no detected crease: a component's features are exactly
/// its user edges, renumbered).
#[test]
fn user_feature_edges_reach_the_component_they_lie_on() {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let torus = shapes::torus(24, 12, 2.0, 0.5);
    let shifted = shapes::transformed(&torus, identity, [10.0, 0.0, 0.0]);
    let input = shapes::concatenate(&[torus.clone(), shifted]);
    let offset = torus.positions.len() as u32;
    let [a, b, c] = input.triangles[torus.triangles.len() + 7];
    let user = vec![[a, b], [b, c], input.triangles[3][..2].try_into().unwrap()];
    assert!(a >= offset && b >= offset && c >= offset);
    let mesh = SurfaceMesh::new(&input).unwrap();
    let mut options = small_options(600);
    options.features = options.features.with_user_edges(user.clone(), false);
    let result = remesh(&mesh, &options, &mut |_| {}).expect("user edges on both components");
    assert_eq!(result.stages.len(), 2);
    let mut found = 0;
    for stage in &result.stages {
        let local: std::collections::HashMap<u32, u32> =
            stage.original_vertices.iter().enumerate().map(|(i, v)| (v.0, i as u32)).collect();
        let mine: Vec<[u32; 2]> =
            user.iter().filter_map(|&[i, j]| Some([*local.get(&i)?, *local.get(&j)?])).collect();
        // On the component as read (stage 0 re-tessellates it afterwards).
        let features: Vec<[u32; 2]> =
            stage.input_features.edges.iter().map(|&e| stage.input.edge_vertices(e).map(|v| v.0)).collect();
        assert_eq!(features.len(), mine.len());
        assert!(mine.iter().all(|&[i, j]| features.contains(&[i, j]) || features.contains(&[j, i])));
        found += mine.len();
    }
    assert_eq!(found, user.len());
}

// ---------------------------------------------------------------------------
// Random meshes

fn small_options(target_faces: usize) -> RemeshOptions {
    let mut options = RemeshOptions::default();
    options.param = options.param.with_target_faces(target_faces);
    options
}


/// One random case: a base shape and what is done to it.
#[derive(Clone, Debug)]
struct Case {
    shape: u8,
    size: usize,
    jitter: f64,
    deletions: usize,
    flips: usize,
    duplicates: usize,
    seed: u64,
}

fn base_shape(shape: u8, size: usize) -> IndexedMesh {
    match shape {
        0 => shapes::sphere(1 + size % 2),
        1 => shapes::torus(6 + 2 * size, 4 + size, 2.0, 0.7),
        2 => shapes::square_grid(3 + 2 * size),
        _ => shapes::cube(1 + size),
    }
}

fn build(case: &Case) -> IndexedMesh {
    let mut mesh = base_shape(case.shape, case.size);
    let mut rng = XorShift(case.seed | 1);
    let scale = {
        let lo = mesh.positions.iter().fold([f64::INFINITY; 3], |m, p| [m[0].min(p[0]), m[1].min(p[1]), m[2].min(p[2])]);
        let hi = mesh.positions.iter().fold([f64::NEG_INFINITY; 3], |m, p| [m[0].max(p[0]), m[1].max(p[1]), m[2].max(p[2])]);
        (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt() / (mesh.positions.len() as f64).sqrt()
    };
    for p in &mut mesh.positions {
        for c in p.iter_mut() {
            *c += case.jitter * scale * rng.unit();
        }
    }
    for _ in 0..case.deletions.min(mesh.triangles.len().saturating_sub(1)) {
        let f = rng.below(mesh.triangles.len());
        mesh.triangles.swap_remove(f);
    }
    for _ in 0..case.flips {
        let f = rng.below(mesh.triangles.len());
        mesh.triangles[f].swap(1, 2);
    }
    for _ in 0..case.duplicates {
        // A second copy of a vertex taken by one face: a crack, or a
        // coincident pair that repair welds.
        let f = rng.below(mesh.triangles.len());
        let corner = rng.below(3);
        let v = mesh.triangles[f][corner] as usize;
        mesh.positions.push(mesh.positions[v]);
        mesh.triangles[f][corner] = (mesh.positions.len() - 1) as u32;
    }
    mesh
}

/// What one case ended as (the codes are printed in the test log).
#[allow(dead_code)]
#[derive(Debug)]
enum Outcome {
    /// Rejected on load (typed mesh error).
    Rejected(&'static str),
    /// Remeshed to a valid quad mesh.
    Quads,
    /// The pipeline returned a typed error (code, message).
    Failed(&'static str, String),
}

/// Checks what a successful remesh promises: all quads, an oriented
/// manifold, finite coordinates, indices in range.
fn check_output(quad: &QuadMesh) -> Result<(), String> {
    if quad.quads.is_empty() || !quad.polygons.is_empty() {
        return Err(format!("{} quads, {} other faces", quad.quads.len(), quad.polygons.len()));
    }
    if !quad.positions.iter().flatten().all(|c| c.is_finite()) {
        return Err("a non-finite coordinate in the output".into());
    }
    let n = quad.positions.len() as u32;
    if !quad.quads.iter().flatten().all(|&i| i < n) {
        return Err("an index out of range".into());
    }
    let t = poly_topology(quad.positions.len(), quad.faces());
    if !t.is_oriented_manifold() {
        return Err(format!("not an oriented manifold: {t:?}"));
    }
    Ok(())
}

fn remesh_checked(mesh: &SurfaceMesh, options: &RemeshOptions) -> Result<Outcome, String> {
    match remesh(mesh, options, &mut |_| {}) {
        Ok(RemeshResult { quad_mesh, .. }) => check_output(&quad_mesh).map(|_| Outcome::Quads),
        Err(e) => typed(&e).map(|code| Outcome::Failed(code, e.to_string())),
    }
}

/// A typed error has a code, a one-line message and an exit class.
fn typed(e: &Error) -> Result<&'static str, String> {
    let message = e.to_string();
    if message.is_empty() || message.contains('\n') || !(2..=4).contains(&e.exit_code()) {
        return Err(format!("badly formed error {e:?}"));
    }
    if message.contains("NaN") && e.code() != "non_finite" {
        return Err(format!("a NaN leaked into an error: {message}"));
    }
    Ok(e.code())
}

/// The case as the pipeline sees it: loaded (or repaired, when `repair`),
/// then remeshed. Runs on its own thread under a deadline, panics caught.
fn run_case(case: &Case, repair_first: bool) -> Result<Outcome, String> {
    let case_owned = case.clone();
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let result = std::panic::catch_unwind(|| {
            let indexed = build(&case_owned);
            let indexed = if repair_first {
                match repair(&indexed, &RepairOptions::default()) {
                    Ok((fixed, _)) => fixed,
                    Err(e) => return Ok(Outcome::Rejected(e.code())),
                }
            } else {
                indexed
            };
            let mesh = match SurfaceMesh::new(&indexed) {
                Ok(m) => m,
                Err(e) => return Ok(Outcome::Rejected(e.code())),
            };
            let mut options = small_options(40 + 20 * case_owned.size);
            options.min_component_faces = 8;
            // Validity or a typed error is what this checks, not the quality
            // bounds: the retries would run the same stages again (up to 14
            // passes on a jittered sphere of a few dozen triangles).
            options.refine_hausdorff = None;
            options.retry_curvature_alignment = None;
            options.retry_densities = false;
            remesh_checked(&mesh, &options)
        });
        let _ = send.send(result);
    });
    match receive.recv_timeout(Duration::from_secs(60)) {
        Ok(Ok(outcome)) => outcome,
        Ok(Err(panic)) => {
            let text = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()));
            Err(format!("panic: {}", text.unwrap_or_default()))
        }
        Err(_) => Err("no answer within 60 s (a hang)".into()),
    }
}

fn case_strategy() -> impl Strategy<Value = Case> {
    (0u8..4, 0usize..3, prop_oneof![Just(0.0), 0.0..0.45f64], 0usize..4, 0usize..3, 0usize..3, any::<u64>()).prop_map(
        |(shape, size, jitter, deletions, flips, duplicates, seed)| Case {
            shape,
            size,
            jitter,
            deletions,
            flips,
            duplicates,
            seed,
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random small meshes either remesh to a valid quad mesh or get a
    /// typed error, with and without repair; never a panic or a hang.
    #[test]
    fn random_meshes_remesh_or_fail_typed(case in case_strategy()) {
        for repair_first in [false, true] {
            let outcome = run_case(&case, repair_first);
            prop_assert!(outcome.is_ok(), "{case:?} (repair {repair_first}): {}", outcome.unwrap_err());
            eprintln!("{case:?} repair={repair_first}: {:?}", outcome.unwrap());
        }
    }
}

/// The unmodified shapes all load; a clean (unjittered, unbroken) case that
/// loads must not be rejected by its own construction.
#[test]
fn unmodified_random_cases_load() {
    for shape in 0..4 {
        for size in 0..3 {
            let case = Case { shape, size, jitter: 0.0, deletions: 0, flips: 0, duplicates: 0, seed: 1 };
            assert!(SurfaceMesh::new(&build(&case)).is_ok(), "{case:?}");
        }
    }
}

// ---------------------------------------------------------------------------
// Scale and slivers

fn scaled(mesh: &IndexedMesh, s: f64) -> IndexedMesh {
    IndexedMesh { positions: mesh.positions.iter().map(|p| p.map(|c| c * s)).collect(), triangles: mesh.triangles.clone() }
}

/// A cube at 1e-6 and at 1e6 remeshes like the unit cube: same quad count
/// (the method is scale invariant), finite coordinates, at the right scale.
#[test]
fn remesh_is_scale_invariant_at_extreme_scales() {
    let options = small_options(150);
    let unit = remesh(&SurfaceMesh::new(&shapes::cube(5)).unwrap(), &options, &mut |_| {}).unwrap();
    for s in [1e-6, 1e6] {
        let mesh = SurfaceMesh::new(&scaled(&shapes::cube(5), s)).unwrap();
        let result = remesh(&mesh, &options, &mut |_| {}).unwrap_or_else(|e| panic!("scale {s}: {e}"));
        check_output(&result.quad_mesh).unwrap_or_else(|e| panic!("scale {s}: {e}"));
        assert_eq!(result.quad_mesh.quads.len(), unit.quad_mesh.quads.len(), "scale {s}");
        let extent = result.quad_mesh.positions.iter().flatten().fold(0.0f64, |m, c| m.max(c.abs()));
        assert!((extent / s - 1.0).abs() < 1e-6, "scale {s}: extent {extent}");
    }
}

/// Splits face `f` into three at a point `height` (relative to the edge)
/// above the midpoint of its first edge: a sliver of that aspect ratio.
fn with_sliver(mut mesh: IndexedMesh, f: usize, height: f64) -> IndexedMesh {
    let [a, b, c] = mesh.triangles[f];
    let [pa, pb, pc] = [a, b, c].map(|i| nalgebra::Vector3::from(mesh.positions[i as usize]));
    let mid = (pa + pb) / 2.0;
    let m = mid + (pc - mid) * height;
    mesh.positions.push([m.x, m.y, m.z]);
    let m = (mesh.positions.len() - 1) as u32;
    mesh.triangles[f] = [a, b, m];
    mesh.triangles.extend([[b, c, m], [c, a, m]]);
    mesh
}

/// A 1e-8-thin sliver (in a closed cube and in a torus) remeshes to a valid
/// quad mesh or fails with a typed error; never NaN, never a panic.
#[test]
fn slivers_do_not_leak_nan() {
    for (name, base) in [("cube", shapes::cube(5)), ("torus", shapes::torus(16, 8, 2.0, 0.7))] {
        for height in [1e-8, 1e-12] {
            let mesh = SurfaceMesh::new(&with_sliver(base.clone(), 7, height)).unwrap();
            let outcome = std::panic::catch_unwind(|| remesh_checked(&mesh, &small_options(150)));
            let outcome = outcome.unwrap_or_else(|_| panic!("{name} sliver {height}: panic"));
            let outcome = outcome.unwrap_or_else(|e| panic!("{name} sliver {height}: {e}"));
            eprintln!("{name} sliver {height}: {outcome:?}");
        }
    }
}

/// Coordinates near the ends of the f64 range, where squared lengths
/// overflow or underflow: a valid quad mesh or a typed input error, never
/// a panic and never a NaN in the output.
#[test]
fn coordinates_near_the_f64_limits_fail_typed_or_remesh() {
    for s in [1e-160, 1e160, 1e300] {
        let outcome = std::panic::catch_unwind(|| match SurfaceMesh::new(&scaled(&shapes::cube(4), s)) {
            Ok(mesh) => remesh_checked(&mesh, &small_options(100)),
            Err(e) => Ok(Outcome::Rejected(e.code())),
        });
        let outcome = outcome.unwrap_or_else(|_| panic!("scale {s}: panic"));
        let outcome = outcome.unwrap_or_else(|e| panic!("scale {s}: {e}"));
        eprintln!("scale {s}: {outcome:?}");
    }
}
