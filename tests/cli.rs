//! The `ricciquad` command line, run as a user would: JSON on stdout,
//! one-line errors on stderr, exit codes by error class.
#![cfg(not(target_arch = "wasm32"))]

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn ricciquad(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricciquad")).args(args).output().expect("the binary runs")
}

fn info_json(path: &Path) -> serde_json::Value {
    let out = ricciquad(&["info", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn info_reports_documented_counts_for_every_shared_mesh() {
    let Some(dir) = common::shared_meshes() else { return };
    for &(name, v, f, genus, loops) in common::SHARED_MESHES {
        let json = info_json(&dir.join(name));
        assert_eq!(json["vertices"], v, "{name}");
        assert_eq!(json["faces"], f, "{name}");
        assert_eq!(json["genus"], genus, "{name}");
        assert_eq!(json["boundary_loops"], loops, "{name}");
        assert_eq!(json["components"], 1, "{name}");
        for key in ["edges", "feature_edges", "feature_curves", "feature_corners", "bbox_diagonal"] {
            assert!(json[key].is_number(), "{name}: {key}");
        }
        assert!(json["bbox_diagonal"].as_f64().unwrap() > 0.0);
    }
}

/// The three raw CAD exports whose corners differ by rounding noise
/// (~1e-16; wild/SOURCES.md): an exact weld leaves cracks and pinched
/// vertices (`non_manifold_vertex`), the default tolerance weld gives the
/// documented closed surface. (file, vertices, genus, vertices merged)
const NOISY_WILD_MESHES: &[(&str, usize, i64, usize)] =
    &[("angle_block.STL", 352, 1, 46), ("idler_riser.STL", 782, 3, 21), ("octagonal_pocket.ply", 1631, 1, 27)];

#[test]
fn rounding_noise_in_cad_exports_is_welded_on_load() {
    let Some(dir) = common::shared_meshes() else { return };
    for &(name, vertices, genus, merged) in NOISY_WILD_MESHES {
        let path = dir.join("wild").join(name);
        let json = info_json(&path);
        assert_eq!((json["components"].as_u64(), json["genus"].as_i64()), (Some(1), Some(genus)), "{name}: {json}");
        assert_eq!((json["boundary_loops"].as_u64(), json["vertices"].as_u64()), (Some(0), Some(vertices as u64)), "{name}");
        assert_eq!(json["weld"]["merged_vertices"], merged, "{name}: {}", json["weld"]);
        assert_eq!(json["weld"]["dropped_faces"], 0, "{name}");
        assert_eq!(json["weld"]["tolerance"], 1e-9, "{name}");
        // Exact welding only: the cracks stay.
        let exact = ricciquad(&["info", path.to_str().unwrap(), "--weld-tolerance", "0"]);
        let cracked = !exact.status.success() || {
            let json: serde_json::Value = serde_json::from_slice(&exact.stdout).unwrap();
            json["components"] != 1 || json["boundary_loops"] != 0
        };
        assert!(cracked, "{name}: an exact weld gives a closed surface too");
    }
}

#[test]
fn weld_tolerance_outside_zero_to_one_is_an_invalid_option() {
    let dir = tempdir("cli-weld");
    let cube = write_mesh(&dir, "cube.obj", &ricciquad::mesh::shapes::cube(2));
    for bad in ["-1e-9", "1", "NaN", "x"] {
        let message = assert_clean_failure(&["info", cube.to_str().unwrap(), "--weld-tolerance", bad]);
        assert!(message.contains("invalid_option") && message.contains("weld-tolerance"), "{message}");
    }
    let json = info_json(&cube);
    assert_eq!(json["weld"]["merged_vertices"], 0);
}

/// Bad input exits with code 2 and one line on stderr, never a panic.
fn assert_clean_failure(args: &[&str]) -> String {
    let out = ricciquad(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.stdout.is_empty());
    stderr
}

#[test]
fn bad_inputs_exit_2_with_a_one_line_message() {
    let dir = tempdir("cli-bad");
    let nonmanifold = dir.join("fan.obj");
    std::fs::write(&nonmanifold, "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n").unwrap();
    let message = assert_clean_failure(&["info", nonmanifold.to_str().unwrap()]);
    assert!(message.contains("non-manifold edge"), "{message}");

    let truncated = dir.join("cut.stl");
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&10u32.to_le_bytes());
    stl.extend_from_slice(&[0u8; 50 * 3 + 17]);
    std::fs::write(&truncated, stl).unwrap();
    assert_clean_failure(&["info", truncated.to_str().unwrap()]);

    let garbage = dir.join("noise.bin");
    std::fs::write(&garbage, common::XorShift(0x2545F4914F6CDD1D).bytes(4096)).unwrap();
    assert_clean_failure(&["info", garbage.to_str().unwrap()]);

    assert_clean_failure(&["info", dir.join("missing.obj").to_str().unwrap()]);
    assert_clean_failure(&["info", nonmanifold.to_str().unwrap(), "--no-such-option", "1"]);
    assert_clean_failure(&["frobnicate"]);
    let cube = write_mesh(&dir, "cube.obj", &ricciquad::mesh::shapes::cube(4));
    let out = dir.join("out.obj");
    for bad in ["-0.1", "1", "NaN"] {
        let message = assert_clean_failure(&["remesh", cube.to_str().unwrap(), "-o", out.to_str().unwrap(), "--refine-hausdorff", bad]);
        assert!(message.contains("refine-hausdorff"), "{message}");
    }
    for bad in ["-0.1", "inf", "NaN"] {
        let message =
            assert_clean_failure(&["remesh", cube.to_str().unwrap(), "-o", out.to_str().unwrap(), "--retry-curvature-alignment", bad]);
        assert!(message.contains("retry-curvature-alignment"), "{message}");
    }
    // The density retry's switch takes no value, and turns the retry off.
    assert_clean_failure(&["remesh", cube.to_str().unwrap(), "-o", out.to_str().unwrap(), "--no-retry-densities", "yes"]);
    let run = ricciquad(&["remesh", cube.to_str().unwrap(), "-o", out.to_str().unwrap(), "--no-retry-densities"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object");
    assert!(report["components"][0]["density_retry"].is_null());
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ricciquad-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `mesh` written as OBJ to `dir/name`; returns the path.
fn write_mesh(dir: &Path, name: &str, mesh: &ricciquad::mesh::IndexedMesh) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, ricciquad::io::write_obj(&mesh.positions, &mesh.triangles)).unwrap();
    path
}

/// Every file in tests/data/bad gets the error code listed in its EXPECTED file.
#[test]
fn bad_corpus_gets_its_expected_error_codes() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    let expected = std::fs::read_to_string(dir.join("EXPECTED")).unwrap();
    let mut checked = 0;
    for line in expected.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()) {
        let mut fields = line.split_whitespace();
        let (file, code) = (fields.next().unwrap(), fields.next().unwrap());
        checked += 1;
        if code == "too_small" {
            continue; // loads fine; only remesh refuses it (tests/reliability.rs)
        }
        let stderr = assert_clean_failure(&["info", dir.join(file).to_str().unwrap()]);
        assert!(stderr.starts_with(&format!("error [{code}]")), "{file}: expected {code}, got {stderr}");
    }
    let files = std::fs::read_dir(&dir).unwrap().count() - 1;
    assert_eq!(checked, files, "every bad file has an expected code");
}

/// `--strokes FILE` for `field` and `remesh`: a good file runs, a point off
/// the surface is `stroke_off_surface` (exit 2, the input class), a
/// malformed line is `invalid_option` naming the line.
#[test]
fn strokes_file_is_read_checked_and_its_errors_name_the_place() {
    let dir = tempdir("cli-strokes");
    let sphere = write_mesh(&dir, "sphere.obj", &ricciquad::mesh::shapes::sphere(3));
    let sphere = sphere.to_str().unwrap();
    // The equator, 1% outside the unit sphere, as one closed polyline.
    let equator: Vec<String> = (0..=32)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 32.0;
            format!("{} {} 0", 1.01 * a.cos(), 1.01 * a.sin())
        })
        .collect();
    let good = dir.join("good.txt");
    std::fs::write(&good, format!("# the equator\n\n{}\n", equator.join(" "))).unwrap();
    let good = good.to_str().unwrap();
    let field = ricciquad(&["field", sphere, "--strokes", good]);
    assert!(field.status.success(), "{}", String::from_utf8_lossy(&field.stderr));
    let out = dir.join("out.obj");
    let remesh = ricciquad(&["remesh", sphere, "-o", out.to_str().unwrap(), "--strokes", good]);
    assert!(remesh.status.success(), "{}", String::from_utf8_lossy(&remesh.stderr));

    // The second stroke's third point is 0.3 outside: 10% of the diagonal 2√3.
    let off = dir.join("off.txt");
    std::fs::write(&off, format!("{}\n0 0 1.01 0.1 0 1.0 0 0 1.35\n", equator.join(" "))).unwrap();
    let off = off.to_str().unwrap();
    for args in [vec!["field", sphere, "--strokes", off], vec!["remesh", sphere, "-o", out.to_str().unwrap(), "--strokes", off]] {
        let message = assert_clean_failure(&args);
        assert!(message.starts_with("error [stroke_off_surface]"), "{args:?}: {message}");
        assert!(message.contains("stroke 1, point 2"), "{args:?}: {message}");
    }

    let malformed = dir.join("malformed.txt");
    std::fs::write(&malformed, format!("{}\n# fine so far\n0 0 1.01 0.1 0\n", equator.join(" "))).unwrap();
    let message = assert_clean_failure(&["field", sphere, "--strokes", malformed.to_str().unwrap()]);
    assert!(message.starts_with("error [invalid_option]") && message.contains("line 3"), "{message}");
}

/// A `--features` pair whose vertices exist but share no edge is the typed
/// `not_an_edge` naming the pair, for `info` and `remesh` alike.
#[test]
fn a_feature_pair_that_is_no_edge_is_not_an_edge() {
    let dir = tempdir("cli-not-an-edge");
    let mesh = ricciquad::mesh::shapes::sphere(2);
    let sphere = write_mesh(&dir, "sphere.obj", &mesh);
    let sphere = sphere.to_str().unwrap();
    // Vertex 0 and the vertex farthest from it are on opposite sides.
    let p = |i: usize| mesh.positions[i];
    let far = (0..mesh.positions.len())
        .max_by(|&a, &b| {
            let d = |i: usize| (0..3).map(|k| (p(i)[k] - p(0)[k]).powi(2)).sum::<f64>();
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let features = dir.join("features.txt");
    std::fs::write(&features, format!("0 {far}\n")).unwrap();
    let features = features.to_str().unwrap();
    let out = dir.join("out.obj");
    for args in [vec!["info", sphere, "--features", features], vec!["remesh", sphere, "-o", out.to_str().unwrap(), "--features", features]] {
        let message = assert_clean_failure(&args);
        assert!(message.starts_with("error [not_an_edge]"), "{args:?}: {message}");
        assert!(message.contains(&far.to_string()), "{args:?}: {message}");
    }
}

/// `--faces` far below what a model's cones admit is `density_too_coarse`
/// (exit 2, the input class), and the message names the count to use (the
/// default sizing's, a quad per input vertex), which remeshes.
#[test]
fn a_count_too_coarse_for_the_model_is_density_too_coarse_naming_the_default() {
    let dir = tempdir("cli-coarse");
    let torus = ricciquad::mesh::shapes::torus(40, 16, 3.0, 1.0);
    let path = write_mesh(&dir, "torus.obj", &torus);
    let out = dir.join("out.obj");
    let (path, out) = (path.to_str().unwrap(), out.to_str().unwrap());
    let stderr = assert_clean_failure(&["remesh", path, "-o", out, "--faces", "1"]);
    assert!(stderr.starts_with("error [density_too_coarse]"), "{stderr}");
    let suggested = torus.positions.len().to_string();
    assert!(stderr.contains(&format!("asks for {suggested} quads")), "{stderr}");
    let run = ricciquad(&["remesh", path, "-o", out, "--faces", &suggested]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}
