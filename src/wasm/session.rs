//! `createSession`: a [`Session`] from JS, so that a page or a script can
//! remesh one mesh again and again (density, feature edits, strokes) and
//! pay only for the stages whose inputs changed.
//!
//! ```js
//! const session = createSession(bytes, { format: 'off' }); // reads, welds, detects features
//! let result = session.remesh({ faces: 3000 });               // every stage
//! result = session.remesh({ faces: 6000 });                   // parameterization and extraction only
//! session.editFeatures(new Uint32Array([i, j]), new Uint32Array(0), false);
//! session.setStrokes([Float64Array.of(x0, y0, z0, x1, y1, z1)]);
//! result = session.remesh();                                  // the last options, from the field on
//! session.free();
//! ```
//!
//! The npm layer (`js/index.js`) wraps this class: `editFeatures({add,
//! remove, clear})` with pairs, `Symbol.dispose`.

use super::errors::{install_panic_hook, to_js_error};
use super::options::{parse_strokes, MeshOptions, RemeshJsOptions};
use super::remesh::{pipeline_options, progress_callback, run_with_progress, RemeshOutput};
use super::{load, mesh_view, MeshView};
use crate::features::FeatureOptions;
use crate::pipeline::{RemeshOptions, Session};
use crate::repair::{RepairReport, WeldReport};
use wasm_bindgen::prelude::*;

/// A loaded mesh with its cached stage results (see the module docs).
/// Owns wasm memory: call `free()` when done.
#[wasm_bindgen]
pub struct RemeshSession {
    session: Session,
    /// The feature options of `createSession` (angle, minimum curve, user edges).
    features: FeatureOptions,
    weld: WeldReport,
    repair: Option<RepairReport>,
    /// The options of the last successful `remesh`, for a call without any.
    last: Option<RemeshOptions>,
    /// The mesh as read, for drawing: made once here, where the file is read.
    input: MeshView,
}

/// Reads, validates and welds a mesh file, detects its features (checking
/// the `features` edges) and returns a session on it. Takes the options of
/// `meshInfo`.
///
/// # Errors
/// As `meshInfo`.
#[wasm_bindgen(js_name = createSession)]
pub fn create_session_js(
    #[wasm_bindgen(unchecked_param_type = "Uint8Array | ArrayBuffer | string")] input: JsValue,
    #[wasm_bindgen(unchecked_param_type = "MeshOptions")] options: JsValue,
) -> Result<RemeshSession, JsValue> {
    install_panic_hook();
    let mesh_options = MeshOptions::from_js(&options).map_err(to_js_error)?;
    let loaded = load(&input, &mesh_options).map_err(to_js_error)?;
    let view = mesh_view(&loaded);
    Ok(RemeshSession {
        input: view,
        session: Session::new(loaded.mesh),
        features: mesh_options.features,
        weld: loaded.weld,
        repair: loaded.repair,
        last: None,
    })
}

#[wasm_bindgen]
impl RemeshSession {
    /// The mesh as read and welded, with its detected features and summary,
    /// as `loadMesh` gives it: the vertex ids `editFeatures` takes. A new
    /// `MeshView` on every call (free it when done).
    #[wasm_bindgen(getter)]
    pub fn input(&self) -> MeshView {
        self.input.clone()
    }

    /// Remeshes with `options` (those of `remesh` without the mesh options
    /// and without `strokes`; `undefined`: the last call's options, or the
    /// defaults), from the first stage whose inputs changed.
    ///
    /// # Errors
    /// As `remesh`.
    pub fn remesh(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "RemeshOptions")] options: JsValue,
        #[wasm_bindgen(js_name = onProgress, unchecked_param_type = "(p: RemeshProgress) => void")] on_progress: JsValue,
    ) -> Result<RemeshOutput, JsValue> {
        install_panic_hook();
        let callback = progress_callback(&on_progress)?;
        let options = match (&self.last, options.is_undefined() || options.is_null()) {
            (Some(last), true) => last.clone(),
            _ => {
                let js = RemeshJsOptions::from_js_session(&options).map_err(to_js_error)?;
                RemeshOptions { features: self.features.clone(), ..pipeline_options(&js) }
            }
        };
        let session = &mut self.session;
        let output = run_with_progress(callback.as_ref(), self.weld.clone(), self.repair.clone(), |progress| {
            session.remesh_with_progress(&options, progress)
        })?;
        self.last = Some(options);
        Ok(output)
    }

    /// Feature edits as flat input vertex-index pairs (`i j` per edge):
    /// `clear` forgets earlier edits first, then `add` become features and
    /// `remove` stop being ones (boundary edges always stay features).
    ///
    /// # Errors
    /// `code: "not_an_edge"` naming the first pair that is not an edge of
    /// the input (nothing is applied); `"invalid_option"` for an odd length.
    #[wasm_bindgen(js_name = editFeatures)]
    pub fn edit_features(&mut self, add: &[u32], remove: &[u32], clear: bool) -> Result<(), JsValue> {
        install_panic_hook();
        let pairs = |name: &str, flat: &[u32]| -> Result<Vec<[u32; 2]>, JsValue> {
            if !flat.len().is_multiple_of(2) {
                let message = format!("{} indices, not i j per edge", flat.len());
                return Err(to_js_error(crate::Error::invalid_option(name, message)));
            }
            Ok(flat.chunks_exact(2).map(|c| [c[0], c[1]]).collect())
        };
        let (add, remove) = (pairs("add", add)?, pairs("remove", remove)?);
        let before = self.session.feature_edits();
        if clear {
            self.session.clear_feature_edits();
        }
        self.session.edit_features(&add, &remove).map_err(|error| {
            // A bad pair changes nothing: the cleared edits come back (they were edges).
            self.session.clear_feature_edits();
            let _ = self.session.edit_features(&before.0, &before.1);
            to_js_error(error)
        })
    }

    /// Sets the orientation strokes (replacing earlier ones; `[]`: none),
    /// each a `Float64Array` or `number[]` of x y z per point.
    ///
    /// # Errors
    /// `code: "invalid_option"` for a malformed stroke, `"stroke_off_surface"`
    /// for a point farther than 5% of the bounding-box diagonal from the
    /// surface; the strokes are then unchanged.
    #[wasm_bindgen(js_name = setStrokes)]
    pub fn set_strokes(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "(Float64Array | number[])[]")] strokes: JsValue,
    ) -> Result<(), JsValue> {
        install_panic_hook();
        let strokes = parse_strokes(&strokes).map_err(to_js_error)?;
        self.session.set_strokes(strokes).map_err(to_js_error)
    }
}
