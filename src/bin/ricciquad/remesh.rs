//! `ricciquad remesh MESH -o OUT.obj`: the whole method (every stage, every
//! component), writing the quad mesh, and optionally the report and every
//! stage's artefacts. Prints the report as JSON.

use crate::args::Args;
use crate::field;
use crate::input;
use crate::stages::write_stages;
use ricciquad::pipeline::{fraction_or_off, remesh, retry_weight, RemeshOptions, SmallComponents};
use ricciquad::Error;

/// Options of `remesh` on top of the input options.
const REMESH_OPTIONS: &[&str] = &[
    "output",
    "faces",
    "edge-length",
    "report",
    "stages",
    "min-component-faces",
    "refine-hausdorff",
    "grid-deviation",
    "retry-curvature-alignment",
    "no-retry-densities",
    "keep-triangulation",
    "retessellate",
    "small-components",
    "no-validate",
];

/// Runs the subcommand on the raw arguments after `remesh`.
pub fn run(raw: &[String]) -> Result<serde_json::Value, Error> {
    let switches: Vec<&str> = input::INPUT_SWITCHES.iter().copied().chain(["no-validate", "no-retry-densities", "keep-triangulation", "retessellate"]).collect();
    let args = Args::parse(raw, &switches)?;
    let known: Vec<&str> = input::INPUT_OPTIONS.iter().chain(REMESH_OPTIONS).chain(field::FIELD_OPTIONS).copied().collect();
    args.reject_unknown(&known)?;
    let output = args.text("output").ok_or_else(|| Error::invalid_option("-o", "the output file is required"))?;
    let input = input::load(&args)?;

    let mut options = RemeshOptions::default();
    options.features = input.feature_options.clone();
    options.field = field::field_options(&args)?;
    // Without --faces the pipeline sizes the grid from the geometry (at
    // least a quad per input vertex; RemeshOptions::grid_deviation).
    if let Some(faces) = args.value::<usize>("faces")? {
        options.param = options.param.with_target_faces(faces);
    }
    if let Some(length) = args.value::<f64>("edge-length")? {
        options.param = options.param.with_edge_length(length);
    }
    if let Some(k) = args.value::<usize>("min-component-faces")? {
        options.min_component_faces = k;
    }
    options.small_components = match args.text("small-components") {
        None | Some("drop") => SmallComponents::Drop,
        Some("copy") => SmallComponents::Copy,
        Some(other) => return Err(Error::invalid_option("--small-components", format!("expected drop or copy, got {other:?}"))),
    };
    options.validate_output = !args.flag("no-validate");
    options.retry_densities = !args.flag("no-retry-densities");
    // Stage 0 is the default; `--retessellate` (its switch when it was
    // opt-in) is still accepted so that older scripts run unchanged.
    if args.flag("keep-triangulation") && args.flag("retessellate") {
        return Err(Error::invalid_option("--keep-triangulation", "contradicts --retessellate"));
    }
    options.retessellate = !args.flag("keep-triangulation");
    if let Some(limit) = args.value::<f64>("refine-hausdorff")? {
        options.refine_hausdorff = fraction_or_off(limit).map_err(|message| Error::invalid_option("--refine-hausdorff", message))?;
    }
    if let Some(deviation) = args.value::<f64>("grid-deviation")? {
        options.grid_deviation = fraction_or_off(deviation).map_err(|message| Error::invalid_option("--grid-deviation", message))?;
    }
    if let Some(weight) = args.value::<f64>("retry-curvature-alignment")? {
        options.retry_curvature_alignment =
            retry_weight(weight).map_err(|message| Error::invalid_option("--retry-curvature-alignment", message))?;
    }

    let mut result = remesh(&input.mesh, &options, &mut |_| {})?;
    result.report.input.weld = Some(input.weld);
    result.report.repair = input.repair;
    std::fs::write(output, result.quad_mesh.to_obj())
        .map_err(|e| Error::invalid_option("-o", format!("cannot write {output}: {e}")))?;
    let json = serde_json::to_value(&result.report).expect("plain record");
    if let Some(path) = args.text("report") {
        let text = serde_json::to_string_pretty(&json).expect("plain record");
        std::fs::write(path, text).map_err(|e| Error::invalid_option("--report", format!("cannot write {path}: {e}")))?;
    }
    if let Some(dir) = args.text("stages") {
        for (index, component) in result.stages.iter().enumerate() {
            let sub = if result.stages.len() == 1 { dir.to_string() } else { format!("{dir}/component-{index}") };
            write_stages(&sub, component)?;
        }
    }
    Ok(json)
}
