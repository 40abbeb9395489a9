//! `ricciquad`: the command line over the same core as the JavaScript API.
//!
//! Every subcommand prints one JSON object on stdout. Errors print one line
//! on stderr and exit with 2 (bad input or options), 3 (a numerical stage did
//! not converge) or 4 (an internal error).

mod args;
mod field;
mod input;
mod param;
mod remesh;
mod ricci;
mod stages;

use args::Args;
use ricciquad::Error;

const USAGE: &str = "usage: ricciquad <command> MESH [options]

commands:
  info MESH [--feature-angle DEG] [--features FILE [--replace-features]] [--min-curve-edges K] [--format F] [--repair]
       [--weld-tolerance F (default 1e-9 of the diagonal; 0: exact)] [--max-faces N (default 5000000)] [--max-vertices N (default 15000000)]
      counts, topology and features of a mesh, as JSON
  field MESH [--curvature-alignment W] [--strokes FILE] [input options as for info]
      the feature-aligned cross field: singularities with their indices, counts, energy, time;
      --strokes FILE: orientation strokes the field follows, one polyline per line as x y z x y z … (# comments)
  ricci MESH [input options] [--curvature-alignment W] [--strokes FILE] [--cones field|farthest | --no-cones] [--no-flips] [--tolerance T]
           [--max-iterations N] [--gauge zero-mean|unit-area|pin:V]
      flat metric with cones by dynamic Ricci flow (exit code 3 if it does not converge), as JSON
  param MESH [input options] [--faces N | --edge-length L] [--curvature-alignment W] [--no-quantize] [--stages DIR]
      cut, immersion and seamless integer-grid parameterization: checks, distortion, CG from Ricci vs zero, as JSON;
      --stages DIR writes cut.obj, layout.obj and param.obj (uv per corner)

  remesh MESH -o OUT.obj [--faces N | --edge-length L] [--report REPORT.json] [--stages DIR]
           [--curvature-alignment W] [--strokes FILE] [--min-component-faces K] [--small-components drop|copy] [--refine-hausdorff F]
           [--grid-deviation F] [--retry-curvature-alignment W] [--no-retry-densities] [--keep-triangulation] [--no-validate]
           [input options]
      the whole method: an all-quad mesh following the features; prints the report as JSON;
      --keep-triangulation skips stage 0 (the feature-preserving re-tessellation) and runs on the input's own triangles

formats: obj, off, stl, ply (by --format, else the file extension, else the content)";

fn info(raw: &[String]) -> Result<serde_json::Value, Error> {
    let args = Args::parse(raw, input::INPUT_SWITCHES)?;
    args.reject_unknown(input::INPUT_OPTIONS)?;
    let input = input::load(&args)?;
    let info = ricciquad::summary::mesh_info(&input.mesh, &input.features).with_weld(input.weld);
    let mut json = serde_json::to_value(info).expect("plain record");
    if let Some(report) = input.repair {
        json["repair"] = serde_json::to_value(report).expect("plain record");
    }
    Ok(json)
}

fn main() {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = argv.first() else {
        eprintln!("{USAGE}");
        std::process::exit(2);
    };
    let rest = &argv[1..];
    let result = match command.as_str() {
        "info" => info(rest),
        "field" => field::run(rest),
        "ricci" => ricci::run(rest),
        "param" => param::run(rest),
        "remesh" => remesh::run(rest),
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            return;
        }
        other => Err(Error::invalid_option("command", format!("unknown command {other:?}; try `ricciquad help`"))),
    };
    match result {
        // A closed pipe (`ricciquad info m.obj | head -c 10`) is the reader's choice, not an error.
        Ok(json) => {
            use std::io::Write;
            let _ = writeln!(std::io::stdout().lock(), "{json}");
        }
        Err(error) => {
            eprintln!("error [{}]: {}", error.code(), error.to_string().replace('\n', " "));
            std::process::exit(error.exit_code());
        }
    }
}
