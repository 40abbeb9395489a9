//! The JavaScript boundary (wasm32 only): glue, no geometry.
//!
//! Exports, in camelCase:
//!
//! - `meshInfo(input, options?)` → the same plain object the command line's
//!   `ricciquad info` prints as JSON.
//! - `loadMesh(input, options?)` → a [`MeshView`]: owned typed arrays for
//!   drawing (`positions` Float32Array, stride 3; `triangles` Uint32Array,
//!   stride 3; `featureEdges` Uint32Array, stride 2; `corners` Uint32Array)
//!   plus `info`. Call `free()` when done (or rely on the finalizer).
//! - `remesh(input, options?, onProgress?)` → a [`RemeshOutput`]: the quad
//!   mesh (`positions` Float64Array, stride 3; `quads` Uint32Array, stride
//!   4), `report` (the CLI's REPORT.json), `toOBJ()`, and every stage's
//!   arrays for the viewer (listed with strides in [`artefacts`]).
//!   `onProgress({stage, component, components, fraction, elapsedMs,
//!   residual?})` is called after every stage.
//! - `crossField(input, options?)`, `ricciFlow(input, options?)` → a
//!   [`StageOutput`]: the first two or three stages alone, their JSON
//!   `summary` and the same arrays (later stages' empty).
//! - `createSession(input, options?)` → a [`RemeshSession`] (the options of
//!   `meshInfo`): `remesh(options?, onProgress?)` → a [`RemeshOutput`] as
//!   `remesh` gives, re-running only the stages whose inputs changed;
//!   `editFeatures(add, remove, clear)` (flat vertex pairs), `setStrokes`,
//!   and `input`, the [`MeshView`] of the mesh as read (what `loadMesh`
//!   gives, without reading the file a second time).
//! - `takePanicMessage()` → the message of the last Rust panic, if any.
//! - `__testPanic()` panics (test only, undeclared): the npm package's test of
//!   the recovery from a trap.
//!
//! `input` is the file's bytes (`Uint8Array` or `ArrayBuffer`) or its text
//! (`string`). `options` is a plain object whose keys are the camelCase of
//! the command line's flags (see [`options`]); an unknown key or a value of
//! the wrong type is an error rather than silently ignored, so a typo never
//! produces a plausible wrong mesh.
//!
//! Every error is thrown as a JS `Error` whose `message` is the crate
//! [`Error`](crate::Error)'s human text and whose `code` property is its
//! stable [`Error::code`](crate::Error::code). A Rust panic (a bug) traps
//! the module with a `WebAssembly.RuntimeError`; the panic hook installed on
//! the first call records the panic message first, so the caller can report
//! it (`takePanicMessage()`) and start a fresh instance.
//!
//! Typed arrays are copied out of wasm memory on every getter call: views
//! into wasm memory would be invalidated whenever the memory grows.

mod artefacts;
mod errors;
mod options;
mod remesh;
mod session;

use crate::features::{detect_features, Features};
use crate::mesh::SurfaceMesh;
use crate::input::{load_mesh_with_options, LoadOptions};
use crate::repair::{RepairOptions, RepairReport, WeldReport};
use crate::summary::mesh_info;
use errors::{install_panic_hook, to_js_error};
use js_sys::{ArrayBuffer, Uint8Array};
use options::MeshOptions;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

pub use errors::take_panic_message;
pub use remesh::{cross_field_js, remesh_js, ricci_flow_js, RemeshOutput, StageOutput};
pub use session::{create_session_js, RemeshSession};

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Options of `meshInfo` and `loadMesh`; the camelCase of the CLI's flags. */
export interface MeshOptions {
  /** File format: "obj" | "off" | "stl" | "ply". Default: sniffed from the content. */
  format?: string;
  /** Dihedral angle in degrees above which an edge is a feature edge (CLI `--feature-angle`). Default 35, range (0, 180). */
  featureAngle?: number;
  /** User feature edges as text, one `i j` pair of 0-based vertex indices per line (CLI `--features FILE`, the file's content). */
  features?: string;
  /** With `features`: replace the detected sharp edges instead of adding to them (CLI `--replace-features`). Default false. */
  replaceFeatures?: boolean;
  /** Drop detected sharp curves with fewer edges than this (CLI `--min-curve-edges K`). Default 6; 0 keeps all. */
  minCurveEdges?: number;
  /** Repair the input (drop degenerate/duplicate/non-manifold faces, orient, split pinched vertices) instead of rejecting it (CLI `--repair`). Default false. */
  repair?: boolean;
  /** Weld vertices closer than this fraction of the bounding-box diagonal on load (CLI `--weld-tolerance F`). Default 1e-9; 0 welds exact duplicates only; range [0, 1). */
  weldTolerance?: number;
}

/** What the load's weld changed. */
export interface WeldReport {
  /** The tolerance used, as a fraction of the bounding-box diagonal. */
  tolerance: number;
  /** Used vertices merged into another one. */
  merged_vertices: number;
  /** Faces with two corners on one vertex (merged by the weld, or named twice in the file), removed: they have no area and removing them opens no hole. */
  dropped_faces: number;
  /** Vertex copies kept apart because merging them would have pinched two fans of faces. */
  kept_apart: number;
  /** Faces turned over after the weld so that every component is consistently oriented (towards the side most of its faces had); 0 with `repair: true`, whose report counts them. */
  reoriented_faces: number;
  /** Faces with three distinct but collinear corners (zero area) taken out by splitting the neighbour across their long edge at the middle corner; 0 with `repair: true`, which drops them. */
  collinear_faces: number;
}

/** Summary of a mesh; identical to the JSON that `ricciquad info` prints. */
export interface MeshInfo {
  vertices: number;
  faces: number;
  edges: number;
  components: number;
  genus: number;
  boundary_loops: number;
  feature_edges: number;
  feature_curves: number;
  feature_corners: number;
  bbox_diagonal: number;
  /** What the load's weld changed. */
  weld: WeldReport | null;
}
"#;

/// Reads, validates and summarizes a mesh file.
///
/// # Errors
/// Throws an `Error` with `code` on an unreadable file (`"parse_error"`), an
/// invalid mesh (e.g. `"non_manifold_edge"`) or bad options (`"invalid_option"`).
#[wasm_bindgen(js_name = meshInfo, unchecked_return_type = "MeshInfo")]
pub fn mesh_info_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshOptions")] options: JsValue,
) -> Result<JsValue, JsValue> {
    install_panic_hook();
    let loaded = MeshOptions::from_js(&options).and_then(|o| load(&input, &o)).map_err(to_js_error)?;
    info_to_js(&loaded.info)
}

/// A loaded mesh ready to draw: owned copies of its arrays and its summary.
#[wasm_bindgen]
#[derive(Clone)]
pub struct MeshView {
    positions: Vec<f32>,
    triangles: Vec<u32>,
    feature_edges: Vec<u32>,
    corners: Vec<u32>,
    info: serde_json::Value,
}

#[wasm_bindgen]
impl MeshView {
    /// Vertex positions, x y z per vertex (length 3·vertices).
    #[wasm_bindgen(getter)]
    pub fn positions(&self) -> Box<[f32]> {
        self.positions.clone().into_boxed_slice()
    }
    /// Triangle corner vertex indices, 3 per face, counter-clockwise seen from outside.
    #[wasm_bindgen(getter)]
    pub fn triangles(&self) -> Box<[u32]> {
        self.triangles.clone().into_boxed_slice()
    }
    /// Feature edges as vertex index pairs, 2 per edge (boundary edges included).
    #[wasm_bindgen(getter, js_name = featureEdges)]
    pub fn feature_edges(&self) -> Box<[u32]> {
        self.feature_edges.clone().into_boxed_slice()
    }
    /// Feature corner vertex indices.
    #[wasm_bindgen(getter)]
    pub fn corners(&self) -> Box<[u32]> {
        self.corners.clone().into_boxed_slice()
    }
    /// The summary, as `meshInfo` returns it.
    #[wasm_bindgen(getter, unchecked_return_type = "MeshInfo")]
    pub fn info(&self) -> Result<JsValue, JsValue> {
        info_to_js(&self.info)
    }
}

/// Reads and validates a mesh file, detects its features and returns the
/// arrays the viewer draws.
///
/// # Errors
/// As `meshInfo`.
#[wasm_bindgen(js_name = loadMesh)]
pub fn load_mesh_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshOptions")] options: JsValue,
) -> Result<MeshView, JsValue> {
    install_panic_hook();
    let loaded = MeshOptions::from_js(&options).and_then(|o| load(&input, &o)).map_err(to_js_error)?;
    Ok(mesh_view(&loaded))
}

/// Test only, not part of the API (no TypeScript declaration): panics, so
/// that the npm package's tests can check that a Rust panic reaches JS as an
/// `Error` with `code: "internal"` and its message, and that the module
/// works again on the next call (js/index.js `bindApi`).
#[doc(hidden)]
#[wasm_bindgen(js_name = __testPanic, skip_typescript)]
pub fn test_panic() {
    install_panic_hook();
    panic!("__testPanic: a deliberate panic, for the tests");
}

/// The crate version, for the page's footer and bug reports.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// A validated mesh with its features and summary.
struct Loaded {
    mesh: SurfaceMesh,
    features: Features,
    info: serde_json::Value,
    /// What the weld merged and dropped.
    weld: WeldReport,
    /// What repair changed, when the `repair` option was set.
    repair: Option<RepairReport>,
}

/// The shared path of every export: bytes → mesh → features → summary.
fn load(input: &JsValue, options: &MeshOptions) -> Result<Loaded, crate::Error> {
    let bytes = input_bytes(input)?;
    let mut load_options = LoadOptions::DEFAULT;
    if let Some(tolerance) = options.weld_tolerance {
        load_options.weld_tolerance = tolerance;
    }
    if options.repair {
        load_options.repair = Some(RepairOptions::default().with_weld_tolerance(load_options.weld_tolerance));
    }
    let loaded = load_mesh_with_options(&bytes, options.format, &load_options)?;
    let (mesh, weld, repair) = (loaded.mesh, loaded.weld, loaded.repair);
    let features = detect_features(&mesh, &options.features)?;
    let info = info_json(&mesh, &features, &weld, repair.clone())?;
    Ok(Loaded { mesh, features, info, weld, repair })
}

/// The file content as bytes, from a `Uint8Array`, an `ArrayBuffer` or a string.
fn input_bytes(input: &JsValue) -> Result<Vec<u8>, crate::Error> {
    if let Some(text) = input.as_string() {
        return Ok(text.into_bytes());
    }
    if let Some(array) = input.dyn_ref::<Uint8Array>() {
        return Ok(array.to_vec());
    }
    if let Some(buffer) = input.dyn_ref::<ArrayBuffer>() {
        return Ok(Uint8Array::new(buffer).to_vec());
    }
    Err(crate::Error::invalid_option(
        "input",
        format!(
            "expected a Uint8Array, an ArrayBuffer or a string, got {}",
            options::js_type_name(input)
        ),
    ))
}

/// Flattens the mesh and its features into the arrays of a [`MeshView`].
fn mesh_view(loaded: &Loaded) -> MeshView {
    let mesh = &loaded.mesh;
    // f32 is what WebGL draws; the viewer recenters, so precision is kept
    // relative to the model's size.
    let positions = mesh
        .positions()
        .as_slice()
        .iter()
        .flat_map(|p| [p.x as f32, p.y as f32, p.z as f32])
        .collect();
    let triangles = mesh.connectivity().triangles().into_iter().flatten().collect();
    let feature_edges = loaded
        .features
        .edges
        .iter()
        .flat_map(|&e| mesh.connectivity().edge_vertices(e).map(|v| v.0))
        .collect();
    let corners = loaded.features.corners.iter().map(|v| v.0).collect();
    MeshView {
        positions,
        triangles,
        feature_edges,
        corners,
        info: loaded.info.clone(),
    }
}

/// The summary exactly as `ricciquad info` prints it: the mesh info with its
/// `weld`, plus `repair` when the input was repaired.
fn info_json(
    mesh: &SurfaceMesh,
    features: &Features,
    weld: &WeldReport,
    repair: Option<RepairReport>,
) -> Result<serde_json::Value, crate::Error> {
    let internal = |e: serde_json::Error| crate::Error::Internal {
        stage: "wasm",
        message: e.to_string(),
    };
    let mut json = serde_json::to_value(mesh_info(mesh, features).with_weld(weld.clone())).map_err(internal)?;
    if let Some(report) = repair {
        json["repair"] = serde_json::to_value(report).map_err(internal)?;
    }
    Ok(json)
}

/// The summary as a plain JS object: numbers, never BigInt or Map, exactly
/// as `serde_json` would print it.
fn info_to_js(info: &serde_json::Value) -> Result<JsValue, JsValue> {
    json_to_js(info)
}

/// Any JSON value as a plain JS value (objects, never `Map`s).
fn json_to_js(value: &serde_json::Value) -> Result<JsValue, JsValue> {
    use serde::Serialize;
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| {
            to_js_error(crate::Error::Internal {
                stage: "wasm",
                message: e.to_string(),
            })
        })
}
