//! The JS options object, checked strictly.
//!
//! | key            | type   | CLI flag          | default            |
//! |----------------|--------|-------------------|--------------------|
//! | `format`       | string | (file extension)  | sniffed            |
//! | `featureAngle` | number | `--feature-angle` | 35 (degrees)       |
//! | `features`     | string | `--features FILE` | none (the file's text) |
//! | `replaceFeatures` | boolean | `--replace-features` | false: user edges add to detected ones |
//! | `minCurveEdges` | integer ≥ 0 | `--min-curve-edges K` | 6 (0: keep every curve) |
//! | `repair`       | boolean | `--repair`        | false: invalid input is an error |
//! | `weldTolerance` | number in [0, 1) | `--weld-tolerance F` | 1e-9 of the bounding-box diagonal (0: exact duplicates only) |
//!
//!
//! `remesh` also takes (the CLI's `remesh` flags):
//!
//! | key            | type   | CLI flag          | default            |
//! |----------------|--------|-------------------|--------------------|
//! | `faces`        | integer ≥ 1 | `--faces N`  | the grid sizing's count (about the input's vertex count, more where `gridDeviation` asks) |
//! | `edgeLength`   | number > 0 | `--edge-length L` | none; overrides `faces` |
//! | `curvatureAlignment` | number ≥ 0 | `--curvature-alignment W` | the field's default |
//! | `strokes`      | array of `Float64Array` or `number[]` (flat x y z, ≥ 2 points each) | `--strokes FILE` | none |
//! | `minComponentFaces` | integer ≥ 0 | `--min-component-faces K` | 20 |
//! | `smallComponents` | "drop" \| "copy" | `--small-components` | "drop" |
//! | `refineHausdorff` | number ≥ 0 | `--refine-hausdorff F` | 0.008 (0: never refine) |
//! | `gridDeviation` | number ≥ 0 | `--grid-deviation F` | 0.0025 (0: a uniform grid) |
//! | `retryCurvatureAlignment` | number ≥ 0 | `--retry-curvature-alignment W` | 0.1 (0: never retry) |
//! | `retryDensities` | boolean | `--no-retry-densities` (negated) | true |
//! | `retessellate` | boolean | `--keep-triangulation` (negated) | true |
//! | `validate`     | boolean | `--no-validate` (negated) | true |
//! | `compareCg`    | boolean | (none)            | false: no CG comparison (paper Fig. 9) |
//!
//! `undefined` and `null` (for the whole object or for a key) mean "default",
//! as in JS. Anything else that does not fit is an `invalid_option` error.

use crate::features::{parse_feature_edges, FeatureOptions};
use crate::io::Format;
use crate::pipeline::SmallComponents;
use crate::Error;
use js_sys::{Object, Reflect};
use wasm_bindgen::{JsCast, JsValue};

/// The keys `MeshOptions::from_js` accepts, for the "unknown option" message.
const MESH_KEYS: [&str; 7] = [
    "format",
    "featureAngle",
    "features",
    "replaceFeatures",
    "minCurveEdges",
    "repair",
    "weldTolerance",
];

/// The keys `remesh` accepts on top of [`MESH_KEYS`].
const REMESH_KEYS: [&str; 13] = [
    "faces",
    "edgeLength",
    "curvatureAlignment",
    "strokes",
    "minComponentFaces",
    "smallComponents",
    "refineHausdorff",
    "gridDeviation",
    "retryCurvatureAlignment",
    "retryDensities",
    "retessellate",
    "validate",
    "compareCg",
];

/// Options of `meshInfo` and `loadMesh`.
#[derive(Debug, Default)]
pub(super) struct MeshOptions {
    pub format: Option<Format>,
    pub features: FeatureOptions,
    /// Repair the input (drop bad faces, orient, split pinches) instead of rejecting it.
    pub repair: bool,
    /// `--weld-tolerance F` (already checked); `None`: the default.
    pub weld_tolerance: Option<f64>,
}

impl MeshOptions {
    /// Reads and checks a JS options value.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a non-object, an unknown key, a wrong
    /// type, an unknown format, an angle outside (0, 180) or unparsable
    /// feature edges.
    pub fn from_js(value: &JsValue) -> Result<Self, Error> {
        let mut options = MeshOptions::default();
        for_each_option(value, &MESH_KEYS, |key, field| options.set(key, field))?;
        Ok(options)
    }

    /// Sets one option; `Ok(false)` when `key` is not a mesh option.
    fn set(&mut self, key: &str, field: &JsValue) -> Result<bool, Error> {
        match key {
            "format" => self.format = Some(parse_format(field)?),
            "featureAngle" => self.features.angle_degrees = parse_angle(field)?,
            "features" => {
                let text = expect_string("features", field)?;
                let edges = parse_feature_edges(&text).map_err(|e| Error::invalid_option("features", e.to_string()))?;
                self.features.user_edges = Some(edges);
            }
            "replaceFeatures" => self.features.replace_detected = expect_bool("replaceFeatures", field)?,
            "repair" => self.repair = expect_bool("repair", field)?,
            "weldTolerance" => {
                let tolerance = expect_number("weldTolerance", field)?;
                let tolerance =
                    crate::repair::weld_tolerance(tolerance).map_err(|m| Error::invalid_option("weldTolerance", m))?;
                self.weld_tolerance = Some(tolerance);
            }
            "minCurveEdges" => self.features.min_curve_edges = parse_count("minCurveEdges", field)?,
            _ => return Ok(false),
        }
        Ok(true)
    }
}

/// Options of `remesh`: the mesh options plus the CLI's `remesh` flags.
#[derive(Debug, Default)]
pub(super) struct RemeshJsOptions {
    pub mesh: MeshOptions,
    /// `--faces N`; `None`: the grid sizing's count, as the CLI.
    pub faces: Option<usize>,
    /// `--edge-length L`; overrides `faces`.
    pub edge_length: Option<f64>,
    /// `--curvature-alignment W`.
    pub curvature_alignment: Option<f64>,
    /// `--strokes FILE` (shapes already checked; the distance to the
    /// surface is checked once the mesh is loaded).
    pub strokes: Option<Vec<Vec<[f64; 3]>>>,
    /// `--min-component-faces K`.
    pub min_component_faces: Option<usize>,
    /// `--small-components drop|copy`.
    pub small_components: Option<SmallComponents>,
    /// `--refine-hausdorff F` (already checked; `Some(None)`: never refine).
    pub refine_hausdorff: Option<Option<f64>>,
    /// `--grid-deviation F` (already checked; `Some(None)`: a uniform grid).
    pub grid_deviation: Option<Option<f64>>,
    /// `--retry-curvature-alignment W` (already checked; `Some(None)`: never retry).
    pub retry_curvature_alignment: Option<Option<f64>>,
    /// `!--no-retry-densities`; `None`: retry (the default).
    pub retry_densities: Option<bool>,
    /// `--retessellate`; `None`: the pipeline's default.
    pub retessellate: Option<bool>,
    /// `!--no-validate`; `None`: validate (the default).
    pub validate: Option<bool>,
    /// Run the CG comparison of paper Fig. 9 (no CLI flag). Default false.
    pub compare_cg: bool,
}

impl RemeshJsOptions {
    /// Reads and checks a JS options value.
    ///
    /// # Errors
    /// As [`MeshOptions::from_js`], and for `faces` not a positive integer,
    /// `edgeLength` not positive, `smallComponents` not "drop" or "copy",
    /// `strokes` not an array of polylines of at least 2 finite points.
    pub fn from_js(value: &JsValue) -> Result<Self, Error> {
        Self::parse(value, &MESH_KEYS, &REMESH_KEYS)
    }

    /// The options of a session's `remesh`: the `remesh` keys without the
    /// mesh ones (the session read the mesh and detected its features) and
    /// without `strokes` (the session's `setStrokes`).
    ///
    /// # Errors
    /// As [`Self::from_js`]; a mesh key or `strokes` is unknown here.
    pub fn from_js_session(value: &JsValue) -> Result<Self, Error> {
        let keys: Vec<&str> = REMESH_KEYS.into_iter().filter(|&k| k != "strokes").collect();
        Self::parse(value, &[], &keys)
    }

    /// The options of `crossField` and `ricciFlow`: the mesh options,
    /// `curvatureAlignment` and `strokes` only.
    ///
    /// # Errors
    /// As [`Self::from_js`]; any other `remesh` key is unknown here.
    pub fn from_js_field_only(value: &JsValue) -> Result<Self, Error> {
        Self::parse(value, &MESH_KEYS, &["curvatureAlignment", "strokes"])
    }

    /// The keys `mesh` (a subset of [`MESH_KEYS`]) plus `extra` (a subset
    /// of [`REMESH_KEYS`]).
    fn parse(value: &JsValue, mesh: &[&str], extra: &[&str]) -> Result<Self, Error> {
        let mut options = RemeshJsOptions::default();
        let known: Vec<&str> = mesh.iter().chain(extra).copied().collect();
        for_each_option(value, &known, |key, field| {
            if mesh.contains(&key) && options.mesh.set(key, field)? {
                return Ok(true);
            }
            if !extra.contains(&key) {
                return Ok(false);
            }
            match key {
                "faces" => {
                    let faces = parse_count("faces", field)?;
                    if faces == 0 {
                        return Err(Error::invalid_option("faces", "must be at least 1"));
                    }
                    options.faces = Some(faces);
                }
                "edgeLength" => options.edge_length = Some(parse_positive("edgeLength", field)?),
                "curvatureAlignment" => options.curvature_alignment = Some(parse_non_negative("curvatureAlignment", field)?),
                "strokes" => options.strokes = Some(parse_strokes(field)?),
                "minComponentFaces" => options.min_component_faces = Some(parse_count("minComponentFaces", field)?),
                "smallComponents" => {
                    options.small_components = Some(match expect_string("smallComponents", field)?.as_str() {
                        "drop" => SmallComponents::Drop,
                        "copy" => SmallComponents::Copy,
                        other => {
                            return Err(Error::invalid_option(
                                "smallComponents",
                                format!("expected \"drop\" or \"copy\", got {other:?}"),
                            ))
                        }
                    })
                }
                "refineHausdorff" => {
                    let limit = parse_non_negative("refineHausdorff", field)?;
                    let limit = crate::pipeline::fraction_or_off(limit).map_err(|m| Error::invalid_option("refineHausdorff", m))?;
                    options.refine_hausdorff = Some(limit);
                }
                "gridDeviation" => {
                    let deviation = parse_non_negative("gridDeviation", field)?;
                    let deviation = crate::pipeline::fraction_or_off(deviation).map_err(|m| Error::invalid_option("gridDeviation", m))?;
                    options.grid_deviation = Some(deviation);
                }
                "retryCurvatureAlignment" => {
                    let weight = parse_non_negative("retryCurvatureAlignment", field)?;
                    let weight =
                        crate::pipeline::retry_weight(weight).map_err(|m| Error::invalid_option("retryCurvatureAlignment", m))?;
                    options.retry_curvature_alignment = Some(weight);
                }
                "retryDensities" => options.retry_densities = Some(expect_bool("retryDensities", field)?),
                "retessellate" => options.retessellate = Some(expect_bool("retessellate", field)?),
                "validate" => options.validate = Some(expect_bool("validate", field)?),
                "compareCg" => options.compare_cg = expect_bool("compareCg", field)?,
                _ => return Ok(false),
            }
            Ok(true)
        })?;
        Ok(options)
    }
}

/// Calls `set` for every present key of the options object `value`
/// (`undefined`/`null` values mean "default" and are skipped); `set`
/// returns `Ok(false)` for a key it does not know, which is an error.
fn for_each_option(
    value: &JsValue,
    known: &[&str],
    mut set: impl FnMut(&str, &JsValue) -> Result<bool, Error>,
) -> Result<(), Error> {
    if value.is_undefined() || value.is_null() {
        return Ok(());
    }
    if !value.is_object() || value.is_function() || js_sys::Array::is_array(value) {
        return Err(Error::invalid_option(
            "options",
            format!("expected an object, got {}", js_type_name(value)),
        ));
    }
    let object: &Object = value.unchecked_ref();
    for key in Object::keys(object).iter() {
        let key = key.as_string().unwrap_or_default();
        let field = Reflect::get(object, &JsValue::from_str(&key)).unwrap_or(JsValue::UNDEFINED);
        let absent = field.is_undefined() || field.is_null();
        if absent && known.contains(&key.as_str()) {
            continue;
        }
        if !set(&key, &field)? {
            return Err(Error::invalid_option(
                key.clone(),
                format!("unknown option (known: {})", known.join(", ")),
            ));
        }
    }
    Ok(())
}

/// `format`: one of the reader names.
fn parse_format(value: &JsValue) -> Result<Format, Error> {
    let name = expect_string("format", value)?;
    Format::from_name(&name)
        .ok_or_else(|| Error::invalid_option("format", format!("unknown format {name:?} (known: obj, off, stl, ply)")))
}

/// `strokes`: an array of polylines, each a `Float64Array` or an array of
/// numbers holding x y z per point, checked as `--strokes FILE` is.
pub(super) fn parse_strokes(value: &JsValue) -> Result<Vec<Vec<[f64; 3]>>, Error> {
    let bad = |message: String| Error::invalid_option("strokes", message);
    if !js_sys::Array::is_array(value) {
        return Err(bad(format!("expected an array of polylines, got {}", js_type_name(value))));
    }
    let strokes = value
        .unchecked_ref::<js_sys::Array>()
        .iter()
        .enumerate()
        .map(|(s, stroke)| {
            let flat: Vec<f64> = if let Some(typed) = stroke.dyn_ref::<js_sys::Float64Array>() {
                typed.to_vec()
            } else if js_sys::Array::is_array(&stroke) {
                stroke
                    .unchecked_ref::<js_sys::Array>()
                    .iter()
                    .enumerate()
                    .map(|(i, x)| {
                        x.as_f64().ok_or_else(|| bad(format!("stroke {s}, value {i}: expected a number, got {}", js_type_name(&x))))
                    })
                    .collect::<Result<_, _>>()?
            } else {
                return Err(bad(format!("stroke {s}: expected a Float64Array or an array of numbers, got {}", js_type_name(&stroke))));
            };
            if !flat.len().is_multiple_of(3) {
                return Err(bad(format!("stroke {s}: {} numbers, not x y z per point", flat.len())));
            }
            Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
        })
        .collect::<Result<Vec<_>, _>>()?;
    crate::field::check_stroke_shapes(&strokes)?;
    Ok(strokes)
}

/// `featureAngle`: degrees strictly between 0 and 180.
fn parse_angle(value: &JsValue) -> Result<f64, Error> {
    let angle = value.as_f64().ok_or_else(|| {
        Error::invalid_option(
            "featureAngle",
            format!("expected a number, got {}", js_type_name(value)),
        )
    })?;
    if !(angle > 0.0 && angle < 180.0) {
        return Err(Error::invalid_option(
            "featureAngle",
            format!("must be between 0 and 180 degrees, got {angle}"),
        ));
    }
    Ok(angle)
}

/// A non-negative integer given as a JS number.
fn parse_count(name: &str, value: &JsValue) -> Result<usize, Error> {
    let number = value
        .as_f64()
        .ok_or_else(|| Error::invalid_option(name, format!("expected a number, got {}", js_type_name(value))))?;
    if !(number >= 0.0 && number.fract() == 0.0 && number <= u32::MAX as f64) {
        return Err(Error::invalid_option(
            name,
            format!("expected a non-negative integer, got {number}"),
        ));
    }
    Ok(number as usize)
}

/// A finite number > 0.
fn parse_positive(name: &str, value: &JsValue) -> Result<f64, Error> {
    let number = expect_number(name, value)?;
    if !(number > 0.0 && number.is_finite()) {
        return Err(Error::invalid_option(name, format!("must be a positive number, got {number}")));
    }
    Ok(number)
}

/// A finite number ≥ 0.
fn parse_non_negative(name: &str, value: &JsValue) -> Result<f64, Error> {
    let number = expect_number(name, value)?;
    if !(number >= 0.0 && number.is_finite()) {
        return Err(Error::invalid_option(name, format!("must be a non-negative number, got {number}")));
    }
    Ok(number)
}

fn expect_number(name: &str, value: &JsValue) -> Result<f64, Error> {
    value
        .as_f64()
        .ok_or_else(|| Error::invalid_option(name, format!("expected a number, got {}", js_type_name(value))))
}

fn expect_bool(name: &str, value: &JsValue) -> Result<bool, Error> {
    value
        .as_bool()
        .ok_or_else(|| Error::invalid_option(name, format!("expected a boolean, got {}", js_type_name(value))))
}

fn expect_string(name: &str, value: &JsValue) -> Result<String, Error> {
    value
        .as_string()
        .ok_or_else(|| Error::invalid_option(name, format!("expected a string, got {}", js_type_name(value))))
}

/// A short name of a JS value's type for messages ("number", "array", …).
pub(super) fn js_type_name(value: &JsValue) -> String {
    if value.is_null() {
        "null".into()
    } else if js_sys::Array::is_array(value) {
        "an array".into()
    } else {
        value.js_typeof().as_string().unwrap_or_else(|| "unknown".into())
    }
}
