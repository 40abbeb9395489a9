//! `remesh`, `crossField` and `ricciFlow`: the whole method (or its first
//! stages) from JS, with every stage's artefacts as typed arrays
//! ([`artefacts`](super::artefacts) lists them with their strides).

use super::artefacts::Artefacts;
use super::errors::{install_panic_hook, to_js_error};
use super::options::RemeshJsOptions;
use super::{json_to_js, load};
use crate::field::{check_strokes, compute_cross_field, FieldOptions};
use crate::pipeline::{remesh, Progress, RemeshOptions, RemeshResult};
use crate::repair::{RepairReport, WeldReport};
use crate::quad::QuadMesh;
use crate::ricci::{ricci_flow, CurvatureTargets, RicciOptions};
use js_sys::{Function, Object, Reflect};
use wasm_bindgen::prelude::*;

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Options of `remesh`: the mesh options plus the camelCase of the CLI's `remesh` flags. Unknown keys are an error. */
export interface RemeshOptions extends MeshOptions {
  /** Target number of quads (CLI `--faces N`). Default: the input's vertex count. Integer ≥ 1. */
  faces?: number;
  /** Target quad edge length in model units (CLI `--edge-length L`); overrides `faces`. > 0. */
  edgeLength?: number;
  /** Weight of principal-curvature alignment of the cross field (CLI `--curvature-alignment W`). Default 0, ≥ 0. */
  curvatureAlignment?: number;
  /** Orientation strokes the cross field follows: polylines near the surface, each flat x y z per point, at least 2 points (CLI `--strokes FILE`). A point farther than 5% of the bounding-box diagonal from the surface throws `code: "stroke_off_surface"`. Default none. */
  strokes?: (Float64Array | number[])[];
  /** Components with fewer faces are not remeshed (CLI `--min-component-faces K`). Default 20. */
  minComponentFaces?: number;
  /** What happens to those: left out, or copied as triangles (CLI `--small-components`). Default "drop". */
  smallComponents?: "drop" | "copy";
  /** Refine the grid where the quads miss the input by more than this fraction of the bounding-box diagonal, rerunning the parameterization and extraction up to 3 times (CLI `--refine-hausdorff F`; result in `report.components[i].refinement`). Default 0.008; 0 never refines. */
  refineHausdorff?: number;
  /** Size the grid up front so that a quad edge sags at most this fraction of the bounding-box diagonal over curved parts, with two quads across the strip between close feature curves; without `faces`, a component gets the quads this asks for (CLI `--grid-deviation F`; result in `report.components[i].grid`). Default 0.0025; 0 a uniform grid. */
  gridDeviation?: number;
  /** When a component's quads still miss a quality bound after refinement, run the method once more from the cross field on with the field aligned to principal curvature at this weight, and keep the result that misses fewer bounds (CLI `--retry-curvature-alignment W`; result in `report.components[i].curvature_retry`). Default 0.1; 0 never retries. */
  retryCurvatureAlignment?: number;
  /** When a component's quads still miss a quality bound after the curvature retry, rerun the parameterization and extraction at 1.04, 1.08, 1.12, 1.16, 0.96 and 0.92 times the quad count until one meets every bound, and keep the result that misses fewer bounds (CLI: `--no-retry-densities` turns it off; result in `report.components[i].density_retry`). Default true. */
  retryDensities?: boolean;
  /** Re-tessellate every component first (stage 0): isotropic triangles of about the quad edge length with the feature curves and boundaries kept, so that raw exports give the later stages good triangles (result in `report.components[i].retessellation`). `false` runs on the input's own triangles (CLI `--keep-triangulation`). Default true. */
  retessellate?: boolean;
  /** Check the output (all quads, manifold, genus, no T-junctions) and throw `code: "internal"` if it fails (CLI: `--no-validate` turns it off). Default true. */
  validate?: boolean;
  /** Also run the conjugate-gradient comparison of paper Fig. 9 (Ricci start vs zero start): fills `cgRicciStart`/`cgZeroStart`. Default false. */
  compareCg?: boolean;
}

/** One progress event: `stage` of `component` (0-based, of `components`) has just finished. */
export interface RemeshProgress {
  /** "features" | "cross_field" | "ricci" | "param" | "extraction" | "report". */
  stage: string;
  component: number;
  components: number;
  /** Share of the whole run done, in [0, 1]. */
  fraction: number;
  /** Milliseconds since the run started. */
  elapsedMs: number;
  /** On the "ricci" event: the Newton residual reached. */
  residual?: number;
}
"#;

/// Runs the whole method (features → cross field → Ricci flow → cut and
/// layout → parameterization → quad extraction → quality report) on a mesh
/// file. `onProgress` is called synchronously after every stage of every
/// component.
///
/// # Errors
/// Throws an `Error` with `code`: as `meshInfo` for the input and options,
/// the stage's code when a stage fails, `"internal"` when the output fails
/// validation. An exception thrown by `onProgress` is rethrown after the run.
#[wasm_bindgen(js_name = remesh)]
pub fn remesh_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "RemeshOptions")] options: JsValue,
    #[wasm_bindgen(js_name = onProgress, unchecked_param_type = "(p: RemeshProgress) => void")] on_progress: JsValue,
) -> Result<RemeshOutput, JsValue> {
    install_panic_hook();
    let js_options = RemeshJsOptions::from_js(&options).map_err(to_js_error)?;
    let callback = progress_callback(&on_progress)?;
    let loaded = load(&input, &js_options.mesh).map_err(to_js_error)?;
    let options = pipeline_options(&js_options);
    let (weld, repair) = (loaded.weld.clone(), loaded.repair.clone());
    run_with_progress(callback.as_ref(), weld, repair, |progress| remesh(&loaded.mesh, &options, progress))
}

/// Runs `run` with a progress observer that calls `callback` (the first
/// exception it throws is rethrown after the run), then wraps its result
/// with the load's `weld` and `repair` reports: the path of `remesh` and of
/// a session's `remesh`.
pub(super) fn run_with_progress(
    callback: Option<&Function>,
    weld: WeldReport,
    repair: Option<RepairReport>,
    run: impl FnOnce(&mut dyn FnMut(&Progress)) -> Result<RemeshResult, crate::Error>,
) -> Result<RemeshOutput, JsValue> {
    let mut thrown: Option<JsValue> = None;
    let mut report_progress = |p: &Progress| {
        if let (Some(f), None) = (callback, &thrown) {
            if let Err(e) = f.call1(&JsValue::UNDEFINED, &progress_to_js(p)) {
                thrown = Some(e);
            }
        }
    };
    let mut result = run(&mut report_progress).map_err(to_js_error)?;
    if let Some(e) = thrown {
        return Err(e);
    }
    result.report.input.weld = Some(weld);
    result.report.repair = repair;
    let report = serde_json::to_value(&result.report).map_err(|e| to_js_error(internal(e)))?;
    let artefacts = Artefacts::of_remesh(&result.stages, &result.quad_mesh);
    Ok(RemeshOutput { quad_mesh: result.quad_mesh, report, artefacts })
}

/// The CLI's `remesh` defaults with the JS options applied.
pub(super) fn pipeline_options(js: &RemeshJsOptions) -> RemeshOptions {
    let mut options = RemeshOptions::default();
    options.features = js.mesh.features.clone();
    if let Some(weight) = js.curvature_alignment {
        options.field = options.field.with_curvature_alignment(weight);
    }
    if let Some(strokes) = &js.strokes {
        options.field = options.field.with_strokes(strokes.clone());
    }
    // As the CLI: without `faces` the pipeline sizes the grid from the geometry.
    if let Some(faces) = js.faces {
        options.param = options.param.with_target_faces(faces.max(1));
    }
    if let Some(length) = js.edge_length {
        options.param = options.param.with_edge_length(length);
    }
    options.param = options.param.with_compare_cg(js.compare_cg);
    if let Some(k) = js.min_component_faces {
        options.min_component_faces = k;
    }
    if let Some(action) = js.small_components {
        options.small_components = action;
    }
    if let Some(limit) = js.refine_hausdorff {
        options.refine_hausdorff = limit;
    }
    if let Some(deviation) = js.grid_deviation {
        options.grid_deviation = deviation;
    }
    if let Some(weight) = js.retry_curvature_alignment {
        options.retry_curvature_alignment = weight;
    }
    if let Some(retess) = js.retessellate {
        options.retessellate = retess;
    }
    if let Some(retry) = js.retry_densities {
        options.retry_densities = retry;
    }
    options.validate_output = js.validate.unwrap_or(true);
    options
}

/// Stages 1–2 only: features and the 4-RoSy cross field (paper §2.3, §3.2),
/// with the glyph arrays and the field's summary (`summary`, the JSON of
/// `ricciquad field`). Takes the mesh options plus `curvatureAlignment` and `strokes`.
///
/// # Errors
/// As `remesh`.
#[wasm_bindgen(js_name = crossField)]
pub fn cross_field_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshOptions & { curvatureAlignment?: number; strokes?: (Float64Array | number[])[] }")] options: JsValue,
) -> Result<StageOutput, JsValue> {
    install_panic_hook();
    let (loaded, field_options) = load_with_field_options(&input, &options)?;
    let field = compute_cross_field(&loaded.mesh, &loaded.features, &field_options).map_err(to_js_error)?;
    let summary = serde_json::to_value(field.summary()).map_err(|e| to_js_error(internal(e)))?;
    let artefacts = Artefacts::of_field(&loaded.mesh, &loaded.features, &field);
    Ok(StageOutput { summary, artefacts })
}

/// Stages 1–3: the cross field, then dynamic Ricci flow to its cone
/// curvatures (paper §3.2: K̄_v = q_v·π/2), with u per vertex, the Newton
/// residual history and the diagnostics (`summary`).
///
/// # Errors
/// As `remesh`; `"ricci_not_converged"`-like codes when the flow fails.
#[wasm_bindgen(js_name = ricciFlow)]
pub fn ricci_flow_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshOptions & { curvatureAlignment?: number; strokes?: (Float64Array | number[])[] }")] options: JsValue,
) -> Result<StageOutput, JsValue> {
    install_panic_hook();
    let (loaded, field_options) = load_with_field_options(&input, &options)?;
    let mesh = &loaded.mesh;
    let field = compute_cross_field(mesh, &loaded.features, &field_options).map_err(to_js_error)?;
    let targets = CurvatureTargets::from_quarter_indices(mesh.connectivity(), &field.vertex_index);
    let metric = ricci_flow(mesh, &targets, &RicciOptions::DEFAULT).map_err(to_js_error)?;
    let summary = serde_json::to_value(&metric.diagnostics).map_err(|e| to_js_error(internal(e)))?;
    let artefacts = Artefacts::of_ricci(mesh, &loaded.features, &field, &metric);
    Ok(StageOutput { summary, artefacts })
}

/// Mesh options plus `curvatureAlignment` and `strokes`, nothing else;
/// the strokes are checked against the loaded mesh.
fn load_with_field_options(input: &JsValue, options: &JsValue) -> Result<(super::Loaded, FieldOptions), JsValue> {
    let js = RemeshJsOptions::from_js_field_only(options).map_err(to_js_error)?;
    let loaded = load(input, &js.mesh).map_err(to_js_error)?;
    let mut field = FieldOptions::DEFAULT;
    if let Some(weight) = js.curvature_alignment {
        field = field.with_curvature_alignment(weight);
    }
    if let Some(strokes) = js.strokes {
        check_strokes(&loaded.mesh, &strokes).map_err(to_js_error)?;
        field = field.with_strokes(strokes);
    }
    Ok((loaded, field))
}

fn internal(e: serde_json::Error) -> crate::Error {
    crate::Error::Internal { stage: "wasm", message: e.to_string() }
}

/// The callback, or `None` for `undefined`/`null`.
pub(super) fn progress_callback(value: &JsValue) -> Result<Option<Function>, JsValue> {
    if value.is_undefined() || value.is_null() {
        return Ok(None);
    }
    value.dyn_ref::<Function>().cloned().map(Some).ok_or_else(|| {
        to_js_error(crate::Error::invalid_option(
            "onProgress",
            format!("expected a function, got {}", super::options::js_type_name(value)),
        ))
    })
}

/// `{ stage, component, components, fraction, elapsedMs, residual? }`.
fn progress_to_js(p: &Progress) -> JsValue {
    let object = Object::new();
    let set = |key: &str, value: JsValue| {
        // Setting a property on a fresh plain object cannot fail.
        let _ = Reflect::set(&object, &JsValue::from_str(key), &value);
    };
    set("stage", JsValue::from_str(p.stage));
    set("component", JsValue::from_f64(p.component as f64));
    set("components", JsValue::from_f64(p.components as f64));
    set("fraction", JsValue::from_f64(p.fraction));
    set("elapsedMs", JsValue::from_f64(p.elapsed_ms));
    if let Some(r) = p.residual {
        set("residual", JsValue::from_f64(r));
    }
    object.into()
}

/// The quad mesh, the report and every stage's arrays of a `remesh` run.
/// Owns its data in wasm memory: call `free()` when done (or `using`).
#[wasm_bindgen]
pub struct RemeshOutput {
    quad_mesh: QuadMesh,
    report: serde_json::Value,
    artefacts: Artefacts,
}

#[wasm_bindgen]
impl RemeshOutput {
    /// Output vertex positions, x y z per vertex.
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Box<[f64]> {
        self.quad_mesh.positions.iter().flatten().copied().collect()
    }
    /// Output quads, 4 vertex indices each, counter-clockwise seen from outside.
    #[wasm_bindgen(getter)]
    pub fn quads(&self) -> Box<[u32]> {
        self.quad_mesh.quads.iter().flatten().copied().collect()
    }
    /// Faces that are not quads (only with `validate: false` or
    /// `smallComponents: "copy"`), flattened; see `polygonOffsets`.
    #[wasm_bindgen(getter)]
    pub fn polygons(&self) -> Box<[u32]> {
        self.quad_mesh.polygons.iter().flatten().copied().collect()
    }
    /// Polygon k is `polygons[polygonOffsets[k]..polygonOffsets[k+1]]`.
    #[wasm_bindgen(getter, js_name = polygonOffsets)]
    pub fn polygon_offsets(&self) -> Box<[u32]> {
        std::iter::once(0)
            .chain(self.quad_mesh.polygons.iter().scan(0u32, |n, p| {
                *n += p.len() as u32;
                Some(*n)
            }))
            .collect()
    }
    /// The report: the JSON of the CLI's `--report REPORT.json`.
    #[wasm_bindgen(getter)]
    pub fn report(&self) -> Result<JsValue, JsValue> {
        json_to_js(&self.report)
    }
    /// The quad mesh as OBJ text (1-based `f` lines), for download.
    #[wasm_bindgen(js_name = toOBJ)]
    pub fn to_obj(&self) -> String {
        self.quad_mesh.to_obj()
    }
}

/// The result of `crossField` or `ricciFlow`: the stage's `summary` and its
/// arrays (those of later stages are empty).
#[wasm_bindgen]
pub struct StageOutput {
    summary: serde_json::Value,
    artefacts: Artefacts,
}

#[wasm_bindgen]
impl StageOutput {
    /// The stage's JSON summary (as the CLI subcommand prints it).
    #[wasm_bindgen(getter)]
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        json_to_js(&self.summary)
    }
}

/// The artefact getters, the same on both classes (strides: module docs of
/// `artefacts`). Each returns a fresh JS-owned copy.
macro_rules! artefact_getters {
    ($class:ident) => {
        #[wasm_bindgen]
        impl $class {
            /// Stage mesh vertex positions, 3 per vertex.
            #[wasm_bindgen(getter, js_name = inputPositions)]
            pub fn input_positions(&self) -> Box<[f32]> { self.artefacts.input_positions.clone().into() }
            /// Stage mesh triangles, 3 vertex ids per face.
            #[wasm_bindgen(getter, js_name = inputTriangles)]
            pub fn input_triangles(&self) -> Box<[u32]> { self.artefacts.input_triangles.clone().into() }
            /// Feature edges, 2 vertex ids each (boundary edges included).
            #[wasm_bindgen(getter, js_name = featureEdges)]
            pub fn feature_edges(&self) -> Box<[u32]> { self.artefacts.feature_edges.clone().into() }
            /// Feature corner vertex ids.
            #[wasm_bindgen(getter)]
            pub fn corners(&self) -> Box<[u32]> { self.artefacts.corners.clone().into() }
            /// Cross glyphs: per face 2 segments (the two cross axes), 2 endpoints × xyz each: 12 floats per face.
            #[wasm_bindgen(getter, js_name = crossGlyphs)]
            pub fn cross_glyphs(&self) -> Box<[f32]> { self.artefacts.cross_glyphs.clone().into() }
            /// Singular vertex ids of the cross field.
            #[wasm_bindgen(getter)]
            pub fn singularities(&self) -> Box<[u32]> { self.artefacts.singularities.clone().into() }
            /// Index of each singularity in quarter turns (+1: valence 3, −1: valence 5).
            #[wasm_bindgen(getter, js_name = singularityIndices)]
            pub fn singularity_indices(&self) -> Box<[i32]> { self.artefacts.singularity_indices.clone().into() }
            /// Conformal factor u per vertex (empty before the Ricci flow).
            #[wasm_bindgen(getter, js_name = conformalFactor)]
            pub fn conformal_factor(&self) -> Box<[f32]> { self.artefacts.conformal_factor.clone().into() }
            /// Newton residual per iteration (paper Fig. 9).
            #[wasm_bindgen(getter, js_name = ricciResiduals)]
            pub fn ricci_residuals(&self) -> Box<[f64]> { self.artefacts.ricci_residuals.clone().into() }
            /// Milliseconds at each Newton residual.
            #[wasm_bindgen(getter, js_name = ricciTimesMs)]
            pub fn ricci_times_ms(&self) -> Box<[f64]> { self.artefacts.ricci_times_ms.clone().into() }
            /// Cut graph edges, 2 vertex ids each.
            #[wasm_bindgen(getter, js_name = cutEdges)]
            pub fn cut_edges(&self) -> Box<[u32]> { self.artefacts.cut_edges.clone().into() }
            /// The flat immersed disk: 2 floats per cut-mesh vertex.
            #[wasm_bindgen(getter, js_name = layoutPositions)]
            pub fn layout_positions(&self) -> Box<[f32]> { self.artefacts.layout_positions.clone().into() }
            /// The disk's triangles: 3 cut-mesh vertex ids per face, in face order.
            #[wasm_bindgen(getter, js_name = layoutTriangles)]
            pub fn layout_triangles(&self) -> Box<[u32]> { self.artefacts.layout_triangles.clone().into() }
            /// Seamless parameterization: u v per corner of `inputTriangles` (6 per face).
            #[wasm_bindgen(getter)]
            pub fn uv(&self) -> Box<[f32]> { self.artefacts.uv.clone().into() }
            /// Feature edges in the uv domain: u0 v0 u1 v1 per edge side.
            #[wasm_bindgen(getter, js_name = uvFeatureSegments)]
            pub fn uv_feature_segments(&self) -> Box<[f32]> { self.artefacts.uv_feature_segments.clone().into() }
            /// CG relative residuals from the Ricci-flow start (with `compareCg`).
            #[wasm_bindgen(getter, js_name = cgRicciStart)]
            pub fn cg_ricci_start(&self) -> Box<[f64]> { self.artefacts.cg_ricci_start.clone().into() }
            /// Milliseconds at each `cgRicciStart` residual.
            #[wasm_bindgen(getter, js_name = cgRicciStartTimesMs)]
            pub fn cg_ricci_start_times_ms(&self) -> Box<[f64]> { self.artefacts.cg_ricci_start_times_ms.clone().into() }
            /// CG relative residuals from zero (with `compareCg`).
            #[wasm_bindgen(getter, js_name = cgZeroStart)]
            pub fn cg_zero_start(&self) -> Box<[f64]> { self.artefacts.cg_zero_start.clone().into() }
            /// Milliseconds at each `cgZeroStart` residual.
            #[wasm_bindgen(getter, js_name = cgZeroStartTimesMs)]
            pub fn cg_zero_start_times_ms(&self) -> Box<[f64]> { self.artefacts.cg_zero_start_times_ms.clone().into() }
            /// Motorcycle graph polyline points, xyz each.
            #[wasm_bindgen(getter, js_name = motorcyclePoints)]
            pub fn motorcycle_points(&self) -> Box<[f32]> { self.artefacts.motorcycle_points.clone().into() }
            /// Polyline k is points `motorcycleOffsets[k]..motorcycleOffsets[k+1]`.
            #[wasm_bindgen(getter, js_name = motorcycleOffsets)]
            pub fn motorcycle_offsets(&self) -> Box<[u32]> { self.artefacts.motorcycle_offsets.clone().into() }
            /// Separatrices as output quad edges: 2 vertex ids per edge.
            #[wasm_bindgen(getter, js_name = motorcycleEdges)]
            pub fn motorcycle_edges(&self) -> Box<[u32]> { self.artefacts.motorcycle_edges.clone().into() }
            /// Number of quad patches of the motorcycle graph.
            #[wasm_bindgen(getter, js_name = patchCount)]
            pub fn patch_count(&self) -> u32 { self.artefacts.patch_count }
            /// Patch id of each output quad.
            #[wasm_bindgen(getter, js_name = quadPatch)]
            pub fn quad_patch(&self) -> Box<[u32]> { self.artefacts.quad_patch.clone().into() }
            /// Irregular output vertices (interior valence ≠ 4, boundary ≠ 2).
            #[wasm_bindgen(getter, js_name = quadIrregular)]
            pub fn quad_irregular(&self) -> Box<[u32]> { self.artefacts.quad_irregular.clone().into() }
            /// Valence (incident faces) of each `quadIrregular` vertex.
            #[wasm_bindgen(getter, js_name = quadIrregularValence)]
            pub fn quad_irregular_valence(&self) -> Box<[u32]> { self.artefacts.quad_irregular_valence.clone().into() }
            /// Scaled Jacobian (smallest corner) of each output quad, in [−1, 1].
            #[wasm_bindgen(getter, js_name = quadScaledJacobian)]
            pub fn quad_scaled_jacobian(&self) -> Box<[f32]> { self.artefacts.quad_scaled_jacobian.clone().into() }
        }
    };
}

artefact_getters!(RemeshOutput);
artefact_getters!(StageOutput);
