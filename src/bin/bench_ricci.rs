//! Benchmark of the dynamic Ricci flow stage (paper §3.2, Table 1 "Ricci
//! flow" column) on the shared meshes, native or wasm32-wasip1.
//!
//! For each mesh: the stand-in cones of `farthest_quarter_cones` (Σ q = 4χ,
//! each ±π/2), then the median wall time over `--runs` runs of `ricci_flow`
//! (targets and loading excluded), with iterations, final residual, flips
//! and the u range of the last run. Prints a Markdown table, then one JSON
//! line per mesh.
//!
//! Usage: `bench_ricci [--runs N] [--dir DIR] [MESH ...]` (default: every
//! mesh file in `../shared/meshes`, relative to the working directory).

use ricciquad::ricci::{farthest_quarter_cones, ricci_flow, CurvatureTargets, RicciOptions};
use std::time::Instant;

fn main() {
    let mut runs = 3usize;
    let mut dir = String::from("../shared/meshes");
    let mut names: Vec<String> = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--runs" => runs = args.next().and_then(|v| v.parse().ok()).unwrap_or(runs).max(1),
            "--dir" => dir = args.next().unwrap_or(dir),
            other if other.starts_with("--") => {
                eprintln!("unknown argument {other}; usage: bench_ricci [--runs N] [--dir DIR] [MESH ...]");
                std::process::exit(2);
            }
            name => names.push(name.to_string()),
        }
    }
    if names.is_empty() {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            eprintln!("cannot list {dir}");
            std::process::exit(2);
        };
        names = entries
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| [".obj", ".off", ".stl", ".ply"].iter().any(|x| n.ends_with(x)))
            .collect();
        names.sort();
    }

    println!("| mesh | V | F | iterations | residual | flips (initial+flow) | u range | area ratio e^2Δu | median ms |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut lines = Vec::new();
    for name in &names {
        let path = if name.contains('/') { name.clone() } else { format!("{dir}/{name}") };
        let mesh = match std::fs::read(&path).map_err(|e| e.to_string()).and_then(|bytes| {
            ricciquad::input::load_mesh(&bytes, ricciquad::io::Format::from_path(&path)).map_err(|e| e.to_string())
        }) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{name}: {e}");
                continue;
            }
        };
        let lengths = mesh.edge_lengths();
        let targets = CurvatureTargets::from_quarter_indices(&mesh, &farthest_quarter_cones(&mesh, &lengths));
        let mut times = Vec::with_capacity(runs);
        let mut last = None;
        for _ in 0..runs {
            let start = Instant::now();
            let result = ricci_flow(&mesh, &targets, &RicciOptions::DEFAULT);
            times.push(start.elapsed().as_secs_f64() * 1e3);
            last = Some(result);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        match last.expect("runs ≥ 1") {
            Ok(metric) => {
                let d = &metric.diagnostics;
                let residual = *d.residuals.last().expect("initial residual");
                println!(
                    "| {name} | {} | {} | {} | {residual:.1e} | {} ({}+{}) | [{:.2}, {:.2}] | {:.1e} | {median:.0} |",
                    mesh.vertex_count(),
                    mesh.face_count(),
                    d.iterations,
                    d.flips,
                    d.initial_flips,
                    d.flow_flips,
                    d.u_min,
                    d.u_max,
                    d.area_scale_ratio
                );
                lines.push(serde_json::json!({
                    "mesh": name, "vertices": mesh.vertex_count(), "faces": mesh.face_count(),
                    "iterations": d.iterations, "residual": residual, "flips": d.flips,
                    "u_min": d.u_min, "u_max": d.u_max, "median_ms": median, "runs": runs,
                    "symbolic_analyses": d.symbolic_analyses,
                }));
            }
            Err(e) => println!("| {name} | {} | {} | failed: {e} | | | | | {median:.0} |", mesh.vertex_count(), mesh.face_count()),
        }
    }
    for line in lines {
        println!("{line}");
    }
}
