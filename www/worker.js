// The pipeline's thread: a module worker that owns the wasm instance, so the
// page never blocks on a mesh.
//
// Protocol (every message carries the job `id` it belongs to; a job is an
// 'open' followed by a 'solve', or a 'solve' alone on the open mesh):
//   page → worker  { type: 'open', id, name, bytes: ArrayBuffer, options, announce }
//                       read the mesh and detect its features (a Session);
//                       `announce`: post it as 'input' (false when the page
//                       re-opens the same file on a fresh worker)
//                  { type: 'solve', id, options, edits }
//                       remesh the open mesh with `options` and the page's
//                       edits: { added, removed: Uint32Array vertex pairs of
//                       feature edges, strokes: Float64Array[] } (edits.js)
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
// Messages are handled one at a time, in order. Typed arrays are
// transferred, not copied. Cancel = the page terminates this worker and
// starts a new one (wasm cannot be interrupted).
//
// Session is the one place the edits meet the wasm API: today `loadMesh`
// and a full `remesh` with `features` (the edited set as text) and
// `replaceFeatures`, and `strokes`; a session API (createSession,
// session.editFeatures / setStrokes / remesh) can replace its body alone.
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
      session = null;
      session = new Session(new Uint8Array(data.bytes), options);
      if (data.announce) {
        const mesh = session.mesh;
        self.postMessage({ type: 'input', id, ...mesh, info: session.info }, Object.values(mesh).map((a) => a.buffer));
      }
      session.mesh = null; // moved to the page
      progress('input');
      return;
    }
    if (!session) throw new Error('no mesh is open');
    session.setEdits(data.edits);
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

/**
 * One input mesh and the page's edits of it. The mesh is read once (for
 * the page's views and the detected features the edits are relative to);
 * every solve runs the whole method on the file's bytes with the edits as
 * options. The options that say how the file is read are the open's.
 */
class Session {
  constructor(bytes, options = {}) {
    this.bytes = bytes;
    this.meshOptions = meshOptionsOf(options);
    const view = loadMesh(bytes, this.meshOptions);
    try {
      this.mesh = { positions: view.positions, triangles: view.triangles, featureEdges: view.featureEdges, corners: view.corners };
      this.info = view.info;
    } finally {
      view.free();
    }
    this.vertexCount = this.mesh.positions.length / 3;
    this.detected = this.mesh.featureEdges.slice();
    this.editOptions = {};
  }

  /** The page's edits (see the protocol); null or empty: none. */
  setEdits({ added = [], removed = [], strokes = [] } = {}) {
    const options = {};
    if (added.length || removed.length) {
      const n = this.vertexCount;
      const key = (a, b) => (a < b ? a * n + b : b * n + a);
      const drop = new Set();
      for (let i = 0; i + 1 < removed.length; i += 2) drop.add(key(removed[i], removed[i + 1]));
      const keys = new Set();
      for (let i = 0; i + 1 < this.detected.length; i += 2) {
        const k = key(this.detected[i], this.detected[i + 1]);
        if (!drop.has(k)) keys.add(k);
      }
      for (let i = 0; i + 1 < added.length; i += 2) keys.add(key(added[i], added[i + 1]));
      const lines = [...keys].sort((a, b) => a - b).map((k) => `${Math.floor(k / n)} ${k % n}`);
      // No edges left: still replace the detected ones (boundaries stay features).
      options.features = lines.length ? `${lines.join('\n')}\n` : '# none\n';
      options.replaceFeatures = true;
    }
    if (strokes.length) options.strokes = strokes;
    this.editOptions = options;
  }

  remesh(options, onProgress) {
    return remesh(this.bytes, { ...options, ...this.meshOptions, ...this.editOptions }, onProgress);
  }
}

/**
 * A robust scale of |u|: its 98th percentile (a few cone tips would wash the
 * heat map out). Sorting is done here rather than on the page's thread.
 */
function robustRange(u) {
  const sorted = Float32Array.from(u, Math.abs).sort();
  return Math.max(1e-9, sorted[Math.floor(0.98 * (sorted.length - 1))] ?? 0);
}

/** The options of reading the mesh and detecting its features (what `loadMesh` takes). */
function meshOptionsOf(options = {}) {
  const meshKeys = ['format', 'featureAngle', 'minCurveEdges', 'repair', 'weldTolerance'];
  return Object.fromEntries(Object.entries(options).filter(([k]) => meshKeys.includes(k)));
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
