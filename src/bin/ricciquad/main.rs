//! `ricciquad`: the command line over the same core as the JavaScript API.
//!
//! Every subcommand prints one JSON object on stdout. Errors print one line
//! on stderr and exit with 2 (bad input or options), 3 (a numerical stage did
//! not converge) or 4 (an internal error).

mod args;
mod input;

use args::Args;
use ricciquad::Error;

const USAGE: &str = "usage: ricciquad <command> MESH [options]

commands:
  info MESH [--feature-angle DEG] [--features FILE [--replace-features]] [--min-curve-edges K] [--format F] [--repair]
      counts, topology and features of a mesh, as JSON

formats: obj, off, stl, ply (by --format, else the file extension, else the content)";

fn info(raw: &[String]) -> Result<serde_json::Value, Error> {
    let args = Args::parse(raw, input::INPUT_SWITCHES)?;
    args.reject_unknown(input::INPUT_OPTIONS)?;
    let input = input::load(&args)?;
    let mut json = serde_json::to_value(ricciquad::summary::mesh_info(&input.mesh, &input.features)).expect("plain record");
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
        "help" | "--help" | "-h" => {
            println!("{USAGE}");
            return;
        }
        other => Err(Error::invalid_option("command", format!("unknown command {other:?}; try `ricciquad help`"))),
    };
    match result {
        Ok(json) => println!("{json}"),
        Err(error) => {
            eprintln!("error [{}]: {}", error.code(), error.to_string().replace('\n', " "));
            std::process::exit(error.exit_code());
        }
    }
}
