// The pipeline's thread: a module worker that owns the wasm instance, so the
// page never blocks on a mesh.
//
// Protocol (every message carries the job `id` it belongs to):
//   page → worker  { type: 'run', id, name, bytes: ArrayBuffer, options }
//   worker → page  { type: 'progress', id, stage, elapsedMs }   one per stage, as it starts
//                  { type: 'stage', id, stage, elapsedMs, ...arrays } a stage's result
//                  { type: 'ready', id, version }      once, after the module loaded
//                  { type: 'done', id, elapsedMs }
//                  { type: 'error', id, message, code, panic }
// Stages today: 'wasm' (instantiate), 'input' (read, validate, features).
// Later stages (cross field, Ricci flow, …) post their own 'progress' and
// 'stage' messages in the same way. Typed arrays are transferred, not copied.
//
// A Rust panic traps the instance (WebAssembly.RuntimeError). The worker then
// reports it with `panic: true` and the page replaces the worker, since a
// trapped instance must not be reused.

import init, { loadMesh, takePanicMessage, version } from './pkg/ricciquad.js';

let ready = null;

self.onmessage = async ({ data }) => {
  if (data?.type !== 'run') return;
  const { id, bytes, options } = data;
  const start = performance.now();
  const elapsedMs = () => Math.round(performance.now() - start);
  const progress = (stage) => self.postMessage({ type: 'progress', id, stage, elapsedMs: elapsedMs() });
  try {
    if (!ready) {
      progress('wasm');
      ready = init().catch((error) => {
        ready = null; // let the next run try again
        throw error;
      });
      await ready;
      self.postMessage({ type: 'ready', id, version: version() });
    }
    await ready;

    progress('input');
    const view = loadMesh(new Uint8Array(bytes), options);
    try {
      const result = {
        positions: view.positions,
        triangles: view.triangles,
        featureEdges: view.featureEdges,
        corners: view.corners,
        info: view.info,
      };
      const transfer = [result.positions.buffer, result.triangles.buffer, result.featureEdges.buffer, result.corners.buffer];
      self.postMessage({ type: 'stage', id, stage: 'input', elapsedMs: elapsedMs(), ...result }, transfer);
    } finally {
      view.free();
    }
    self.postMessage({ type: 'done', id, elapsedMs: elapsedMs() });
  } catch (error) {
    self.postMessage({ type: 'error', id, ...describe(error) });
  }
};

/** A structured-clone-safe description of a thrown value. */
function describe(error) {
  if (error instanceof WebAssembly.RuntimeError) {
    let message = null;
    try {
      message = takePanicMessage();
    } catch {
      // The trapped instance may refuse even this; fall back to the trap.
    }
    return { message: message ?? `internal error: ${error.message}`, code: 'internal', panic: true };
  }
  if (error instanceof Error) {
    return { message: error.message, code: error.code ?? 'error', panic: false };
  }
  return { message: String(error), code: 'error', panic: false };
}
