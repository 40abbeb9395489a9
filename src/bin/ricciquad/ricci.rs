//! `ricciquad ricci MESH`: the dynamic Ricci flow stage on its own, printing
//! convergence diagnostics as JSON (paper §3.2; Fig. 9 plots `residuals`).
//!
//! Cone sources: `--cones field` (the default) takes the cross field's
//! singularities, K̄_v = q_v·π/2 (paper §3.2), with the field options of
//! `ricciquad field`; `--cones farthest` puts 4|χ| cones of ±π/2 farthest
//! apart (a stand-in with the shape of a field's output); `--no-cones` uses
//! the least curvature concentration Gauss–Bonnet allows (paper Fig. 1
//! comparison).

use crate::args::Args;
use crate::field::{field_options, FIELD_OPTIONS};
use crate::input;
use ricciquad::clock::Stopwatch;
use ricciquad::field::{check_strokes, compute_cross_field};
use ricciquad::mesh::VertexId;
use ricciquad::ricci::{farthest_quarter_cones, ricci_flow, CurvatureTargets, Gauge, RicciOptions};
use ricciquad::Error;
use serde_json::json;

/// Options of this subcommand besides the input ones.
const OPTIONS: &[&str] = &["no-cones", "cones", "no-flips", "tolerance", "max-iterations", "gauge"];
/// Its switches.
const SWITCHES: &[&str] = &["no-cones", "no-flips"];

fn parse_gauge(text: &str) -> Result<Gauge, Error> {
    match text {
        "zero-mean" => Ok(Gauge::ZeroMean),
        "unit-area" => Ok(Gauge::UnitArea),
        _ => text
            .strip_prefix("pin:")
            .and_then(|v| v.parse::<u32>().ok())
            .map(|v| Gauge::Pin(VertexId(v)))
            .ok_or_else(|| Error::invalid_option("--gauge", format!("expected zero-mean, unit-area or pin:V, got {text:?}"))),
    }
}

/// Runs the subcommand on the raw arguments after `ricci`.
pub fn run(raw: &[String]) -> Result<serde_json::Value, Error> {
    let switches: Vec<&str> = input::INPUT_SWITCHES.iter().chain(SWITCHES).copied().collect();
    let args = Args::parse(raw, &switches)?;
    let known: Vec<&str> = input::INPUT_OPTIONS.iter().chain(FIELD_OPTIONS).chain(OPTIONS).copied().collect();
    args.reject_unknown(&known)?;
    let input = input::load(&args)?;
    let mesh = &input.mesh;

    let mut options = RicciOptions::DEFAULT.with_flips(!args.flag("no-flips"));
    if let Some(t) = args.value::<f64>("tolerance")? {
        options = options.with_tolerance(t);
    }
    if let Some(n) = args.value::<usize>("max-iterations")? {
        options = options.with_max_iterations(n);
    }
    if let Some(g) = args.text("gauge") {
        options = options.with_gauge(parse_gauge(g)?);
    }

    let field_options = field_options(&args)?;
    let lengths = mesh.edge_lengths();
    let mut field_ms = None;
    let (source, targets) = match (args.flag("no-cones"), args.text("cones")) {
        (true, Some(_)) => return Err(Error::invalid_option("--no-cones", "cannot be combined with --cones")),
        (true, None) => ("none", CurvatureTargets::no_cones(mesh, &lengths)),
        (false, None | Some("field")) => {
            check_strokes(mesh, &field_options.strokes)?;
            let clock = Stopwatch::start();
            let field = compute_cross_field(mesh, &input.features, &field_options)?;
            field_ms = Some(clock.elapsed_ms());
            ("field", CurvatureTargets::from_quarter_indices(mesh, &field.vertex_index))
        }
        (false, Some("farthest")) => {
            ("farthest", CurvatureTargets::from_quarter_indices(mesh, &farthest_quarter_cones(mesh, &lengths)))
        }
        (false, Some(other)) => {
            return Err(Error::invalid_option("--cones", format!("unknown cone source {other:?} (expected field or farthest)")))
        }
    };
    let cones = targets.target.as_slice().iter().filter(|k| **k != 0.0).count();

    let metric = ricci_flow(mesh, &targets, &options)?;
    metric.validate(options.tolerance)?;
    let d = &metric.diagnostics;
    Ok(json!({
        "converged": true,
        "iterations": d.iterations,
        "max_curvature_error": metric.max_curvature_error(),
        "flips": d.flips,
        "gauss_bonnet_error": d.gauss_bonnet_error,
        "u_min": d.u_min,
        "u_max": d.u_max,
        "residuals": d.residuals,
        "ms": d.ms,
        "times_ms": d.times_ms,
        "initial_flips": d.initial_flips,
        "flow_flips": d.flow_flips,
        "area_scale_ratio": d.area_scale_ratio,
        "symbolic_analyses": d.symbolic_analyses,
        "factorizations": d.factorizations,
        "cg_iterations": d.cg_iterations,
        "line_search_halvings": d.line_search_halvings,
        "cones": cones,
        "cone_source": source,
        "field_ms": field_ms,
    }))
}
