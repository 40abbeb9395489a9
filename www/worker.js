// The pipeline's thread: a module worker that owns the wasm instance, so the
// page never blocks on a mesh.
//
// Protocol (every message carries the job `id` it belongs to; a job is an
// 'open' followed by a 'solve', or a 'solve' alone on the open mesh):
//   page → worker  { type: 'open', id, name, bytes: ArrayBuffer, options, announce }
//                       open a session on the mesh (createSession: read, weld,
//                       detect features) with `options`, the reading options
//                       (format, featureAngle, repair, …); `announce`: post
//                       the mesh as 'input' (false when the page re-opens the
//                       same file on a fresh worker)
//                  { type: 'solve', id, options, edits }
//                       remesh the open mesh with `options`, the remesh
//                       options (faces, retessellate, …), and `edits`, the
//                       page's whole edit state: { added, removed: Uint32Array
//                       vertex pairs of feature edges, strokes: Float64Array[] }
//                       (edits.js)
//   worker → page  { type: 'ready', id, version }          once, after the module loaded
//                  { type: 'progress', id, stage, fraction, elapsedMs, residual? }
//                       `stage` has just finished ('wasm', 'input', then the
//                       pipeline's 'features' … 'report', reused stages too);
//                       posted from inside the wasm call, so the page sees
//                       them while it runs
//                  { type: 'input', id, positions, triangles, featureEdges, corners, info }
//                       the loaded mesh, drawn while the method runs
//                  { type: 'result', id, elapsedMs, arrays: {…}, patchCount, conformalRange, report, obj }
//                       conformalRange: the scale of the Ricci stage's heat map;
//                       report.timings_ms has only the stages that ran
//                  { type: 'error', id, message, code, panic }
// Messages are handled one at a time, in order. Typed arrays are
// transferred, not copied. Cancel = the page terminates this worker and
// starts a new one (wasm cannot be interrupted).
//
// The session (the wasm RemeshSession that the npm package's createSession
// wraps) keeps every stage's result and re-runs a stage only when its inputs
// changed: a new density re-runs the parameterization and extraction, a
// stroke the cross field on, a feature edit everything from the features of
// the component it touches. A solve *sets* the session's edits to the state
// it carries (editFeatures with clear, setStrokes) rather than sending the
// change since the last one: the session then holds exactly the page's
// state whatever history led to it, so undo and redo are just other states.
// The caches are keyed by the edits' values, so an unchanged state re-runs
// nothing and a restored one gives the result it gave before (the same
// inputs; at another density, stage 0 is made at that density's length).
//
// A Rust panic traps the instance (WebAssembly.RuntimeError). The worker then
// reports it with `panic: true` and the page replaces the worker, since a
// trapped instance must not be reused.

import init, { createSession, takePanicMessage, version } from './pkg/ricciquad.js';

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
let session = null;
let failed = 0; // a job whose 'open' failed: its 'solve' is skipped
let queue = Promise.resolve();

self.onmessage = ({ data }) => {
  if (data?.type !== 'open' && data?.type !== 'solve') return;
  queue = queue.then(() => handle(data));
};

async function handle(data) {
  const { id, options } = data;
  if (data.type === 'solve' && failed === id) return;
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
    if (data.type === 'open') {
      progress('wasm');
      session?.free();
      session = null;
      session = createSession(new Uint8Array(data.bytes), options);
      if (data.announce) announce(id, session);
      progress('input');
      return;
    }
    if (!session) throw new Error('no mesh is open');
    applyEdits(session, data.edits);
    const out = session.remesh(options, (p) => {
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
    if (data.type === 'open') failed = id;
    self.postMessage({ type: 'error', id, ...describe(error) });
  }
}

/** Posts the session's mesh as read, for the page's views and the edit tools. */
function announce(id, session) {
  const view = session.input;
  try {
    const mesh = { positions: view.positions, triangles: view.triangles, featureEdges: view.featureEdges, corners: view.corners };
    self.postMessage({ type: 'input', id, ...mesh, info: view.info }, Object.values(mesh).map((a) => a.buffer));
  } finally {
    view.free();
  }
}

/** Sets the session's edits to the page's edit state (see the protocol; missing parts: none). */
function applyEdits(session, { added = EMPTY, removed = EMPTY, strokes = [] } = {}) {
  session.editFeatures(added, removed, true);
  session.setStrokes(strokes);
}

const EMPTY = new Uint32Array(0);

/**
 * A robust scale of |u|: its 98th percentile (a few cone tips would wash the
 * heat map out). Sorting is done here rather than on the page's thread.
 */
function robustRange(u) {
  const sorted = Float32Array.from(u, Math.abs).sort();
  return Math.max(1e-9, sorted[Math.floor(0.98 * (sorted.length - 1))] ?? 0);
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
