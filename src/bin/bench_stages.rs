//! `bench_stages [--runs N] [--curvature-alignment W] [MESH ...]`: median
//! time of every pipeline stage on every mesh (default: all shared meshes in
//! `../shared/meshes`), as a table on stderr and one JSON object on stdout.
//!
//! The stages are a list ([`STAGES`]) of named functions over a [`Run`] that
//! carries each stage's output to the next; a new stage adds one entry.
//! Each stage is timed `N` times (default 5) on the output of the previous
//! stage's last run, and reports the median plus a few facts about its result.

use ricciquad::features::{detect_features, FeatureOptions, Features};
use ricciquad::field::{compute_cross_field, CrossField, FieldOptions};
use ricciquad::mesh::SurfaceMesh;
use ricciquad::Error;
use serde_json::{json, Value};
use std::time::Instant;

/// The state of one pipeline run: the input and every stage's output so far.
struct Run {
    mesh: SurfaceMesh,
    field_options: FieldOptions,
    features: Option<Features>,
    field: Option<CrossField>,
}

/// A named stage: computes its output into the [`Run`] and returns facts about it.
struct Stage {
    name: &'static str,
    run: fn(&mut Run) -> Result<Value, Error>,
}

/// The pipeline, in order.
const STAGES: &[Stage] = &[Stage { name: "features", run: features_stage }, Stage { name: "field", run: field_stage }];

fn features_stage(run: &mut Run) -> Result<Value, Error> {
    let features = detect_features(&run.mesh, &FeatureOptions::default())?;
    let facts = json!({ "edges": features.edges.len(), "corners": features.corners.len() });
    run.features = Some(features);
    Ok(facts)
}

fn field_stage(run: &mut Run) -> Result<Value, Error> {
    let features = run.features.as_ref().expect("features run first");
    let field = compute_cross_field(&run.mesh, features, &run.field_options)?;
    let s = field.summary();
    let facts = json!({ "valence3": s.valence3, "valence5": s.valence5, "other": s.other, "energy": s.energy });
    run.field = Some(field);
    Ok(facts)
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    let n = samples.len();
    if n % 2 == 1 {
        samples[n / 2]
    } else {
        0.5 * (samples[n / 2 - 1] + samples[n / 2])
    }
}

/// Times every stage on one mesh file.
fn bench_mesh(path: &str, runs: usize, field_options: &FieldOptions) -> Result<Value, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error::invalid_option("MESH", format!("cannot read {path}: {e}")))?;
    let mesh = ricciquad::input::load_mesh(&bytes, ricciquad::io::Format::from_path(path))?;
    let (vertices, faces) = (mesh.vertex_count(), mesh.face_count());
    let mut run = Run { mesh, field_options: field_options.clone(), features: None, field: None };
    let mut stages = serde_json::Map::new();
    for stage in STAGES {
        let mut samples = Vec::with_capacity(runs);
        let mut facts = Value::Null;
        for _ in 0..runs {
            let start = Instant::now();
            facts = (stage.run)(&mut run)?;
            samples.push(start.elapsed().as_secs_f64() * 1e3);
        }
        stages.insert(stage.name.to_string(), json!({ "median_ms": median(samples), "result": facts }));
    }
    Ok(json!({ "mesh": path, "vertices": vertices, "faces": faces, "stages": stages }))
}

fn default_meshes() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.path().to_string_lossy().into_owned())
                .filter(|p| [".off", ".obj", ".stl", ".ply"].iter().any(|x| p.ends_with(x)))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

fn parse_args() -> Result<(usize, FieldOptions, Vec<String>), Error> {
    let mut runs = 5;
    let mut options = FieldOptions::default();
    let mut meshes = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or_else(|| Error::invalid_option(name, "expects a value"));
        match arg.as_str() {
            "--runs" => {
                runs = value("--runs")?.parse().map_err(|_| Error::invalid_option("--runs", "expects a count"))?;
            }
            "--curvature-alignment" => {
                let w = value("--curvature-alignment")?;
                options = options.with_curvature_alignment(
                    w.parse().map_err(|_| Error::invalid_option("--curvature-alignment", "expects a number"))?,
                );
            }
            _ => meshes.push(arg),
        }
    }
    if meshes.is_empty() {
        meshes = default_meshes();
    }
    Ok((runs.max(1), options, meshes))
}

fn main() {
    let (runs, options, meshes) = parse_args().unwrap_or_else(|e| {
        eprintln!("error [{}]: {e}", e.code());
        std::process::exit(e.exit_code());
    });
    let header: String = STAGES.iter().map(|s| format!(" {:>12}", format!("{} ms", s.name))).collect();
    eprintln!("{:<22} {:>7} {:>7}{header}  field singularities (v3/v5/other)", "mesh", "V", "F");
    let mut results = Vec::new();
    for path in &meshes {
        match bench_mesh(path, runs, &options) {
            Ok(result) => {
                let name = path.rsplit('/').next().unwrap_or(path);
                let times: String = STAGES
                    .iter()
                    .map(|s| format!(" {:>12.2}", result["stages"][s.name]["median_ms"].as_f64().unwrap_or(f64::NAN)))
                    .collect();
                let f = &result["stages"]["field"]["result"];
                eprintln!(
                    "{name:<22} {:>7} {:>7}{times}  {}/{}/{}",
                    result["vertices"], result["faces"], f["valence3"], f["valence5"], f["other"]
                );
                results.push(result);
            }
            Err(e) => {
                eprintln!("{path}: error [{}]: {e}", e.code());
                results.push(json!({ "mesh": path, "error": e.to_string() }));
            }
        }
    }
    println!("{}", json!({ "runs": runs, "results": results }));
}
