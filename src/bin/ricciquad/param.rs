//! `ricciquad param`: cross field → Ricci flow → cut, immersion and the
//! seamless integer-grid parameterization (paper §3.3–§3.4), as JSON; with
//! `--stages DIR`, the cut, the immersion and the textured input as OBJ files.

use crate::args::Args;
use crate::input;
use crate::stages::write_param_stages;
use ricciquad::field::{compute_cross_field, FieldOptions};
use ricciquad::clock::Stopwatch;
use ricciquad::param::{parameterize, ParamOptions};
use ricciquad::ricci::{ricci_flow, CurvatureTargets, RicciOptions};
use ricciquad::Error;

/// Options of `param` on top of the input options.
const PARAM_OPTIONS: &[&str] = &["faces", "edge-length", "stages", "curvature-alignment", "no-quantize"];

/// Runs the pipeline up to the parameterization and reports its checks.
pub fn run(raw: &[String]) -> Result<serde_json::Value, Error> {
    let switches: Vec<&str> = input::INPUT_SWITCHES.iter().copied().chain(["no-quantize"]).collect();
    let args = Args::parse(raw, &switches)?;
    let known: Vec<&str> = input::INPUT_OPTIONS.iter().chain(PARAM_OPTIONS).copied().collect();
    args.reject_unknown(&known)?;
    let input = input::load(&args)?;
    let mut field_options = FieldOptions::default();
    if let Some(weight) = args.value::<f64>("curvature-alignment")? {
        field_options = field_options.with_curvature_alignment(weight);
    }
    let mut options = ParamOptions::default().with_compare_cg(true).with_quantize(!args.flag("no-quantize"));
    if let Some(n) = args.value::<usize>("faces")? {
        options = options.with_target_faces(n);
    }
    if let Some(l) = args.value::<f64>("edge-length")? {
        options = options.with_edge_length(l);
    }
    let watch = Stopwatch::start();
    let field = compute_cross_field(&input.mesh, &input.features, &field_options)?;
    let field_ms = watch.elapsed_ms();
    let targets = CurvatureTargets::from_quarter_indices(input.mesh.connectivity(), &field.vertex_index);
    let metric = ricci_flow(&input.mesh, &targets, &RicciOptions::default())?;
    let ricci_ms = watch.elapsed_ms() - field_ms;
    let p = parameterize(&input.mesh, &input.features, &field, &metric, &options)?;
    let param_ms = p.diagnostics.timings.total_ms;
    if let Some(dir) = args.text("stages") {
        write_param_stages(dir, &input.mesh, &p)?;
    }
    let c = &p.diagnostics.checks;
    let cg = p.diagnostics.cg.as_ref();
    Ok(serde_json::json!({
        "cut_edges": p.cut.edges().count(),
        "cut_length": p.diagnostics.cut_length,
        "disk": true,
        "cones": p.cones.len(),
        "seam_error": c.seam_error,
        "integer_error": c.integer_error,
        "feature_error": c.feature_error,
        "flipped_triangles": c.flipped_triangles,
        "winding_errors": c.winding_errors,
        "flipped_continuous": p.diagnostics.flipped_continuous,
        "flipped_rounded": p.diagnostics.flipped_rounded,
        "angle_distortion_mean": c.angle_distortion_mean,
        "area_distortion_mean": c.area_distortion_mean,
        "cg_iterations_ricci_start": cg.map(|t| t.ricci_start.iterations),
        "cg_iterations_zero_start": cg.map(|t| t.zero_start.iterations),
        "cg_initial_residual_ricci_start": cg.map(|t| t.ricci_start.residuals[0]),
        "cg_initial_residual_zero_start": cg.map(|t| t.zero_start.residuals[0]),
        "cg_ms_ricci_start": cg.and_then(|t| t.ricci_start.times_ms.last().copied()),
        "cg_ms_zero_start": cg.and_then(|t| t.zero_start.times_ms.last().copied()),
        "cg_ricci_start_error": cg.map(|t| t.ricci_start_error),
        "cg_milestones": cg.map(|t| &t.milestones),
        "scale": p.diagnostics.scale,
        "timings": p.diagnostics.timings,
        "field_ms": field_ms,
        "ricci_ms": ricci_ms,
        "ms": param_ms,
    }))
}
