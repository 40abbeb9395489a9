//! Issue 17: the thirteen raw exports of `../shared/meshes/wild/` (CAD
//! parts with needles, fans and near-duplicate vertices, scans; see its
//! SOURCES.md) through the command line with its defaults, as a user runs
//! it. Each written OBJ is read back with the acceptance module's own
//! parser and checked there: an exit code other than 0 must be a typed
//! error (exit 2, 3 or 4 with one `error [code]: …` line), never a panic;
//! every output is all quads, manifold, oriented, one component with the
//! input's genus and boundary loops; and the files in [`ACCEPTABLE`] meet
//! every quality bound. Skipped when the shared folder is missing.

mod common;

use common::acceptance::{assert_acceptable, check_valid, parse_obj, quality};
use ricciquad::features::FeatureOptions;
use std::path::Path;
use std::process::Command;

/// (file, genus, boundary loops, CAD part) as SOURCES.md gives them. CAD
/// parts keep their 35° creases; the organic ones their boundaries only.
const WILD: &[(&str, i64, usize, bool)] = &[
    ("abc4.stl", 0, 0, true),
    ("abc6.stl", 1, 0, true),
    ("abc9.stl", 0, 0, true),
    ("angle_block.STL", 1, 0, true),
    ("busted.STL", 0, 0, false),
    ("dino.off", 0, 0, false),
    ("face.obj", 0, 1, false),
    ("groups.obj", 0, 0, true),
    ("idler_riser.STL", 3, 0, true),
    ("oblong.off", 0, 0, true),
    ("octagonal_pocket.ply", 1, 0, true),
    ("plate_holes.STL", 5, 0, true),
    ("u_arch.off", 0, 0, true),
];

/// The files that meet every bound with the defaults (stage 0 on) today;
/// the others are the open part of issue 17 (docs/ARCHITECTURE.md,
/// "Current limits").
const ACCEPTABLE: &[&str] =
    &["abc4.stl", "abc9.stl", "angle_block.STL", "busted.STL", "groups.obj", "oblong.off", "u_arch.off"];

/// What one run gave.
enum Outcome {
    Written(String),
    Refused { code: i32, message: String },
}

fn run_cli(path: &Path, cad: bool, scratch: &Path) -> Outcome {
    let name = path.file_name().unwrap().to_str().unwrap();
    let out = scratch.join(format!("{name}.obj"));
    let mut command = Command::new(env!("CARGO_BIN_EXE_ricciquad"));
    command.args(["remesh", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    if !cad {
        let none = scratch.join("no-features.txt");
        std::fs::write(&none, "").unwrap();
        command.args(["--features", none.to_str().unwrap(), "--replace-features"]);
    }
    let run = command.output().expect("the CLI runs");
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    match run.status.code() {
        Some(0) => Outcome::Written(std::fs::read_to_string(&out).expect("the OBJ was written")),
        code => {
            let code = code.unwrap_or(-1);
            assert!(matches!(code, 2..=4), "{name}: exit {code}, not a typed error (a panic?): {stderr}");
            assert!(stderr.lines().count() == 1 && stderr.starts_with("error ["), "{name}: {stderr}");
            Outcome::Refused { code, message: stderr.trim().to_string() }
        }
    }
}

#[test]
fn wild_files_remesh_to_valid_quad_meshes_or_fail_typed() {
    let Some(dir) = common::shared_meshes().map(|d| d.join("wild")) else { return };
    if !dir.is_dir() {
        return;
    }
    let scratch = std::env::temp_dir().join(format!("ricciquad-wild-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    // Two at a time: the machine's cores.
    let outcomes: Vec<Outcome> = std::thread::scope(|scope| {
        let halves: Vec<_> = [0, 1]
            .map(|half| {
                let (dir, scratch) = (&dir, &scratch);
                scope.spawn(move || {
                    WILD.iter()
                        .enumerate()
                        .filter(|(i, _)| i % 2 == half)
                        .map(|(i, &(file, _, _, cad))| (i, run_cli(&dir.join(file), cad, scratch)))
                        .collect::<Vec<_>>()
                })
            })
            .into_iter()
            .collect();
        let mut all: Vec<(usize, Outcome)> = halves.into_iter().flat_map(|h| h.join().expect("no panic")).collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, o)| o).collect()
    });
    let _ = std::fs::remove_dir_all(&scratch);

    for (&(file, genus, loops, cad), outcome) in WILD.iter().zip(&outcomes) {
        match outcome {
            Outcome::Written(obj) => {
                let polys = parse_obj(obj);
                check_valid(file, &polys, genus, loops);
                let mesh = common::load_shared(&format!("wild/{file}")).expect("the CLI read it");
                let features = if cad {
                    FeatureOptions::default()
                } else {
                    FeatureOptions::default().with_user_edges(Vec::new(), true)
                };
                let q = quality(&polys, &mesh, &features);
                eprintln!(
                    "{file}: {} quads, min SJ {:.3}, flipped {}, Hausdorff {:.4}, features {:.3}{}",
                    polys.faces.len(),
                    q.min_scaled_jacobian,
                    q.flipped,
                    q.hausdorff,
                    q.features,
                    if q.is_acceptable() { "" } else { " (misses a bound)" }
                );
                if ACCEPTABLE.contains(&file) {
                    assert_acceptable(file, &q);
                }
            }
            Outcome::Refused { code, message } => {
                eprintln!("{file}: exit {code}: {message}");
                assert!(!ACCEPTABLE.contains(&file), "{file} must remesh: {message}");
            }
        }
    }
}
