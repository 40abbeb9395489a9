//! The JS options object, checked strictly.
//!
//! | key            | type   | CLI flag          | default            |
//! |----------------|--------|-------------------|--------------------|
//! | `format`       | string | (file extension)  | sniffed            |
//! | `featureAngle` | number | `--feature-angle` | 35 (degrees)       |
//! | `features`     | string | `--features FILE` | none (the file's text) |
//! | `replaceFeatures` | boolean | `--replace-features` | false: user edges add to detected ones |
//! | `minCurveEdges` | integer ≥ 0 | `--min-curve-edges K` | 0: keep every curve |
//! | `repair`       | boolean | `--repair`        | false: invalid input is an error |
//!
//! `undefined` and `null` (for the whole object or for a key) mean "default",
//! as in JS. Anything else that does not fit is an `invalid_option` error.

use crate::features::{parse_feature_edges, FeatureOptions};
use crate::io::Format;
use crate::Error;
use js_sys::{Object, Reflect};
use wasm_bindgen::{JsCast, JsValue};

/// The keys `MeshOptions::from_js` accepts, for the "unknown option" message.
const KNOWN_KEYS: [&str; 6] = [
    "format",
    "featureAngle",
    "features",
    "replaceFeatures",
    "minCurveEdges",
    "repair",
];

/// Options of `meshInfo` and `loadMesh`.
#[derive(Debug, Default)]
pub(super) struct MeshOptions {
    pub format: Option<Format>,
    pub features: FeatureOptions,
    /// Repair the input (weld, drop bad faces, orient) instead of rejecting it.
    pub repair: bool,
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
        if value.is_undefined() || value.is_null() {
            return Ok(options);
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
            if absent && KNOWN_KEYS.contains(&key.as_str()) {
                continue;
            }
            match key.as_str() {
                "format" => options.format = Some(parse_format(&field)?),
                "featureAngle" => options.features.angle_degrees = parse_angle(&field)?,
                "features" => {
                    let text = expect_string("features", &field)?;
                    let edges =
                        parse_feature_edges(&text).map_err(|e| Error::invalid_option("features", e.to_string()))?;
                    options.features.user_edges = Some(edges);
                }
                "replaceFeatures" => options.features.replace_detected = expect_bool("replaceFeatures", &field)?,
                "repair" => options.repair = expect_bool("repair", &field)?,
                "minCurveEdges" => options.features.min_curve_edges = parse_count("minCurveEdges", &field)?,
                _ => {
                    return Err(Error::invalid_option(
                        key.clone(),
                        format!("unknown option (known: {})", KNOWN_KEYS.join(", ")),
                    ))
                }
            }
        }
        Ok(options)
    }
}

/// `format`: one of the reader names.
fn parse_format(value: &JsValue) -> Result<Format, Error> {
    let name = expect_string("format", value)?;
    Format::from_name(&name)
        .ok_or_else(|| Error::invalid_option("format", format!("unknown format {name:?} (known: obj, off, stl, ply)")))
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
