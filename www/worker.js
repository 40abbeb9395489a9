// The pipeline's thread: a module worker that owns the wasm instance, so the
// page never blocks on a mesh.
//
// Protocol (every message carries the job `id` it belongs to):
//   page → worker  { type: 'run', id, name, bytes: ArrayBuffer, options }
//   worker → page  { type: 'ready', id, version }          once, after the module loaded
//                  { type: 'progress', id, stage, fraction, elapsedMs, residual? }
//                       `stage` has just finished ('wasm', 'input', then the
//                       pipeline's 'features' … 'report'); posted from inside
//                       the wasm call, so the page sees them while it runs
//                  { type: 'input', id, positions, triangles, featureEdges, corners, info }
//                       the loaded mesh, drawn while the method runs
//                  { type: 'result', id, elapsedMs, arrays: {…}, patchCount, conformalRange, report, obj }
//                       conformalRange: the scale of the Ricci stage's heat map
//                  { type: 'error', id, message, code, panic }
// Typed arrays are transferred, not copied. Cancel = the page terminates
// this worker and starts a new one (wasm cannot be interrupted).
//
// A Rust panic traps the instance (WebAssembly.RuntimeError). The worker then
// reports it with `panic: true` and the page replaces the worker, since a
// trapped instance must not be reused.

import init, { loadMesh, remesh, takePanicMessage, version } from './pkg/ricciquad.js';

/** The RemeshOutput getters the page draws (names as in the wasm API). */
const ARRAYS = [
  'positions', 'quads', 'polygons', 'polygonOffsets',
  'inputPositions', 'inputTriangles', 'featureEdges', 'corners',
  'crossGlyphs', 'singularities', 'singularityIndices',
  'conformalFactor', 'ricciResiduals', 'ricciTimesMs',
  'cutEdges', 'layoutPositions', 'layoutTriangles',
  'uv', 'uvFeatureSegments',
  'cgRicciStart', 'cgRicciStartTimesMs', 'cgZeroStart', 'cgZeroStartTimesMs',
  'motorcyclePoints', 'motorcycleOffsets', 'motorcycleEdges', 'quadPatch',
  'quadIrregular', 'quadIrregularValence', 'quadScaledJacobian',
];

let ready = null;

self.onmessage = async ({ data }) => {
  if (data?.type !== 'run') return;
  const { id, bytes, options } = data;
  const start = performance.now();
  const elapsedMs = () => Math.round(performance.now() - start);
  const progress = (stage, extra = {}) =>
    self.postMessage({ type: 'progress', id, stage, fraction: 0, elapsedMs: elapsedMs(), ...extra });
  try {
    if (!ready) {
      ready = init().catch((error) => {
        ready = null; // let the next run try again
        throw error;
      });
      await ready;
      self.postMessage({ type: 'ready', id, version: version() });
    }
    await ready;
    progress('wasm');

    const input = new Uint8Array(bytes);
    const { remeshOptions, meshOptions } = splitOptions(options);
    const view = loadMesh(input, meshOptions);
    try {
      const mesh = { positions: view.positions, triangles: view.triangles, featureEdges: view.featureEdges, corners: view.corners };
      self.postMessage({ type: 'input', id, ...mesh, info: view.info }, Object.values(mesh).map((a) => a.buffer));
    } finally {
      view.free();
    }
    progress('input');

    const out = remesh(input, remeshOptions, (p) => {
      self.postMessage({ type: 'progress', id, ...p, elapsedMs: elapsedMs() });
    });
    try {
      const arrays = {};
      for (const name of ARRAYS) arrays[name] = out[name];
      const message = {
        type: 'result',
        id,
        elapsedMs: elapsedMs(),
        arrays,
        patchCount: out.patchCount,
        conformalRange: robustRange(arrays.conformalFactor),
        report: out.report,
        obj: out.toOBJ(),
      };
      self.postMessage(message, Object.values(arrays).map((a) => a.buffer));
    } finally {
      out.free();
    }
  } catch (error) {
    self.postMessage({ type: 'error', id, ...describe(error) });
  }
};

/**
 * A robust scale of |u|: its 98th percentile (a few cone tips would wash the
 * heat map out). Sorting is done here rather than on the page's thread.
 */
function robustRange(u) {
  const sorted = Float32Array.from(u, Math.abs).sort();
  return Math.max(1e-9, sorted[Math.floor(0.98 * (sorted.length - 1))] ?? 0);
}

/** `loadMesh` takes only the mesh options; `remesh` takes them all. */
function splitOptions(options = {}) {
  const meshKeys = ['format', 'featureAngle', 'features', 'replaceFeatures', 'minCurveEdges', 'repair'];
  const meshOptions = Object.fromEntries(Object.entries(options).filter(([k]) => meshKeys.includes(k)));
  return { remeshOptions: options, meshOptions };
}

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
