// The environment-independent part of the package: option checking, input
// conversion and the result wrapper. `node.js` and `browser.js` bind it to
// the wasm-bindgen glue (`../dist/ricciquad.js`, built with `--target web`,
// which runs unchanged in Node once given the module's bytes).
//
// Why check options here when the wasm checks them too: the JS checks name
// the option, its expected type and range in the same words as index.d.ts,
// and they run before any input is copied into wasm memory.

/** Known formats, as the wasm readers name them. */
const FORMATS = ['obj', 'off', 'stl', 'ply'];

/**
 * Every option of `remesh`: its check and whether the wasm build passed in
 * takes it. Keys are the camelCase of the command line's flags.
 */
const OPTION_CHECKS = {
  format: oneOf(FORMATS),
  featureAngle: number({ min: 0, max: 180, exclusive: true, unit: 'degrees' }),
  features: string(),
  replaceFeatures: boolean(),
  minCurveEdges: integer({ min: 0 }),
  repair: boolean(),
  weldTolerance: number({ min: 0, max: 1, exclusive: true, exclusiveMin: false, unit: 'of the bounding-box diagonal' }),
  faces: integer({ min: 1 }),
  edgeLength: number({ min: 0, exclusiveMin: true, unit: 'model units' }),
  curvatureAlignment: number({ min: 0 }),
  strokes: strokes(),
  minComponentFaces: integer({ min: 0 }),
  smallComponents: oneOf(['drop', 'copy']),
  refineHausdorff: number({ min: 0, max: 1, exclusive: true, exclusiveMin: false, unit: 'of the bounding-box diagonal' }),
  gridDeviation: number({ min: 0, max: 1, exclusive: true, exclusiveMin: false, unit: 'of the bounding-box diagonal' }),
  retryCurvatureAlignment: number({ min: 0 }),
  retryDensities: boolean(),
  retessellate: boolean(),
  validate: boolean(),
  compareCg: boolean(),
};

/** The keys of `meshInfo` options (a subset of the remesh ones), also those of `createSession`. */
const INFO_KEYS = ['format', 'featureAngle', 'features', 'replaceFeatures', 'minCurveEdges', 'repair', 'weldTolerance'];

/**
 * The keys of a session's `remesh`: those of `remesh` without the reading
 * ones (given to `createSession`) and without `strokes` (`setStrokes`).
 */
const SESSION_KEYS = Object.keys(OPTION_CHECKS).filter((key) => !INFO_KEYS.includes(key) && key !== 'strokes');

/**
 * An `Error` of the same shape as the wasm's: `code` "invalid_option" and
 * `option` naming the key. `Kind` is TypeError for a wrong type, RangeError
 * for a value out of range, Error otherwise.
 */
export function optionError(option, message, Kind = Error) {
  const error = new Kind(`ricciquad: invalid option ${option}: ${message}`);
  error.code = 'invalid_option';
  error.option = option;
  return error;
}

/** A short description of a value's type, for messages. */
function typeName(value) {
  if (value === null) return 'null';
  if (Array.isArray(value)) return 'an array';
  if (ArrayBuffer.isView(value)) return value.constructor.name;
  return typeof value;
}

function oneOf(values) {
  return (key, value) => {
    if (typeof value !== 'string') throw optionError(key, `expected a string, got ${typeName(value)}`, TypeError);
    if (!values.includes(value)) throw optionError(key, `expected one of ${values.join(', ')}, got ${JSON.stringify(value)}`, RangeError);
  };
}

function string() {
  return (key, value) => {
    if (typeof value !== 'string') throw optionError(key, `expected a string, got ${typeName(value)}`, TypeError);
  };
}

function boolean() {
  return (key, value) => {
    if (typeof value !== 'boolean') throw optionError(key, `expected a boolean, got ${typeName(value)}`, TypeError);
  };
}

function number({ min = -Infinity, max = Infinity, exclusive = false, exclusiveMin = exclusive, unit = '' } = {}) {
  return (key, value) => {
    if (typeof value !== 'number') throw optionError(key, `expected a number, got ${typeName(value)}`, TypeError);
    const low = exclusiveMin ? value > min : value >= min;
    const high = exclusive ? value < max : value <= max;
    if (!Number.isFinite(value) || !low || !high) {
      const range = `${exclusiveMin ? '(' : '['}${min}, ${max === Infinity ? '∞)' : `${max}${exclusive ? ')' : ']'}`}`;
      throw optionError(key, `must be in ${range}${unit ? ` ${unit}` : ''}, got ${value}`, RangeError);
    }
  };
}

function integer({ min }) {
  return (key, value) => {
    if (typeof value !== 'number') throw optionError(key, `expected a number, got ${typeName(value)}`, TypeError);
    if (!Number.isInteger(value) || value < min || value > 0xffffffff) {
      throw optionError(key, `expected an integer ≥ ${min}, got ${value}`, RangeError);
    }
  };
}

/** Polylines as flat x y z: an array of Float64Array or number[], ≥ 2 finite points each. */
function strokes() {
  return (key, value) => {
    if (!Array.isArray(value)) throw optionError(key, `expected an array of polylines, got ${typeName(value)}`, TypeError);
    value.forEach((stroke, s) => {
      if (!(stroke instanceof Float64Array) && !Array.isArray(stroke)) {
        throw optionError(key, `stroke ${s}: expected a Float64Array or an array of numbers, got ${typeName(stroke)}`, TypeError);
      }
      if (stroke.length % 3 !== 0 || stroke.length < 6) {
        throw optionError(key, `stroke ${s}: ${stroke.length} numbers, expected x y z for at least 2 points`, RangeError);
      }
      for (let i = 0; i < stroke.length; i++) {
        if (typeof stroke[i] !== 'number') throw optionError(key, `stroke ${s}, value ${i}: expected a number, got ${typeName(stroke[i])}`, TypeError);
        if (!Number.isFinite(stroke[i])) throw optionError(key, `stroke ${s}, point ${Math.floor(i / 3)}: non-finite coordinate`, RangeError);
      }
    });
  };
}

/**
 * Checks an options object against `keys` and returns a clean copy without
 * `undefined`/`null` entries (which mean "default", as in the wasm).
 */
export function checkOptions(options, keys = Object.keys(OPTION_CHECKS)) {
  if (options === undefined || options === null) return {};
  if (typeof options !== 'object' || Array.isArray(options) || ArrayBuffer.isView(options)) {
    throw optionError('options', `expected an object, got ${typeName(options)}`, TypeError);
  }
  const clean = {};
  for (const [key, value] of Object.entries(options)) {
    if (!keys.includes(key)) {
      throw optionError(key, `unknown option (known: ${keys.join(', ')})`);
    }
    if (value === undefined || value === null) continue;
    OPTION_CHECKS[key](key, value);
    clean[key] = value;
  }
  return clean;
}

/** Checks `meshInfo` options. */
export function checkInfoOptions(options) {
  return checkOptions(options, INFO_KEYS);
}

/**
 * Turns any accepted input into what the wasm takes (a string or a
 * Uint8Array) and the options to use with it. `{positions, indices}` is
 * written as OFF text here rather than passed as arrays: the wasm surface
 * stays one entry point per operation, and the OFF reader validates the
 * mesh exactly as it validates a file.
 */
export function normalizeInput(input, options) {
  if (typeof input === 'string') return { data: input, options };
  if (input instanceof Uint8Array) return { data: input, options };
  if (input instanceof ArrayBuffer || (typeof SharedArrayBuffer !== 'undefined' && input instanceof SharedArrayBuffer)) {
    return { data: new Uint8Array(input), options };
  }
  if (ArrayBuffer.isView(input)) {
    return { data: new Uint8Array(input.buffer, input.byteOffset, input.byteLength), options };
  }
  if (input !== null && typeof input === 'object' && 'positions' in input) {
    if (options.format !== undefined && options.format !== 'off') {
      throw optionError('format', `a {positions, indices} input is triangles, not ${JSON.stringify(options.format)}; leave format out`);
    }
    return { data: arraysToOFF(input), options: { ...options, format: 'off' } };
  }
  throw optionError(
    'input',
    `expected OBJ text (string), file bytes (Uint8Array or ArrayBuffer) or {positions, indices} typed arrays, got ${typeName(input)}`,
    TypeError,
  );
}

/** True for an array-like of numbers: a typed array or a plain array. */
function isNumberArray(value) {
  return (ArrayBuffer.isView(value) && !(value instanceof DataView)) || Array.isArray(value);
}

/**
 * `{positions, indices}` (3 coordinates per vertex, 3 vertex indices per
 * triangle, 0-based) as OFF text. Coordinates are written with
 * `String(x)`, the shortest text that reads back to the same double, so no
 * precision is lost (a Float32Array's values are exact doubles too).
 */
export function arraysToOFF({ positions, indices }) {
  if (!isNumberArray(positions)) throw optionError('input.positions', `expected a Float32Array, Float64Array or number array, got ${typeName(positions)}`, TypeError);
  if (!isNumberArray(indices)) throw optionError('input.indices', `expected a Uint32Array or number array, got ${typeName(indices)}`, TypeError);
  if (positions.length % 3 !== 0) throw optionError('input.positions', `length ${positions.length} is not a multiple of 3 (x y z per vertex)`, RangeError);
  if (indices.length % 3 !== 0) throw optionError('input.indices', `length ${indices.length} is not a multiple of 3 (3 vertices per triangle)`, RangeError);
  const vertices = positions.length / 3;
  const triangles = indices.length / 3;
  const lines = new Array(2 + vertices + triangles);
  lines[0] = 'OFF';
  lines[1] = `${vertices} ${triangles} 0`;
  for (let v = 0; v < vertices; v++) {
    const x = positions[3 * v], y = positions[3 * v + 1], z = positions[3 * v + 2];
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) {
      throw optionError('input.positions', `vertex ${v} has a non-finite coordinate`, RangeError);
    }
    lines[2 + v] = `${x} ${y} ${z}`;
  }
  for (let t = 0; t < triangles; t++) {
    const a = indices[3 * t], b = indices[3 * t + 1], c = indices[3 * t + 2];
    for (const i of [a, b, c]) {
      if (!Number.isInteger(i) || i < 0 || i >= vertices) {
        throw optionError('input.indices', `triangle ${t} refers to vertex ${i}, but there are ${vertices} vertices`, RangeError);
      }
    }
    lines[2 + vertices + t] = `3 ${a} ${b} ${c}`;
  }
  return lines.join('\n') + '\n';
}

/**
 * Wavefront OBJ text of a quad mesh: one `v` line per vertex, one 1-based
 * `f` line per quad, then one per other polygon (`polygons` split by
 * `polygonOffsets`), as the wasm's `toOBJ` orders them. Used where only the
 * arrays exist (a result that came back from a worker, or after `free()`).
 */
export function quadsToOBJ(positions, quads, polygons = EMPTY, polygonOffsets = EMPTY) {
  const lines = [];
  for (let v = 0; v < positions.length; v += 3) lines.push(`v ${positions[v]} ${positions[v + 1]} ${positions[v + 2]}`);
  for (let q = 0; q < quads.length; q += 4) lines.push(`f ${quads[q] + 1} ${quads[q + 1] + 1} ${quads[q + 2] + 1} ${quads[q + 3] + 1}`);
  for (let k = 0; k + 1 < polygonOffsets.length; k++) {
    const corners = Array.from(polygons.subarray(polygonOffsets[k], polygonOffsets[k + 1]), (i) => i + 1);
    lines.push(`f ${corners.join(' ')}`);
  }
  return lines.join('\n') + '\n';
}

const EMPTY = new Uint32Array(0);

/** The arrays and report of a wasm `RemeshOutput`, copied out of wasm memory once. */
export function readOutput(raw) {
  return {
    positions: raw.positions,
    quads: raw.quads,
    polygons: raw.polygons ?? EMPTY,
    polygonOffsets: raw.polygonOffsets ?? EMPTY,
    report: raw.report,
  };
}

/** `Symbol.dispose` where the runtime has it (Node ≥ 20, recent browsers). */
const DISPOSE = typeof Symbol.dispose === 'symbol' ? Symbol.dispose : Symbol.for('Symbol.dispose');

/** Module-private: drops a handle's wasm object when its instance is replaced. */
const DETACH = Symbol('ricciquad.detach');

/** Module-private: a handle's wasm object (null once freed or detached), for its subclass. */
const RAW = Symbol('ricciquad.raw');

/**
 * What `RemeshResult` and `Session` share: a wasm object that `free()` (or
 * `using`) releases, and that is forgotten without freeing when its
 * instance trapped. What was read out of it stays usable.
 */
class WasmHandle {
  #raw;
  constructor(raw) {
    this.#raw = raw;
  }

  get [RAW]() {
    return this.#raw;
  }

  /** Releases the wasm memory; what was copied out of it (arrays, reports, results) stays usable. Idempotent. */
  free() {
    const raw = this.#raw;
    this.#raw = null;
    raw?.free();
  }

  [DISPOSE]() {
    this.free();
  }

  /**
   * Forgets the wasm object without freeing it: its instance trapped and was
   * replaced, so its memory is gone, and freeing the pointer (now or from
   * wasm-bindgen's finalizer) would free memory of the new instance.
   */
  [DETACH]() {
    const raw = this.#raw;
    this.#raw = null;
    raw?.__destroy_into_raw?.();
  }
}

/**
 * The result of `remesh`. `positions`, `quads` and `report` are plain JS
 * copies, read once, so they stay valid after `free()`; `toOBJ()` asks the
 * wasm object while it is alive. `raw` may be null (a worker result, or
 * after `free()` or a trap): then `toOBJ()` writes the text from the arrays.
 */
export class RemeshResult extends WasmHandle {
  constructor(raw, { positions, quads, polygons = EMPTY, polygonOffsets = EMPTY, report }) {
    super(raw);
    /** @type {Float64Array} */
    this.positions = positions;
    /** @type {Uint32Array} */
    this.quads = quads;
    /** @type {Uint32Array} faces that are not quads, flattened */
    this.polygons = polygons;
    /** @type {Uint32Array} polygon k is polygons[offsets[k] .. offsets[k + 1]] */
    this.polygonOffsets = polygonOffsets;
    this.report = report;
  }

  /** Vertices of the quad mesh. */
  get vertexCount() {
    return this.positions.length / 3;
  }

  /** Quads of the quad mesh. */
  get quadCount() {
    return this.quads.length / 4;
  }

  toOBJ() {
    const raw = this[RAW];
    if (raw && typeof raw.toOBJ === 'function') return raw.toOBJ();
    return quadsToOBJ(this.positions, this.quads, this.polygons, this.polygonOffsets);
  }
}

/**
 * Feature edge pairs (`[[i, j], ...]`, 0-based input vertex indices) as the
 * flat Uint32Array the wasm takes.
 */
function flatPairs(key, pairs) {
  if (pairs === undefined || pairs === null) return new Uint32Array(0);
  if (!Array.isArray(pairs)) throw optionError(key, `expected an array of [i, j] vertex pairs, got ${typeName(pairs)}`, TypeError);
  const flat = new Uint32Array(2 * pairs.length);
  pairs.forEach((pair, k) => {
    if (!isNumberArray(pair) || pair.length !== 2) throw optionError(key, `pair ${k}: expected [i, j], got ${typeName(pair)}${pair?.length !== undefined ? ` of length ${pair.length}` : ''}`, TypeError);
    for (const i of pair) {
      if (!Number.isInteger(i) || i < 0 || i > 0xffffffff) throw optionError(key, `pair ${k}: expected vertex indices (integers ≥ 0), got ${i}`, RangeError);
    }
    flat.set(pair, 2 * k);
  });
  return flat;
}

/**
 * A remeshing session (`createSession`): one mesh, read once, remeshed
 * again and again; each `remesh` re-runs only the stages whose inputs
 * changed. Holds wasm memory until `free()` (or `using`).
 */
export class Session extends WasmHandle {
  #run;
  constructor(raw, run) {
    super(raw);
    this.#run = run;
  }

  /** The wasm session, or a clear error once it is gone. */
  #live() {
    const raw = this[RAW];
    if (raw) return raw;
    const error = new Error('ricciquad: this session was freed (or its wasm instance trapped); create a new one');
    error.code = 'session_freed';
    throw error;
  }

  /**
   * Remeshes with `options` (those of `remesh` without the reading ones and
   * `strokes`; omitted: the last call's, or the defaults).
   */
  remesh(options, onProgress) {
    if (onProgress !== undefined && typeof onProgress !== 'function') {
      throw optionError('onProgress', `expected a function, got ${typeName(onProgress)}`, TypeError);
    }
    const checked = options === undefined || options === null ? undefined : checkOptions(options, SESSION_KEYS);
    const callback = onProgress ? (event) => onProgress(progressEvent(event)) : undefined;
    const raw = this.#live();
    return this.#run((wrap) => wrap(raw.remesh(checked, callback)));
  }

  /** `{add, remove}`: `[i, j]` input vertex pairs that become features and that stop being ones; `clear: true` forgets earlier edits first. */
  editFeatures({ add, remove, clear = false } = {}) {
    if (typeof clear !== 'boolean') throw optionError('clear', `expected a boolean, got ${typeName(clear)}`, TypeError);
    const flat = [flatPairs('add', add), flatPairs('remove', remove)];
    const raw = this.#live();
    this.#run(() => raw.editFeatures(flat[0], flat[1], clear));
  }

  /** Orientation strokes (replacing earlier ones; `[]`: none), as the `strokes` option of `remesh`. */
  setStrokes(strokes) {
    OPTION_CHECKS.strokes('strokes', strokes);
    const raw = this.#live();
    this.#run(() => raw.setStrokes(strokes));
  }
}

/**
 * The progress event handed to `onProgress`, from the wasm's: camelCase
 * keys whichever spelling the wasm used.
 */
export function progressEvent(event) {
  const get = (camel, snake) => (event?.[camel] !== undefined ? event[camel] : event?.[snake]);
  return {
    stage: get('stage'),
    fraction: get('fraction'),
    residual: get('residual') ?? null,
    component: get('component'),
    components: get('components'),
    elapsedMs: get('elapsedMs', 'elapsed_ms'),
  };
}

/**
 * Binds the API to a wasm-bindgen glue module whose instance `ensure()`
 * makes ready (or throws a clear error when it is not).
 *
 * A Rust panic is a bug, and wasm32-unknown-unknown aborts on it: the
 * instance traps (`WebAssembly.RuntimeError: unreachable`) mid-call, its
 * memory and allocator state left as they were. Every export therefore runs
 * through `guarded`: a trap becomes an `Error` with `code: "internal"`,
 * `panic: true` and the message the panic hook recorded (src/wasm/errors.rs),
 * results of the trapped instance are detached, and `reinstantiate()` (when
 * given) replaces the instance, so the next call works.
 */
export function bindApi(glue, ensure, reinstantiate) {
  /** WeakRefs to the results of the current instance, to detach on a trap. */
  let results = new Set();

  function track(result) {
    if (results.size >= 256) results = new Set([...results].filter((ref) => ref.deref() !== undefined));
    results.add(new WeakRef(result));
    return result;
  }

  function guarded(call) {
    try {
      return call();
    } catch (error) {
      if (!(error instanceof WebAssembly.RuntimeError)) throw error;
      let message = null;
      try {
        message = glue.takePanicMessage?.() ?? null;
      } catch {
        // A trapped instance may refuse even this.
      }
      for (const ref of results) ref.deref()?.[DETACH]();
      results = new Set();
      if (reinstantiate) reinstantiate();
      const internal = new Error(message ?? `ricciquad: internal error: ${error.message}`, { cause: error });
      internal.code = 'internal';
      internal.panic = true;
      throw internal;
    }
  }

  /** A wasm `RemeshOutput` as a tracked `RemeshResult` (freed if reading it fails). */
  function wrap(raw) {
    try {
      return track(new RemeshResult(raw, readOutput(raw)));
    } catch (error) {
      if (!(error instanceof WebAssembly.RuntimeError)) raw.free();
      throw error;
    }
  }

  /** Throws the `internal` error of a build without the export `name`. */
  function requireExport(name) {
    if (typeof glue[name] !== 'function') {
      const error = new Error(`ricciquad: this build of the wasm module has no ${name} export`);
      error.code = 'internal';
      throw error;
    }
  }

  function remesh(input, options, onProgress) {
    if (onProgress !== undefined && typeof onProgress !== 'function') {
      throw optionError('onProgress', `expected a function, got ${typeName(onProgress)}`, TypeError);
    }
    const checked = normalizeInput(input, checkOptions(options));
    ensure();
    requireExport('remesh');
    const callback = onProgress ? (event) => onProgress(progressEvent(event)) : undefined;
    return guarded(() => wrap(glue.remesh(checked.data, checked.options, callback)));
  }

  function createSession(input, options) {
    const checked = normalizeInput(input, checkInfoOptions(options));
    ensure();
    requireExport('createSession');
    // Every session call runs guarded, as the exports do; its results are tracked.
    const run = (call) => guarded(() => call(wrap));
    return guarded(() => track(new Session(glue.createSession(checked.data, checked.options), run)));
  }

  function meshInfo(input, options) {
    const checked = normalizeInput(input, checkInfoOptions(options));
    ensure();
    return guarded(() => glue.meshInfo(checked.data, checked.options));
  }

  function version() {
    ensure();
    return guarded(() => glue.version());
  }

  /**
   * Test only, not part of the API (not in index.d.ts): calls the wasm's
   * `__testPanic`, which panics, so tests can check that a panic becomes
   * an `internal` Error and that the next call works.
   */
  function __testPanic() {
    ensure();
    return guarded(() => glue.__testPanic());
  }

  return { remesh, createSession, meshInfo, version, __testPanic };
}
