//! The JavaScript API (`src/wasm`) as JS sees it: plain objects, typed
//! arrays, `Error`s with a `code`.
//!
//! Runs under wasm-bindgen-test-runner, in Node by default and in headless
//! Chromium with `WASM_BINDGEN_USE_BROWSER=1` (see `scripts/test-all.sh`),
//! the same binary both times.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Object, Reflect, Uint8Array};
use ricciquad::wasm::{load_mesh_js, mesh_info_js};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

/// The unit cube, outward-oriented: 8 vertices, 12 triangles, every one of
/// its 12 edges a 90° crease, every vertex a corner where 3 creases meet.
const CUBE_OBJ: &str = "\
# unit cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3
f 1 3 2
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
";

/// Three triangles on the edge 1–2 (0-based 0–1): not a manifold.
const FIN_OBJ: &str = "\
v 0 0 0
v 1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
f 1 2 3
f 2 1 4
f 1 2 5
";

fn get(object: &JsValue, key: &str) -> JsValue {
    Reflect::get(object, &JsValue::from_str(key)).expect("object")
}

fn number(object: &JsValue, key: &str) -> f64 {
    let value = get(object, key);
    assert_eq!(
        value.js_typeof().as_string().as_deref(),
        Some("number"),
        "{key} is a plain number"
    );
    value.as_f64().unwrap()
}

fn options(pairs: &[(&str, JsValue)]) -> JsValue {
    let object = Object::new();
    for (key, value) in pairs {
        Reflect::set(&object, &JsValue::from_str(key), value).unwrap();
    }
    object.into()
}

/// The `code` of a thrown value, after checking it is a JS `Error` with a message.
fn error_code(thrown: JsValue) -> String {
    assert!(
        thrown.is_instance_of::<js_sys::Error>(),
        "thrown value is an Error: {thrown:?}"
    );
    let message = get(&thrown, "message").as_string().unwrap();
    assert!(!message.is_empty(), "the Error has a message");
    get(&thrown, "code").as_string().expect("the Error has a string code")
}

/// Deterministic pseudo-random bytes (a 64-bit LCG), not a mesh in any format.
fn garbage(len: usize) -> Vec<u8> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..len)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 56) as u8
        })
        .collect()
}

#[wasm_bindgen_test]
fn mesh_info_counts_a_cube() {
    let info = mesh_info_js(JsValue::from_str(CUBE_OBJ), JsValue::UNDEFINED).unwrap();
    assert_eq!(number(&info, "vertices"), 8.0);
    assert_eq!(number(&info, "faces"), 12.0);
    assert_eq!(number(&info, "edges"), 18.0);
    assert_eq!(number(&info, "components"), 1.0);
    assert_eq!(number(&info, "genus"), 0.0);
    assert_eq!(number(&info, "boundary_loops"), 0.0);
    // The 12 cube edges are 90° creases; the 6 face diagonals are flat.
    assert_eq!(number(&info, "feature_edges"), 12.0);
    assert_eq!(number(&info, "feature_corners"), 8.0);
    assert_eq!(number(&info, "feature_curves"), 12.0);
    assert!((number(&info, "bbox_diagonal") - 3f64.sqrt()).abs() < 1e-12);
}

#[wasm_bindgen_test]
fn mesh_info_is_a_plain_object_with_exactly_the_cli_keys() {
    let info = mesh_info_js(JsValue::from_str(CUBE_OBJ), JsValue::UNDEFINED).unwrap();
    assert_eq!(
        Object::get_prototype_of(&info),
        Object::get_prototype_of(&Object::new().into())
    );
    let mut keys: Vec<String> = Object::keys(info.unchecked_ref::<Object>())
        .iter()
        .map(|k| k.as_string().unwrap())
        .collect();
    let mut expected = [
        "vertices",
        "faces",
        "edges",
        "components",
        "genus",
        "boundary_loops",
        "feature_edges",
        "feature_curves",
        "feature_corners",
        "bbox_diagonal",
    ];
    // The CLI's JSON object order is serde_json's; compare as sets.
    keys.sort();
    expected.sort();
    assert_eq!(keys, expected);
}

#[wasm_bindgen_test]
fn bytes_and_text_give_the_same_info() {
    let from_text = mesh_info_js(JsValue::from_str(CUBE_OBJ), JsValue::UNDEFINED).unwrap();
    let bytes = Uint8Array::from(CUBE_OBJ.as_bytes());
    let from_bytes = mesh_info_js(bytes.into(), options(&[("format", "obj".into())])).unwrap();
    for key in ["vertices", "faces", "feature_edges", "bbox_diagonal"] {
        assert_eq!(number(&from_text, key), number(&from_bytes, key), "{key}");
    }
}

#[wasm_bindgen_test]
fn a_larger_feature_angle_finds_no_creases_on_the_cube() {
    let info = mesh_info_js(JsValue::from_str(CUBE_OBJ), options(&[("featureAngle", 95.0.into())])).unwrap();
    assert_eq!(number(&info, "feature_edges"), 0.0);
}

#[wasm_bindgen_test]
fn user_features_replace_detected_ones() {
    // One cube edge (vertices 0 and 1) as the only sharp edge.
    let opts = options(&[("features", "0 1\n".into()), ("replaceFeatures", true.into())]);
    let info = mesh_info_js(JsValue::from_str(CUBE_OBJ), opts).unwrap();
    assert_eq!(number(&info, "feature_edges"), 1.0);
}

#[wasm_bindgen_test]
fn non_manifold_input_throws_non_manifold_edge() {
    let thrown = mesh_info_js(JsValue::from_str(FIN_OBJ), JsValue::UNDEFINED).unwrap_err();
    assert_eq!(error_code(thrown), "non_manifold_edge");
}

#[wasm_bindgen_test]
fn random_bytes_throw_parse_error() {
    let bytes = Uint8Array::from(&garbage(1001)[..]);
    let thrown = mesh_info_js(bytes.into(), JsValue::UNDEFINED).unwrap_err();
    assert_eq!(error_code(thrown), "parse_error");
}

#[wasm_bindgen_test]
fn bad_options_throw_invalid_option() {
    let cube = || JsValue::from_str(CUBE_OBJ);
    let cases = [
        options(&[("featureAngel", 30.0.into())]),
        options(&[("featureAngle", "30".into())]),
        options(&[("featureAngle", 200.0.into())]),
        options(&[("format", "gltf".into())]),
        options(&[("minCurveEdges", 1.5.into())]),
        options(&[("features", "0 x\n".into())]),
        JsValue::from_str("featureAngle=30"),
        Array::new().into(),
    ];
    for case in cases {
        let thrown = mesh_info_js(cube(), case.clone()).unwrap_err();
        assert_eq!(error_code(thrown), "invalid_option", "options {case:?}");
    }
    let thrown = mesh_info_js(JsValue::from_f64(3.0), JsValue::UNDEFINED).unwrap_err();
    assert_eq!(error_code(thrown), "invalid_option", "a number is not a file");
}

#[wasm_bindgen_test]
fn load_mesh_arrays_match_the_counts() {
    let view = load_mesh_js(JsValue::from_str(CUBE_OBJ), JsValue::NULL).unwrap();
    let info = view.info().unwrap();
    let (v, f) = (number(&info, "vertices") as usize, number(&info, "faces") as usize);
    let positions = view.positions();
    let triangles = view.triangles();
    let feature_edges = view.feature_edges();
    assert_eq!(positions.len(), 3 * v);
    assert_eq!(triangles.len(), 3 * f);
    assert!(
        triangles.iter().all(|&i| (i as usize) < v),
        "triangle indices are vertex indices"
    );
    assert_eq!(feature_edges.len(), 2 * number(&info, "feature_edges") as usize);
    assert_eq!(view.corners().len(), number(&info, "feature_corners") as usize);
    // Every cube crease joins two vertices that differ in exactly one coordinate.
    for pair in feature_edges.chunks(2) {
        let [a, b] = [pair[0] as usize, pair[1] as usize];
        let differing = (0..3).filter(|&k| positions[3 * a + k] != positions[3 * b + k]).count();
        assert_eq!(differing, 1, "edge {a}–{b} is an edge of the cube, not a diagonal");
    }
}

#[wasm_bindgen_test]
fn repair_accepts_what_plain_loading_rejects() {
    // The cube with one face listed twice: a duplicate face.
    let doubled = format!("{CUBE_OBJ}f 1 4 3\n");
    let thrown = mesh_info_js(JsValue::from_str(&doubled), JsValue::UNDEFINED).unwrap_err();
    assert!(!error_code(thrown).is_empty());
    let info = mesh_info_js(JsValue::from_str(&doubled), options(&[("repair", true.into())])).unwrap();
    assert_eq!(number(&info, "faces"), 12.0, "the duplicate is dropped");
    let report = get(&info, "repair");
    assert!(report.is_object(), "info has the repair report");
    assert_eq!(number(&report, "dropped_duplicate_faces"), 1.0);
    // Without the option there is no report, as in the CLI.
    let plain = mesh_info_js(JsValue::from_str(CUBE_OBJ), JsValue::UNDEFINED).unwrap();
    assert!(get(&plain, "repair").is_undefined());
}
