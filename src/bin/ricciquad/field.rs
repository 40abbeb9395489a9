//! `ricciquad field`: the cross field's singularities (paper §2.3, §3.2) as JSON.

use crate::args::Args;
use crate::input;
use ricciquad::field::{check_strokes, compute_cross_field, parse_strokes, FieldOptions};
use ricciquad::Error;
use std::time::Instant;

/// Options of the cross field on top of the input options; shared by every
/// subcommand that computes a field (`field`, `ricci`, `remesh`).
pub const FIELD_OPTIONS: &[&str] = &["curvature-alignment", "strokes"];

/// The [`FieldOptions`] given by [`FIELD_OPTIONS`] in `args`; `--strokes
/// FILE` is read and parsed here ([`parse_strokes`]), checked against the
/// mesh by the caller ([`check_strokes`]).
pub fn field_options(args: &Args) -> Result<FieldOptions, Error> {
    let mut options = FieldOptions::default();
    if let Some(weight) = args.value::<f64>("curvature-alignment")? {
        options = options.with_curvature_alignment(weight);
    }
    if let Some(file) = args.text("strokes") {
        let text = std::fs::read_to_string(file)
            .map_err(|e| Error::invalid_option("--strokes", format!("cannot read {file}: {e}")))?;
        options = options.with_strokes(parse_strokes(&text)?);
    }
    Ok(options)
}

/// Loads the mesh, detects features, computes the cross field and returns its
/// summary plus `ms`, the time of the field computation alone (milliseconds).
pub fn run(raw: &[String]) -> Result<serde_json::Value, Error> {
    let args = Args::parse(raw, input::INPUT_SWITCHES)?;
    let known: Vec<&str> = input::INPUT_OPTIONS.iter().chain(FIELD_OPTIONS).copied().collect();
    args.reject_unknown(&known)?;
    let input = input::load(&args)?;
    let options = field_options(&args)?;
    check_strokes(&input.mesh, &options.strokes)?;
    let start = Instant::now();
    let field = compute_cross_field(&input.mesh, &input.features, &options)?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    let mut json = serde_json::to_value(field.summary()).expect("plain record");
    json["ms"] = serde_json::Value::from(ms);
    if let Some(report) = input.repair {
        json["repair"] = serde_json::to_value(report).expect("plain record");
    }
    Ok(json)
}
