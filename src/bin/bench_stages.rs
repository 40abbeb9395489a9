//! `bench_stages [--runs N] [--warmup W] [--keep-triangulation] [--scaling] [--session] [MESH ...]`: the median
//! time of every pipeline stage and the peak memory, per mesh (default: all
//! shared meshes in `../shared/meshes`), as a table on stderr and one JSON
//! object on stdout. See `bench/README.md`.
//!
//! Every run is one [`remesh`] call; the stage times are the ones its report
//! gives (`RemeshReport::timings_ms`), so the stage sequence lives only in
//! the pipeline, and a stage added there shows up here as a new column.
//! Options are the CLI's defaults (target faces = input vertex count; stage 0
//! on, off with `--keep-triangulation`, as the CLI's), except that the output is not validated: a mesh whose output is not yet a valid
//! quad mesh is still timed, and the "valid" column says which ones are.
//!
//! Peak memory is process-wide (Linux `VmHWM`; under WASI the size of the
//! linear memory, which only grows), so natively each mesh is measured in a
//! fresh child process: the bench re-invokes itself with `--one MESH` and
//! reads the JSON line the child prints. Under WASI there are no child
//! processes; `bench/run.mjs` starts one wasm instance per mesh instead.
//!
//! `--scaling` adds the same shape at growing sizes: `--scaling-mesh`
//! (default fandisk) split `k × k` per triangle for each `k` of
//! `--scaling-levels` (default 1,2,3,5: about 14k, 58k, 130k and 361k
//! triangles for fandisk), `--scaling-runs` times (default 3) after
//! `--scaling-warmup` untimed runs (default 1), and prints the fitted exponent per stage (least
//! squares of ln t against ln F).
//!
//! `--session` instead times a [`Session`] on the first mesh given (default
//! fandisk): a first `remesh` at the default density, then a density-only
//! one at 1.5× the first run's quad count, `--runs` times each in a fresh
//! session; it prints both median times, their ratio (issue 19 asks ≤ 35%)
//! and the density-only run's stage times, which say what dominates it.

use ricciquad::io::{read_mesh, Format};
use ricciquad::mesh::{shapes, topology, SurfaceMesh};
use ricciquad::pipeline::{remesh, RemeshOptions, RemeshResult, Session, StageTimings, STAGES};
use ricciquad::Error;
use serde_json::{json, Map, Value};

/// One mesh to measure: a file, optionally split `subdivide × subdivide`.
#[derive(Clone, Debug)]
struct MeshSpec {
    path: String,
    subdivide: usize,
    /// Stage 0 on ([`RemeshOptions::retessellate`]); off with `--keep-triangulation`.
    retessellate: bool,
}

impl MeshSpec {
    fn name(&self) -> String {
        let file = self.path.rsplit('/').next().unwrap_or(&self.path);
        if self.subdivide > 1 {
            format!("{file} k={}", self.subdivide)
        } else {
            file.to_string()
        }
    }
}

/// Command-line settings.
#[derive(Clone, Debug)]
struct Settings {
    runs: usize,
    warmup: usize,
    scaling_runs: usize,
    scaling_warmup: usize,
    meshes: Vec<MeshSpec>,
    scaling: Vec<MeshSpec>,
    /// `--one`: measure `meshes[0]` in this process and print one JSON line.
    one: bool,
    /// `--session`: time a session's first and density-only runs on `meshes[0]`.
    session: bool,
}

/// The stage names in the pipeline's order ([`StageTimings::NAMES`]).
fn stage_names() -> Vec<String> {
    StageTimings::NAMES.iter().map(|name| name.to_string()).collect()
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    let n = samples.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        samples[n / 2]
    } else {
        0.5 * (samples[n / 2 - 1] + samples[n / 2])
    }
}

/// Bytes of peak memory so far and what was measured: natively the
/// process's high-water resident set (Linux), under wasm the linear memory
/// (64 KiB pages; it never shrinks, so its size is its peak).
fn peak_memory() -> (Option<u64>, &'static str) {
    #[cfg(target_arch = "wasm32")]
    {
        (Some(core::arch::wasm32::memory_size::<0>() as u64 * 65536), "wasm linear memory")
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let kib = std::fs::read_to_string("/proc/self/status").ok().and_then(|status| {
            let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
            line.split_whitespace().nth(1)?.parse::<u64>().ok()
        });
        (kib.map(|k| k * 1024), "VmHWM")
    }
}

/// Loads (and subdivides) the mesh of `spec`.
fn load(spec: &MeshSpec) -> Result<SurfaceMesh, Error> {
    let bytes =
        std::fs::read(&spec.path).map_err(|e| Error::invalid_option("MESH", format!("cannot read {}: {e}", spec.path)))?;
    let mut indexed = read_mesh(&bytes, Format::from_path(&spec.path))?;
    indexed.remove_unreferenced_vertices();
    if spec.subdivide > 1 {
        indexed = shapes::subdivide(&indexed, spec.subdivide);
    }
    Ok(SurfaceMesh::new(&indexed)?)
}

/// The pipeline's output invariants (all quads, oriented manifold, the
/// input's genus and boundary loops, no T-junction) per component, as the
/// pipeline checks them when `validate_output` is on; `Err` names the first
/// one that fails.
fn validity(result: &RemeshResult) -> Result<(), String> {
    for (index, (stages, report)) in result.stages.iter().zip(&result.report.components).enumerate() {
        let q = &report.quad;
        let expected = topology(stages.mesh.connectivity());
        let problem = if q.quads == 0 {
            Some("no quads".to_string())
        } else if q.non_quads > 0 {
            Some(format!("{} non-quads", q.non_quads))
        } else if !q.topology.is_oriented_manifold() {
            Some("not an oriented manifold".to_string())
        } else if (q.topology.genus, q.topology.boundary_loops) != (expected.genus, expected.boundary_loops) {
            Some(format!(
                "genus {} / {} loops, input {} / {}",
                q.topology.genus, q.topology.boundary_loops, expected.genus, expected.boundary_loops
            ))
        } else if q.t_junctions > 0 {
            Some(format!("{} T-junctions", q.t_junctions))
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(format!("component {index}: {problem}"));
        }
    }
    Ok(())
}

/// `warmup` untimed then `runs` timed remesh calls of one mesh, in this
/// process. A failing run stops the mesh and is recorded with the stage it
/// failed in (the one after the last stage the pipeline reported done).
fn measure(spec: &MeshSpec, runs: usize, warmup: usize) -> Value {
    let names = stage_names();
    let mut out = json!({ "mesh": spec.name(), "path": spec.path, "subdivide": spec.subdivide, "stages": names });
    let mesh = match load(spec) {
        Ok(mesh) => mesh,
        Err(e) => {
            out["error"] = json!({ "code": e.code(), "message": e.to_string(), "stage": "load" });
            return out;
        }
    };
    out["vertices"] = json!(mesh.vertex_count());
    out["faces"] = json!(mesh.face_count());
    out["memory_after_load_bytes"] = json!(peak_memory().0);
    let mut options = RemeshOptions::default();
    // As the CLI: the quad count the grid sizing asks for.
    options.validate_output = false;
    options.retessellate = spec.retessellate;

    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut last = None;
    for run in 0..warmup + runs {
        // The previous run's result (every stage's output) goes first: kept
        // alive, it would add a whole run's data to the peak measured.
        last = None;
        let mut done: Option<&'static str> = None;
        match remesh(&mesh, &options, &mut |p| done = Some(p.stage)) {
            Ok(result) => {
                if run >= warmup {
                    let timings = serde_json::to_value(result.report.timings_ms).expect("plain record");
                    // A stage that did not run (stage 0 turned off) has no entry.
                    for (name, column) in names.iter().zip(&mut samples) {
                        column.extend(timings[name].as_f64());
                    }
                }
                last = Some(result);
            }
            Err(e) => {
                let stage = match done {
                    None => STAGES[0],
                    Some(s) => STAGES.iter().skip_while(|x| **x != s).nth(1).copied().unwrap_or(s),
                };
                out["error"] = json!({ "code": e.code(), "message": e.to_string(), "stage": stage, "run": run });
                break;
            }
        }
    }
    let mut medians = Map::new();
    let mut all = Map::new();
    for (name, column) in names.iter().zip(samples) {
        if !column.is_empty() {
            medians.insert(name.clone(), json!(median(column.clone())));
            all.insert(name.clone(), json!(column));
        }
    }
    out["runs"] = json!(all.values().next().and_then(Value::as_array).map_or(0, Vec::len));
    out["median_ms"] = Value::Object(medians);
    out["samples_ms"] = Value::Object(all);
    if let Some(result) = &last {
        let valid = validity(result);
        out["valid"] = json!(valid.is_ok());
        out["invalid_reason"] = json!(valid.err());
        out["quads"] = json!(result.quad_mesh.quads.len());
    }
    let (peak, kind) = peak_memory();
    out["peak_memory_bytes"] = json!(peak);
    out["memory_kind"] = json!(kind);
    out
}

/// `--session`: per run a fresh [`Session`] on the mesh of `spec`, a first
/// `remesh` with the bench's options (the grid sizing's quad count), then a
/// density-only one at 1.5× the quads the first returned. Medians of both
/// wall times, their ratio and the second run's stage times.
fn measure_session(spec: &MeshSpec, runs: usize, warmup: usize) -> Result<Value, Error> {
    let mesh = load(spec)?;
    let mut options = RemeshOptions::default();
    options.validate_output = false;
    options.retessellate = spec.retessellate;
    let names = stage_names();
    let (mut first_ms, mut second_ms) = (Vec::new(), Vec::new());
    let mut first_stages: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut second_stages: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut quads = (0, 0);
    let mut retries = Value::Null;
    for run in 0..warmup + runs {
        let mut session = Session::new(mesh.clone());
        let first = session.remesh(&options)?;
        let mut denser = options.clone();
        let target = (1.5 * first.quad_mesh.quads.len() as f64).round() as usize;
        denser.param = denser.param.with_target_faces(target);
        let second = session.remesh(&denser)?;
        if run < warmup {
            continue;
        }
        first_ms.push(first.report.timings_ms.total);
        second_ms.push(second.report.timings_ms.total);
        for (result, columns) in [(&first, &mut first_stages), (&second, &mut second_stages)] {
            let timings = serde_json::to_value(result.report.timings_ms).expect("plain record");
            for (name, column) in names.iter().zip(columns.iter_mut()) {
                column.extend(timings[name].as_f64());
            }
        }
        quads = (first.quad_mesh.quads.len(), second.quad_mesh.quads.len());
        let c = &second.report.components[0];
        retries = json!({ "refinement_passes": c.refinement.len(), "curvature_retry": c.curvature_retry.is_some(),
            "density_tries": c.density_retry.as_ref().map_or(0, |d| d.tries.len()),
            "missed_bounds_first_pass": c.curvature_retry.as_ref().map(|r| r.missed_before) });
    }
    let (first, second) = (median(first_ms), median(second_ms));
    let medians = |columns: Vec<Vec<f64>>| -> Map<String, Value> {
        names
            .iter()
            .zip(columns)
            .filter(|(_, column)| !column.is_empty())
            .map(|(name, column)| (name.clone(), json!(median(column))))
            .collect()
    };
    let (first_stages, stages) = (medians(first_stages), medians(second_stages));
    let breakdown = |stages: &Map<String, Value>| -> String {
        stages.iter().map(|(name, ms)| format!(" {}={:.0}", short(name), ms.as_f64().unwrap_or(f64::NAN))).collect()
    };
    eprintln!("{}: session, {runs} runs after {warmup} warm-up (median ms)", spec.name());
    eprintln!("  first remesh          {first:>9.1}  ({} quads)", quads.0);
    eprintln!("  density-only (1.5×)   {second:>9.1}  ({} quads)  ratio {:.1}%", quads.1, 100.0 * second / first);
    eprintln!("  first stages:       {}", breakdown(&first_stages));
    eprintln!("  density-only stages:{}", breakdown(&stages));
    eprintln!("  density-only second tries: {retries}");
    Ok(json!({ "mesh": spec.name(), "runs": runs, "first_ms": first, "density_only_ms": second, "ratio": second / first,
        "quads": [quads.0, quads.1], "first_stages_ms": first_stages, "density_only_stages_ms": stages, "density_only_tries": retries }))
}

/// Measures one mesh in a fresh child process (so its peak memory is its
/// own); under wasm, where there are none, in this process.
fn measure_isolated(spec: &MeshSpec, runs: usize, warmup: usize) -> Value {
    #[cfg(target_arch = "wasm32")]
    {
        measure(spec, runs, warmup)
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let failed = |message: String| json!({ "mesh": spec.name(), "path": spec.path, "subdivide": spec.subdivide,
            "error": { "code": "bench", "message": message, "stage": "process" } });
        let exe = match std::env::current_exe() {
            Ok(exe) => exe,
            Err(e) => return failed(format!("cannot find the bench executable: {e}")),
        };
        let output = std::process::Command::new(exe)
            .args(["--one", &spec.path, "--subdivide", &spec.subdivide.to_string()])
            .args((!spec.retessellate).then_some("--keep-triangulation"))
            .args(["--runs", &runs.to_string(), "--warmup", &warmup.to_string()])
            .stderr(std::process::Stdio::inherit())
            .output();
        match output {
            Err(e) => failed(format!("cannot start the child: {e}")),
            Ok(output) => {
                let stdout = String::from_utf8_lossy(&output.stdout);
                match stdout.lines().last().map(serde_json::from_str::<Value>) {
                    Some(Ok(value)) if output.status.success() => value,
                    _ => failed(format!("the child exited with {} and no result", output.status)),
                }
            }
        }
    }
}

/// Least-squares slope of ln t against ln n over the points with t > 0.
fn fitted_exponent(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> =
        points.iter().filter(|(n, t)| *n > 0.0 && *t > 0.0 && t.is_finite()).map(|(n, t)| (n.ln(), t.ln())).collect();
    if logs.len() < 2 {
        return None;
    }
    let k = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / k, logs.iter().map(|p| p.1).sum::<f64>() / k);
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Short column headers for the stage names.
fn short(name: &str) -> &str {
    match name {
        "cross_field" => "field",
        "quantization" => "quant",
        "extraction" => "extract",
        other => other,
    }
}

fn cell(value: Option<f64>, width: usize, digits: usize) -> String {
    match value {
        Some(v) if v.is_finite() => format!(" {v:>width$.digits$}"),
        _ => format!(" {:>width$}", "-"),
    }
}

/// The table header: a column per stage.
fn print_header(names: &[String]) {
    let header: String = names.iter().map(|n| format!(" {:>8}", short(n))).collect();
    eprintln!("{:<22} {:>7} {:>7} {:>5}{header} {:>8}  note", "mesh", "V", "F", "valid", "peak MiB");
}

/// One table row per mesh: median ms per stage, validity, peak memory.
fn print_rows(results: &[Value], names: &[String]) {
    for r in results {
        let times: String = names.iter().map(|n| cell(r["median_ms"][n].as_f64(), 8, 1)).collect();
        let valid = match r["valid"].as_bool() {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        };
        let mib = r["peak_memory_bytes"].as_f64().map(|b| b / (1024.0 * 1024.0));
        let note = if let Some(e) = r.get("error").filter(|e| !e.is_null()) {
            format!("failed in {}: [{}] {}", e["stage"].as_str().unwrap_or("?"), e["code"].as_str().unwrap_or("?"), e["message"].as_str().unwrap_or(""))
        } else {
            r["invalid_reason"].as_str().unwrap_or("").to_string()
        };
        eprintln!(
            "{:<22} {:>7} {:>7} {valid:>5}{times}{}  {note}",
            r["mesh"].as_str().unwrap_or("?"),
            r["vertices"].as_u64().map_or("-".into(), |v| v.to_string()),
            r["faces"].as_u64().map_or("-".into(), |v| v.to_string()),
            cell(mib, 8, 1)
        );
    }
}

/// The fitted exponent per stage over the scaling series (face count as n).
fn exponents(results: &[Value], names: &[String]) -> Map<String, Value> {
    names
        .iter()
        .map(|name| {
            let points: Vec<(f64, f64)> = results
                .iter()
                .filter_map(|r| Some((r["faces"].as_f64()?, r["median_ms"][name].as_f64()?)))
                .collect();
            (name.clone(), json!(fitted_exponent(&points)))
        })
        .collect()
}

fn print_exponents(exponents: &Map<String, Value>, names: &[String]) {
    let values: String = names.iter().map(|n| cell(exponents[n].as_f64(), 8, 2)).collect();
    eprintln!("{:<44}{values}", "fitted exponent e (t ~ F^e)");
}

fn default_meshes() -> Vec<MeshSpec> {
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
    if names.is_empty() {
        eprintln!("note: no meshes given and {dir} has none");
    }
    names.sort();
    names.into_iter().map(|path| MeshSpec { path, subdivide: 1, retessellate: true }).collect()
}

fn parse_args() -> Result<Settings, Error> {
    let mut settings = Settings { runs: 5, warmup: 1, scaling_runs: 3, scaling_warmup: 1, meshes: Vec::new(), scaling: Vec::new(), one: false, session: false };
    let mut scaling = false;
    let mut scaling_mesh = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes/fandisk.off").to_string();
    let mut levels = vec![1, 2, 3, 5];
    let mut subdivide = 1;
    let mut retessellate = true;
    let mut args = std::env::args().skip(1);
    let count = |name: &str, text: Option<String>| -> Result<usize, Error> {
        text.ok_or_else(|| Error::invalid_option(name, "expects a value"))?
            .parse()
            .map_err(|_| Error::invalid_option(name, "expects a count"))
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--runs" => settings.runs = count("--runs", args.next())?.max(1),
            "--warmup" => settings.warmup = count("--warmup", args.next())?,
            "--scaling-runs" => settings.scaling_runs = count("--scaling-runs", args.next())?.max(1),
            "--scaling-warmup" => settings.scaling_warmup = count("--scaling-warmup", args.next())?,
            "--subdivide" => subdivide = count("--subdivide", args.next())?.max(1),
            "--scaling" => scaling = true,
            "--scaling-mesh" => {
                scaling = true;
                scaling_mesh = args.next().ok_or_else(|| Error::invalid_option("--scaling-mesh", "expects a path"))?;
            }
            "--scaling-levels" => {
                scaling = true;
                let text = args.next().ok_or_else(|| Error::invalid_option("--scaling-levels", "expects k,k,…"))?;
                levels = text
                    .split(',')
                    .map(|k| count("--scaling-levels", Some(k.to_string())))
                    .collect::<Result<_, _>>()?;
            }
            "--one" => {
                settings.one = true;
                let path = args.next().ok_or_else(|| Error::invalid_option("--one", "expects a mesh path"))?;
                settings.meshes.push(MeshSpec { path, subdivide: 1, retessellate: true });
            }
            "--keep-triangulation" => retessellate = false,
            "--session" => settings.session = true,
            flag if flag.starts_with("--") => return Err(Error::invalid_option(flag, "unknown option")),
            _ => settings.meshes.push(MeshSpec { path: arg, subdivide: 1, retessellate: true }),
        }
    }
    if settings.one && settings.meshes.len() != 1 {
        return Err(Error::invalid_option("--one", "takes exactly one mesh"));
    }
    if settings.session && settings.meshes.is_empty() {
        let fandisk = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/meshes/fandisk.off").to_string();
        settings.meshes.push(MeshSpec { path: fandisk, subdivide: 1, retessellate: true });
    }
    if settings.meshes.is_empty() && !scaling {
        settings.meshes = default_meshes();
    }
    for spec in &mut settings.meshes {
        spec.subdivide = subdivide;
        spec.retessellate = retessellate;
    }
    if scaling {
        settings.scaling = levels.into_iter().map(|k| MeshSpec { path: scaling_mesh.clone(), subdivide: k.max(1), retessellate }).collect();
    }
    Ok(settings)
}

fn main() {
    let settings = parse_args().unwrap_or_else(|e| {
        eprintln!("error [{}]: {e}", e.code());
        std::process::exit(e.exit_code());
    });
    if settings.one {
        println!("{}", measure(&settings.meshes[0], settings.runs, settings.warmup));
        return;
    }
    if settings.session {
        match measure_session(&settings.meshes[0], settings.runs, settings.warmup) {
            Ok(out) => println!("{out}"),
            Err(e) => {
                eprintln!("error [{}]: {e}", e.code());
                std::process::exit(e.exit_code());
            }
        }
        return;
    }
    let names = stage_names();
    eprintln!("{} runs after {} warm-up per mesh; median ms per stage (param = cut + layout + poisson + quant + rest)", settings.runs, settings.warmup);
    if !settings.meshes.is_empty() {
        print_header(&names);
    }
    let results: Vec<Value> = settings
        .meshes
        .iter()
        .map(|spec| {
            let r = measure_isolated(spec, settings.runs, settings.warmup);
            print_rows(std::slice::from_ref(&r), &names);
            r
        })
        .collect();
    let mut out = json!({ "runs": settings.runs, "warmup": settings.warmup, "stages": names, "results": results });
    if !settings.scaling.is_empty() {
        eprintln!("\nscaling series ({} runs after {} warm-up):", settings.scaling_runs, settings.scaling_warmup);
        print_header(&names);
        let series: Vec<Value> = settings
            .scaling
            .iter()
            .map(|spec| {
                let r = measure_isolated(spec, settings.scaling_runs, settings.scaling_warmup);
                print_rows(std::slice::from_ref(&r), &names);
                r
            })
            .collect();
        let fitted = exponents(&series, &names);
        print_exponents(&fitted, &names);
        out["scaling"] = json!({ "runs": settings.scaling_runs, "results": series, "exponents": fitted });
    }
    println!("{out}");
}
