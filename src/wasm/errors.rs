//! Crate errors and panics as JS `Error`s.
//!
//! wasm32-unknown-unknown aborts on panic: the instance traps with
//! `WebAssembly.RuntimeError: unreachable` and the panic message would be
//! lost. The hook below keeps the message (and logs it to the console) so the
//! worker can report what went wrong before replacing the broken instance.

use std::sync::{Mutex, Once};
use wasm_bindgen::prelude::*;

/// The message of the most recent panic, until taken.
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Installs the panic hook once; every export calls this first.
pub(super) fn install_panic_hook() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        // Chained, so a host's own hook (a test harness's) still runs.
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let message = format!("internal error (a bug; please file an issue): {info}");
            web_sys::console::error_1(&JsValue::from_str(&message));
            if let Ok(mut slot) = LAST_PANIC.lock() {
                *slot = Some(message);
            }
            previous(info);
        }));
    });
}

/// Returns and clears the message of the last Rust panic, or `undefined`.
///
/// Call it after catching a `WebAssembly.RuntimeError` from this module; the
/// instance that panicked should then be discarded.
#[wasm_bindgen(js_name = takePanicMessage)]
pub fn take_panic_message() -> Option<String> {
    LAST_PANIC.lock().ok().and_then(|mut slot| slot.take())
}

/// A JS `Error` with the crate error's message and a `code` property.
pub(super) fn to_js_error(error: crate::Error) -> JsValue {
    let js = js_sys::Error::new(&error.to_string());
    // Setting a property on a fresh Error object cannot fail.
    let _ = js_sys::Reflect::set(&js, &JsValue::from_str("code"), &JsValue::from_str(error.code()));
    if let crate::Error::DensityTooCoarse { requested, suggested, .. } = error {
        // The count to try instead, for a caller that wants to act on it.
        let _ = js_sys::Reflect::set(&js, &JsValue::from_str("requested"), &JsValue::from(requested as f64));
        let _ = js_sys::Reflect::set(&js, &JsValue::from_str("suggested"), &JsValue::from(suggested as f64));
    }
    js.into()
}
