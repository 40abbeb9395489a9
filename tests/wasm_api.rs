//! The JavaScript API (`src/wasm`) as JS sees it: plain objects, typed
//! arrays, `Error`s with a `code`.
//!
//! Runs under wasm-bindgen-test-runner, in Node by default and in headless
//! Chromium with `WASM_BINDGEN_USE_BROWSER=1` (see `scripts/test-all.sh`),
//! the same binary both times.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Object, Reflect, Uint8Array};
use ricciquad::wasm::{create_session_js, cross_field_js, load_mesh_js, mesh_info_js, remesh_js, ricci_flow_js};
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
        "weld",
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
    // A session's `input` is the same view, made where the session reads the file.
    let input = create_session_js(JsValue::from_str(CUBE_OBJ), JsValue::NULL).unwrap().input();
    assert_eq!(input.positions(), positions);
    assert_eq!(input.triangles(), triangles);
    assert_eq!(input.feature_edges(), feature_edges);
    assert_eq!(input.corners(), view.corners());
    assert_eq!(number(&input.info().unwrap(), "feature_edges"), number(&info, "feature_edges"));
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

// ---- remesh, crossField, ricciFlow -------------------------------------------

/// A small closed mesh the whole method handles: an icosphere (genus 0,
/// no features), as OBJ text.
fn sphere_obj() -> String {
    let mesh = ricciquad::mesh::shapes::sphere(2);
    ricciquad::io::write_obj(&mesh.positions, &mesh.triangles)
}

#[wasm_bindgen_test]
fn remesh_gives_all_quads_and_artefacts_of_consistent_lengths() {
    let obj = sphere_obj();
    // On the input's own triangles, so that the stage arrays have its counts
    // (and a coarse sphere is not refined to thousands of triangles on a
    // browser test's page thread).
    let opts = options(&[("faces", 200.0.into()), ("retessellate", false.into())]);
    let out = remesh_js(JsValue::from_str(&obj), opts, JsValue::UNDEFINED).unwrap();
    let positions = out.positions();
    let quads = out.quads();
    assert!(!quads.is_empty() && quads.len() % 4 == 0, "quads come in fours");
    assert_eq!(positions.len() % 3, 0);
    let vertices = positions.len() / 3;
    assert!(quads.iter().all(|&i| (i as usize) < vertices), "quad indices are vertex indices");
    assert!(out.polygons().is_empty(), "no face is anything but a quad");
    let report = out.report().unwrap();
    let quad = get(&report, "quad");
    assert_eq!(number(&quad, "non_quads"), 0.0);
    assert_eq!(number(&quad, "quads") as usize, quads.len() / 4);
    for key in ["input", "features", "cross_field", "ricci", "param", "timings_ms"] {
        assert!(get(&report, key).is_object(), "the report has {key}");
    }
    // The OBJ has exactly the arrays' vertices and 4-vertex faces.
    let text = out.to_obj();
    let faces: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
    assert_eq!(faces.len(), quads.len() / 4);
    assert!(faces.iter().all(|l| l.split_whitespace().count() == 5), "every face line has 4 indices");
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), vertices);

    // Stage arrays, by their documented strides.
    let input = ricciquad::mesh::shapes::sphere(2);
    let (v, f) = (input.positions.len(), input.triangles.len());
    assert_eq!(out.input_positions().len(), 3 * v);
    assert_eq!(out.input_triangles().len(), 3 * f);
    assert_eq!(out.cross_glyphs().len(), 12 * f);
    assert_eq!(out.conformal_factor().len(), v);
    assert_eq!(out.uv().len(), 6 * f);
    assert_eq!(out.layout_triangles().len(), 3 * f);
    let layout_vertices = out.layout_positions().len() / 2;
    assert!(layout_vertices >= v, "the cut disk has at least the input's vertices");
    assert!(out.layout_triangles().iter().all(|&i| (i as usize) < layout_vertices));
    assert_eq!(out.singularities().len(), out.singularity_indices().len());
    // Poincaré–Hopf on a sphere: the quarter indices sum to 4χ = 8.
    assert_eq!(out.singularity_indices().iter().sum::<i32>(), 8);
    assert_eq!(out.cut_edges().len() % 2, 0);
    assert!(!out.cut_edges().is_empty(), "cones need a cut");
    assert!(!out.ricci_residuals().is_empty());
    assert_eq!(out.ricci_residuals().len(), out.ricci_times_ms().len());
    assert!(out.cg_ricci_start().is_empty(), "no CG comparison unless asked");
    let offsets = out.motorcycle_offsets();
    assert_eq!(offsets[0], 0);
    assert_eq!(*offsets.last().unwrap() as usize, out.motorcycle_points().len() / 3);
    assert!(offsets.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(out.quad_patch().len(), quads.len() / 4);
    assert!(out.quad_patch().iter().all(|&p| p < out.patch_count()));
    assert_eq!(out.quad_scaled_jacobian().len(), quads.len() / 4);
    assert!(out.quad_scaled_jacobian().iter().all(|j| (-1.0..=1.0001).contains(j)));
    assert_eq!(out.quad_irregular().len(), out.quad_irregular_valence().len());
    assert!(out.quad_irregular_valence().iter().all(|&k| k != 4));
}

/// Stage 0 runs by default: reported per component, timed, the stage
/// arrays are its triangles, and the quads are still all quads;
/// `retessellate: false` turns it off.
#[wasm_bindgen_test]
fn remesh_with_the_retessellation_reports_the_stage() {
    // A cube: flat faces need no curvature refinement, so the run stays
    // short (a browser test runs on the page's thread).
    let cube = ricciquad::mesh::shapes::cube(4);
    let obj = ricciquad::io::write_obj(&cube.positions, &cube.triangles);
    let out = remesh_js(JsValue::from_str(&obj), options(&[("faces", 200.0.into())]), JsValue::UNDEFINED).unwrap();
    assert!(out.polygons().is_empty() && !out.quads().is_empty());
    let report = out.report().unwrap();
    let component = Reflect::get(&get(&report, "components"), &JsValue::from_f64(0.0)).unwrap();
    let stage = get(&component, "retessellation");
    assert!(stage.is_object(), "stage 0 is reported");
    assert!(number(&stage, "triangles_after") > 0.0 && number(&stage, "min_angle_after") > 0.0);
    assert!(number(&get(&report, "timings_ms"), "retessellation") > 0.0);
    assert_eq!(out.input_triangles().len() as f64, 3.0 * number(&stage, "triangles_after"), "the stage mesh is stage 0's");
    let opts = options(&[("faces", 200.0.into()), ("retessellate", false.into())]);
    let off = remesh_js(JsValue::from_str(&obj), opts, JsValue::UNDEFINED).unwrap();
    let report = off.report().unwrap();
    let component = Reflect::get(&get(&report, "components"), &JsValue::from_f64(0.0)).unwrap();
    assert!(get(&component, "retessellation").is_null(), "retessellate: false turns it off");
    assert_eq!(off.input_triangles().len(), cube.triangles.len() * 3, "the input's own triangles");
}

#[wasm_bindgen_test]
fn remesh_reports_progress_per_stage_in_order() {
    let events = Array::new();
    let sink = events.clone();
    let callback = wasm_bindgen::closure::Closure::<dyn FnMut(JsValue)>::new(move |p: JsValue| {
        sink.push(&p);
    });
    let obj = sphere_obj();
    let opts = options(&[("compareCg", true.into()), ("retessellate", false.into())]);
    let out = remesh_js(JsValue::from_str(&obj), opts, callback.as_ref().clone()).unwrap();
    let stages: Vec<String> = events.iter().map(|p| get(&p, "stage").as_string().unwrap()).collect();
    assert_eq!(stages, ["features", "cross_field", "ricci", "param", "extraction", "report"]);
    let fractions: Vec<f64> = events.iter().map(|p| number(&p, "fraction")).collect();
    assert!(fractions.windows(2).all(|w| w[0] < w[1]), "fractions grow: {fractions:?}");
    assert_eq!(*fractions.last().unwrap(), 1.0);
    let ricci = events.get(2);
    assert!(number(&ricci, "residual") < 1e-6, "the Ricci event carries its residual");
    assert!(get(&events.get(0), "residual").is_undefined());
    // compareCg fills both traces of paper Fig. 9.
    assert!(!out.cg_ricci_start().is_empty() && !out.cg_zero_start().is_empty());
    assert_eq!(out.cg_zero_start().len(), out.cg_zero_start_times_ms().len());
}

#[wasm_bindgen_test]
fn remesh_rejects_bad_options_and_bad_callbacks() {
    let obj = sphere_obj();
    let cases = [
        options(&[("face", 100.0.into())]),
        options(&[("faces", 0.0.into())]),
        options(&[("faces", "100".into())]),
        options(&[("edgeLength", (-1.0).into())]),
        options(&[("smallComponents", "keep".into())]),
        options(&[("validate", 1.0.into())]),
        options(&[("refineHausdorff", (-0.01).into())]),
        options(&[("refineHausdorff", 1.5.into())]),
        options(&[("retryCurvatureAlignment", (-0.1).into())]),
        options(&[("retryCurvatureAlignment", f64::INFINITY.into())]),
        options(&[("retryCurvatureAlignment", "0.1".into())]),
        options(&[("retryDensities", 1.0.into())]),
        options(&[("retessellate", "yes".into())]),
    ];
    for case in cases {
        let thrown = remesh_js(JsValue::from_str(&obj), case.clone(), JsValue::UNDEFINED).err().expect("an error");
        assert_eq!(error_code(thrown), "invalid_option", "options {case:?}");
    }
    let thrown = remesh_js(JsValue::from_str(&obj), JsValue::UNDEFINED, JsValue::from_f64(1.0)).err().expect("an error");
    assert_eq!(error_code(thrown), "invalid_option", "onProgress must be a function");
    let thrown = remesh_js(JsValue::from_str(FIN_OBJ), JsValue::UNDEFINED, JsValue::UNDEFINED).err().expect("an error");
    assert_eq!(error_code(thrown), "non_manifold_edge");
    // remesh's own keys are not field options.
    let thrown = cross_field_js(JsValue::from_str(&obj), options(&[("faces", 10.0.into())])).err().expect("an error");
    assert_eq!(error_code(thrown), "invalid_option");
}

/// A quad count far below what the model's cones admit throws
/// `density_too_coarse`, with the count asked for and the one to use
/// (the default sizing's, a quad per input vertex) as numbers.
#[wasm_bindgen_test]
fn a_count_too_coarse_throws_density_too_coarse_with_the_count_to_use() {
    let torus = ricciquad::mesh::shapes::torus(40, 16, 3.0, 1.0);
    let obj = ricciquad::io::write_obj(&torus.positions, &torus.triangles);
    let thrown = remesh_js(JsValue::from_str(&obj), options(&[("faces", 1.0.into())]), JsValue::UNDEFINED)
        .err()
        .expect("an error");
    assert_eq!(number(&thrown, "requested"), 1.0);
    assert_eq!(number(&thrown, "suggested"), torus.positions.len() as f64);
    assert_eq!(error_code(thrown), "density_too_coarse");
}

#[wasm_bindgen_test]
fn cross_field_and_ricci_flow_give_their_stage_arrays() {
    let obj = sphere_obj();
    let f = ricciquad::mesh::shapes::sphere(2).triangles.len();
    let field = cross_field_js(JsValue::from_str(&obj), JsValue::UNDEFINED).unwrap();
    assert_eq!(field.cross_glyphs().len(), 12 * f);
    let summary = field.summary().unwrap();
    assert_eq!(number(&summary, "index_sum"), 2.0, "Poincaré–Hopf: the indices sum to χ");
    assert!(field.conformal_factor().is_empty(), "no Ricci flow in crossField");

    let ricci = ricci_flow_js(JsValue::from_str(&obj), JsValue::UNDEFINED).unwrap();
    let v = ricci.input_positions().len() / 3;
    assert_eq!(ricci.conformal_factor().len(), v);
    let residuals = ricci.ricci_residuals();
    assert!(residuals.len() >= 2 && residuals.last().unwrap() < &residuals[0], "Newton reduces the residual");
    assert_eq!(number(&ricci.summary().unwrap(), "iterations") as usize + 1, residuals.len().max(1));
}

/// `strokes` as an array of Float64Array or number arrays (flat x y z):
/// taken by `crossField` and `remesh`; a bad shape is `invalid_option`, a
/// point off the surface `stroke_off_surface`.
#[wasm_bindgen_test]
fn strokes_are_taken_as_typed_or_plain_arrays_and_checked() {
    let obj = sphere_obj();
    // The equator of the unit sphere, 1% outside it, once as each kind of array.
    let equator: Vec<f64> = (0..=32)
        .flat_map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 32.0;
            [1.01 * a.cos(), 1.01 * a.sin(), 0.0]
        })
        .collect();
    let plain: Array = equator.iter().map(|&x| JsValue::from_f64(x)).collect();
    let typed = js_sys::Float64Array::from(equator.as_slice());
    let strokes: Array = [JsValue::from(plain), JsValue::from(typed)].into_iter().collect();
    let field = cross_field_js(JsValue::from_str(&obj), options(&[("strokes", strokes.clone().into())])).unwrap();
    assert_eq!(number(&field.summary().unwrap(), "index_sum"), 2.0);
    remesh_js(JsValue::from_str(&obj), options(&[("strokes", strokes.into()), ("faces", 200.0.into())]), JsValue::UNDEFINED)
        .unwrap();

    let one_point: Array = [JsValue::from(js_sys::Float64Array::from(&[1.01, 0.0, 0.0][..]))].into_iter().collect();
    let ragged: Array = [JsValue::from(js_sys::Float64Array::from(&[1.01, 0.0, 0.0, 0.0, 1.01][..]))].into_iter().collect();
    for bad in [JsValue::from_f64(1.0), one_point.into(), ragged.into()] {
        let thrown = cross_field_js(JsValue::from_str(&obj), options(&[("strokes", bad.clone())])).err().expect("an error");
        assert_eq!(error_code(thrown), "invalid_option", "strokes {bad:?}");
    }
    let far: Array = [JsValue::from(js_sys::Float64Array::from(&[1.0, 0.0, 0.0, 2.0, 0.0, 0.0][..]))].into_iter().collect();
    let far = options(&[("strokes", far.into())]);
    let thrown = cross_field_js(JsValue::from_str(&obj), far.clone()).err().expect("an error");
    assert_eq!(error_code(thrown), "stroke_off_surface");
    let thrown = remesh_js(JsValue::from_str(&obj), far, JsValue::UNDEFINED).err().expect("an error");
    assert_eq!(error_code(thrown), "stroke_off_surface");
}

/// `createSession`: a density-only re-run has no field or Ricci time and
/// more quads; `remesh()` without options repeats the last ones; feature
/// edits re-run from the features; `not_an_edge`, `stroke_off_surface`, and
/// the reading options and `strokes` are not `remesh` options of a session.
#[wasm_bindgen_test]
fn a_session_reruns_only_what_changed() {
    let mesh = ricciquad::mesh::shapes::sphere(2);
    let obj = ricciquad::io::write_obj(&mesh.positions, &mesh.triangles);
    let mut session = create_session_js(JsValue::from_str(&obj), JsValue::UNDEFINED).unwrap();
    let ran = |output: &ricciquad::wasm::RemeshOutput, stage: &str| {
        Reflect::has(&get(&output.report().unwrap(), "timings_ms"), &JsValue::from_str(stage)).unwrap()
    };
    let first = session.remesh(options(&[("faces", 200.0.into())]), JsValue::UNDEFINED).unwrap();
    assert!(ran(&first, "features") && ran(&first, "cross_field") && ran(&first, "ricci"));
    let denser = session.remesh(options(&[("faces", 300.0.into())]), JsValue::UNDEFINED).unwrap();
    assert!(!ran(&denser, "features") && !ran(&denser, "cross_field") && !ran(&denser, "ricci"), "density only");
    assert!(ran(&denser, "param") && denser.quads().len() > first.quads().len());
    let again = session.remesh(JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    assert_eq!(again.positions(), denser.positions(), "no options: the last ones");

    let [a, b, _] = mesh.triangles[0];
    let thrown = session.edit_features(&[a, b, 0, 100_000], &[], false).err().expect("an error");
    assert_eq!(error_code(thrown), "not_an_edge");
    session.edit_features(&[a, b], &[], false).unwrap();
    let edited = session.remesh(JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    assert!(ran(&edited, "features"), "an edit re-runs from the features");
    assert_eq!(number(&get(&edited.report().unwrap(), "input"), "feature_edges"), 1.0);
    session.edit_features(&[], &[], true).unwrap();
    let cleared = session.remesh(JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    // Stage 0 re-ran with the features, at this density's length: a fresh run's result.
    let fresh = remesh_js(JsValue::from_str(&obj), options(&[("faces", 300.0.into())]), JsValue::UNDEFINED).unwrap();
    assert_eq!(cleared.positions(), fresh.positions(), "cleared: the fresh result without edits");

    let far: Array = [JsValue::from(js_sys::Float64Array::from(&[0.0, 0.0, 2.0, 0.0, 0.1, 2.0][..]))].into_iter().collect();
    assert_eq!(error_code(session.set_strokes(far.into()).err().expect("an error")), "stroke_off_surface");
    let near: Array = [JsValue::from(js_sys::Float64Array::from(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0][..]))].into_iter().collect();
    session.set_strokes(near.clone().into()).unwrap();
    let stroked = session.remesh(JsValue::UNDEFINED, JsValue::UNDEFINED).unwrap();
    assert!(!ran(&stroked, "features") && ran(&stroked, "cross_field"), "a stroke re-runs from the field");
    for bad in [options(&[("format", "obj".into())]), options(&[("strokes", near.into())])] {
        let thrown = session.remesh(bad, JsValue::UNDEFINED).err().expect("an error");
        assert_eq!(error_code(thrown), "invalid_option");
    }
    let thrown = create_session_js(JsValue::from_str(&obj), options(&[("features", "0 100000\n".into())])).err().expect("an error");
    assert_eq!(error_code(thrown), "not_an_edge");
}
