//! Wall-clock milliseconds that also work in the browser, where
//! `std::time::Instant::now` panics on `wasm32-unknown-unknown` (WASI has a
//! clock, so only the browser target goes through `js_sys`).

/// A started stopwatch.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stopwatch {
    #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
    start: std::time::Instant,
    #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
    start: f64,
}

impl Stopwatch {
    pub(crate) fn start() -> Self {
        #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
        {
            Stopwatch { start: std::time::Instant::now() }
        }
        #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
        {
            Stopwatch { start: js_sys::Date::now() }
        }
    }

    /// Milliseconds since [`Stopwatch::start`].
    pub(crate) fn elapsed_ms(&self) -> f64 {
        #[cfg(not(all(target_arch = "wasm32", target_os = "unknown")))]
        {
            self.start.elapsed().as_secs_f64() * 1e3
        }
        #[cfg(all(target_arch = "wasm32", target_os = "unknown"))]
        {
            js_sys::Date::now() - self.start
        }
    }
}
