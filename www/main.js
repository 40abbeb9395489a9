// The page: wires the controls to the pipeline worker and the renderer.
//
// The page's thread only handles the DOM and passes typed arrays on (moved,
// not copied): every mesh computation happens in the pipeline worker
// (worker.js), and every scene is built and drawn by the renderer
// (renderer.js) in the render worker (render-worker.js), so that neither the
// method nor software WebGL ever blocks the page. A run is one job with an
// id; messages of a job that is no longer current are dropped, so a quick
// second file wins over a slow first one, and Cancel simply replaces the
// pipeline worker.
//
// The 3D views share one canvas and camera; the 2D views (flat disk, uv
// domain) have their own canvas that pans and zooms.
//
// Live editing (issue 19): the edit tools (add feature, erase feature,
// stroke) turn presses on the 3D view into edits of the input mesh. The
// edit worker (edit-worker.js) picks and finds paths and curves; the page
// keeps the edits and their history (edits.js), has the renderer draw them
// over every stage, and has the pipeline worker re-solve the open mesh
// with them ('solve', see worker.js) after every change. The worker holds a
// session on the open mesh, so a re-solve runs only the stages the change
// affects: the density slider re-runs the parameterization and extraction.

import { listen } from './controls.js';
import { EditHistory } from './edits.js';
import { drawPlots } from './plot.js';
import { Renderer } from './renderer.js';
import { POINT_COLORS as rgb } from './scenes.js';

const MODELS = {
  'spot.obj': 'models/spot.obj',
  'block.obj': 'models/block.obj',
  'torus.obj': 'models/torus.obj',
};
const DEFAULT_MODEL = 'spot.obj';
/** How long the density slider rests before its value is solved (ms). */
const DENSITY_REST_MS = 300;
const STAGES = ['input', 'field', 'ricci', 'cut', 'param', 'motorcycle', 'quad'];
/**
 * The result arrays the page reads itself (plots, legends). They are small;
 * the renderer gets copies of them and every other array moved to it.
 */
const PAGE_ARRAYS = ['ricciResiduals', 'ricciTimesMs', 'cgRicciStart', 'cgZeroStart', 'singularityIndices', 'cutEdges', 'motorcycleOffsets'];

const CAPTIONS = {
  input:
    'Input (§3.1, step 0). The triangle mesh as read, with the feature curves detected from the dihedral angle (orange) and the corners where curves meet (yellow). Features become hard constraints of every later stage.',
  field:
    'Cross field (§2.3). A smooth 4-RoSy field aligned to the features: two short axes per face. Its singularities are where the quad mesh will have irregular vertices — blue: index +¼ (valence 3), red: −¼ (valence 5), purple: other.',
  ricci:
    'Dynamic Ricci flow (§2.1, §3.2). The conformal factor u that makes the metric flat everywhere except at the cones, whose target curvature is set from the field index. Right: Newton residual against iteration and against time (paper Fig. 9).',
  cut:
    'Cut graph and isometric immersion (§3.3, Fig. 4). Shortest paths join the cones and boundaries (red) and cut the surface into a disk, which the flat metric lays out in the plane without distortion (right).',
  param:
    'Seamless parameterization (§2.2, §3.4). A global uv map whose transitions across the cut are rotations by kπ/2 and integer shifts, with features on integer iso-lines: the checkerboard is the future quad grid. Right: the uv domain and the CG residuals from the Ricci-flow start and from zero.',
  motorcycle:
    'Motorcycle graph (§3.5, Fig. 5). Separatrices traced from every cone along the parameter axes until they meet another trajectory, a feature or the boundary; they split the surface into quad patches (colours).',
  quad:
    'Quad mesh (§3.5). Integer grid points of the parameterization pulled back to the surface, joined along integer iso-lines. Irregular vertices — blue: valence 3, red: 5, purple: other. Tick “Scaled Jacobian” to colour quads by quality (red = poor, green = square).',
};

/** What runs after each reported stage, for the progress text. */
const NEXT_STEP = {
  wasm: 'Reading the mesh…',
  input: 'Detecting features (§3.1)…',
  features: 'Cross field (§2.3)…',
  cross_field: 'Dynamic Ricci flow (§3.2)…',
  ricci: 'Cut graph, immersion, parameterization (§3.3–3.4)…',
  param: 'Extracting quads (§3.5)…',
  extraction: 'Quality report…',
  report: 'Finishing…',
};

const $ = (id) => document.getElementById(id);
const ui = {
  model: $('model'),
  fileInput: $('file-input'),
  defaultModel: $('default-model'),
  faces: $('faces'),
  facesRange: $('faces-range'),
  featureAngle: $('feature-angle'),
  repair: $('repair'),
  retessellate: $('retessellate'),
  validate: $('validate'),
  remesh: $('remesh'),
  cancel: $('cancel'),
  modelName: $('model-name'),
  progress: $('progress'),
  progressFill: document.querySelector('.progress-fill'),
  progressTrack: document.querySelector('.progress-track'),
  progressText: $('progress-text'),
  error: $('error'),
  info: $('info'),
  canvas: $('view'),
  canvas2d: $('view2d'),
  plot: $('plot'),
  views: $('views'),
  side: $('side'),
  side2d: $('side-2d'),
  side2dCaption: $('side-2d-caption'),
  sidePlot: $('side-plot'),
  sidePlotCaption: $('side-plot-caption'),
  colorbar: $('colorbar'),
  colorbarMin: $('colorbar-min'),
  colorbarMax: $('colorbar-max'),
  report: $('report'),
  reportBody: document.querySelector('#report-table tbody'),
  legend: $('legend'),
  pending: $('stage-pending'),
  caption: $('caption'),
  tabs: [...document.querySelectorAll('[role="tab"]')],
  dropOverlay: $('drop-overlay'),
  noWebgl: $('no-webgl'),
  version: $('version'),
  downloadObj: $('download-obj'),
  downloadReport: $('download-report'),
  downloadPng: $('download-png'),
  toggles: { wireframe: $('show-wireframe'), highlight: $('show-highlight'), points: $('show-points') },
  jacobian: $('show-jacobian'),
  original: $('show-original'),
  resetView: $('reset-view'),
  tools: [...document.querySelectorAll('[data-tool]')],
  toolHint: $('tool-hint'),
  undo: $('undo'),
  redo: $('redo'),
  clearEdits: $('clear-edits'),
  editSummary: $('edit-summary'),
  showEdits: $('show-edits'),
  downloadFeatures: $('download-features'),
  downloadStrokes: $('download-strokes'),
};

/** What each edit tool does, for the hint line. */
const TOOL_HINTS = {
  view: 'View: drag to orbit, right or Shift+drag to pan, wheel to zoom. Pick a tool to edit the features or draw strokes; every edit re-solves.',
  feature: 'Add feature: click two vertices, or drag along the surface: the shortest edge path becomes a feature curve. Right-drag orbits.',
  erase: 'Erase feature: click a feature curve (or drag across several) to remove its edges. Right-drag orbits.',
  stroke: 'Stroke: drag across the surface; the cross field turns to follow the line. Right-drag orbits.',
};

/**
 * Runs jobs on a pipeline worker. A job opens a file and solves it (`run`),
 * or re-solves the open file with new options or edits (`solve`); a fresh
 * worker is sent the open file first. A new file or a cancel replaces a
 * busy worker (wasm cannot be interrupted, and the old session is of no
 * use). A re-solve instead waits for the solve in progress, and of the
 * re-solves waiting only the latest is sent: the worker's session keeps the
 * stages the next solve reuses (all but the parameterization and extraction
 * for a new density), which a fresh worker would compute again.
 */
class Pipeline {
  constructor(handlers) {
    this.handlers = handlers;
    this.current = 0;
    this.busy = false;
    this.waiting = null; // { id, options, edits } of the re-solve sent when the worker is free
    this.file = null; // { name, bytes, options } of the open file (the worker holds a session on it)
    this.#spawn();
  }

  /**
   * Opens a file with the reading `options.read` and solves it with the
   * remesh `options.remesh` and `edits`; earlier jobs' messages are ignored
   * from now on.
   */
  run(name, bytes, options, edits) {
    const id = ++this.current;
    this.waiting = null;
    if (this.busy) this.#respawn();
    this.file = { name, bytes, options: options.read };
    this.#open(id, true);
    this.#solve(id, options.remesh, edits);
    return id;
  }

  /** Solves the open file again with the remesh `options` and `edits` (see worker.js), now or when the worker is free. */
  solve(options, edits) {
    if (!this.file) return 0;
    const id = ++this.current;
    if (this.busy) this.waiting = { id, options, edits };
    else this.#send({ id, options, edits });
    return id;
  }

  /** Stops the current job at once: wasm cannot be interrupted, so the worker is replaced. */
  cancel() {
    this.current += 1;
    this.waiting = null;
    this.#respawn();
  }

  #send({ id, options, edits }) {
    if (!this.opened) this.#open(id, false);
    this.#solve(id, options, edits);
  }

  #open(id, announce) {
    const { name, bytes, options } = this.file;
    // A copy goes to the worker (transferred), the page keeps its bytes for re-runs.
    const copy = bytes.slice(0);
    this.worker.postMessage({ type: 'open', id, name, bytes: copy, options, announce }, [copy]);
    this.opened = true;
  }

  #solve(id, options, edits) {
    this.busy = true;
    this.worker.postMessage({ type: 'solve', id, options, edits });
  }

  #spawn() {
    this.opened = false;
    this.busy = false;
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = ({ data }) => {
      if (data.type === 'ready') this.handlers.ready?.(data);
      if (data.type === 'result' || data.type === 'error') {
        // The worker is free (a trapped one is replaced): the waiting re-solve goes now.
        this.busy = false;
        if (data.panic) this.#respawn();
        const next = this.waiting;
        this.waiting = null;
        if (next) this.#send(next);
      }
      if (data.id !== this.current) return;
      this.handlers[data.type]?.(data);
    };
    // Script errors outside a job (e.g. the module failed to load).
    this.worker.onerror = (event) => {
      event.preventDefault();
      this.waiting = null;
      this.#respawn();
      this.handlers.error?.({ id: this.current, message: event.message || 'the worker failed to start', code: 'worker' });
    };
  }

  #respawn() {
    this.worker.terminate();
    this.#spawn();
  }
}

/**
 * The edit tools' worker (edit-worker.js, which lists the messages). Pointer
 * moves are coalesced: at most one waits for its reply, later ones replace
 * each other, so a slow pick never queues up a drag.
 */
class EditTools {
  constructor(handlers) {
    this.handlers = handlers;
    this.waiting = 0; // begin/extend messages without their preview yet
    this.queued = null;
    this.worker = new Worker(new URL('./edit-worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = ({ data }) => {
      if (data.type === 'preview' && this.waiting > 0) {
        this.waiting -= 1;
        if (this.queued && !this.waiting) this.#send(this.queued);
        this.queued = null;
      }
      this.handlers[data.type]?.(data);
    };
  }

  mesh(positions, triangles) {
    this.worker.postMessage({ type: 'mesh', positions, triangles }, [positions.buffer, triangles.buffer]);
  }

  features(edges) {
    this.worker.postMessage({ type: 'features', edges }, [edges.buffer]);
  }

  begin(tool, x, y, camera) {
    this.queued = null;
    this.#send({ type: 'begin', tool, x, y, camera });
  }

  drag(x, y, camera) {
    const message = { type: 'extend', x, y, camera };
    if (this.waiting) this.queued = message;
    else this.#send(message);
  }

  end(x, y, camera, dragged) {
    this.queued = null;
    this.worker.postMessage({ type: 'end', x, y, camera, dragged });
  }

  cancel() {
    this.queued = null;
    this.worker.postMessage({ type: 'cancel' });
  }

  #send(message) {
    this.waiting += 1;
    this.worker.postMessage(message);
  }
}

/**
 * Starts the renderer in the render worker on the two canvases, handed over
 * as OffscreenCanvases, or on this thread where the browser cannot hand them
 * over. Returns { post(message, transfer) }.
 */
function startRenderer(handlers) {
  const receive = (message) => handlers[message.type]?.(message);
  const canvases = { view: ui.canvas, view2d: ui.canvas2d };
  if (!('transferControlToOffscreen' in HTMLCanvasElement.prototype)) {
    const renderer = new Renderer(canvases, receive);
    return { post: (message) => renderer.handle(message) };
  }
  const worker = new Worker(new URL('./render-worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = ({ data }) => receive(data);
  // Not preventDefault(): a renderer bug is also reported as the page's error.
  worker.onerror = (event) => receive({ type: 'error', message: event.message || 'the render worker failed to start' });
  const offscreen = Object.fromEntries(Object.entries(canvases).map(([view, canvas]) => [view, canvas.transferControlToOffscreen()]));
  worker.postMessage({ type: 'canvases', canvases: offscreen }, Object.values(offscreen));
  return { post: (message, transfer = []) => worker.postMessage(message, transfer) };
}

const renderer = startRenderer({
  drawn({ seq }) {
    ui.views.dataset.drawn = String(seq); // tests wait for drawn = shown
  },
  camera({ camera }) {
    state.camera = camera; // what the edit tools unproject the pointer with
  },
  png({ blob }) {
    download(`${baseName()}-${state.tab}.png`, blob);
  },
  error({ message }) {
    ui.noWebgl.textContent = `Cannot draw: ${message}.`;
    ui.noWebgl.hidden = false;
  },
});

// ---- state ------------------------------------------------------------------

const state = {
  input: null, // { name, bytes } of the last file run
  mesh: null, // { info } of the current model, once it has loaded
  result: null, // the 'result' message of the current model, with only PAGE_ARRAYS
  tab: 'input',
  shows: 0, // stages asked of the renderer
  show: null, // the request drawStage has not sent yet
  runStart: 0,
  lastStep: '',
  residual: null,
  ticker: 0,
  keepEdits: false, // the run in flight is of the same mesh: its edits stay
  camera: null, // the 3D view's last drawn camera
  tool: 'view',
  anchor: false, // the add-feature tool has its first vertex
  edited: 0, // edit gestures finished (tests wait on this)
  jobs: 0, // runs and re-solves sent to the pipeline worker
};
const edits = new EditHistory();
let runs = 0; // finished runs, successful or not (tests wait on this)

const pipeline = new Pipeline({
  ready({ version }) {
    ui.version.textContent = version;
  },
  progress({ stage, fraction, residual }) {
    state.lastStep = NEXT_STEP[stage] ?? `${stage}…`;
    if (residual !== undefined) state.residual = residual;
    setProgress(fraction);
  },
  input({ positions, triangles, featureEdges, corners, info }) {
    const mesh = { positions, triangles, featureEdges, corners };
    // The edit tools get their own copy of the mesh; the renderer the arrays.
    editTools.mesh(positions.slice(), triangles.slice());
    if (state.keepEdits) edits.setDetected(featureEdges);
    else edits.reset(positions.length / 3, featureEdges);
    renderer.post({ type: 'mesh', mesh }, buffers(mesh));
    editsChanged({ solve: false });
    state.mesh = { info };
    state.result = null;
    showInfo(info);
    if (!ui.faces.value) {
      ui.faces.placeholder = `auto (≥ ${grouped(info.vertices)})`;
      ui.facesRange.value = String(info.vertices);
    }
    showTab(state.tab, { frame: true });
    setDownloads();
  },
  result({ arrays, ...result }) {
    const { patchCount, conformalRange } = result;
    const moved = Object.fromEntries(Object.entries(arrays).filter(([name]) => !PAGE_ARRAYS.includes(name)));
    renderer.post({ type: 'result', result: { arrays, patchCount, conformalRange } }, buffers(moved));
    state.result = { ...result, arrays: Object.fromEntries(PAGE_ARRAYS.map((name) => [name, arrays[name]])) };
    setBusy(false);
    const edited = edits.isEmpty ? '' : ' · edited';
    ui.modelName.textContent = `${state.input.name} · ${(result.elapsedMs / 1000).toFixed(1)} s · ${grouped(result.report.quad.quads)} quads${edited}`;
    fillReport(result.report);
    showTab(state.tab);
    setDownloads();
    finish('ready');
  },
  error({ message, code }) {
    setBusy(false);
    // Invalid meshes (not unreadable files or bad options) may be repairable.
    const repairable = !ui.repair.checked && !['parse_error', 'invalid_option', 'internal', 'worker'].includes(code) && !state.mesh;
    const hint = repairable ? ' Tick “Repair input” to try fixing it.' : '';
    const what = state.mesh && state.mesh.info ? 'remesh' : 'open';
    showError(`Could not ${what} ${state.input?.name ?? 'the file'}: ${message}.${hint}`.replace('..', '.'));
    showTab(state.tab);
    finish('error');
  },
});

const editTools = new EditTools({
  preview({ points, segments, anchor }) {
    state.anchor = !!anchor;
    if (state.tool === 'feature') showHint();
    renderer.post({ type: 'preview', points, segments, anchor }, [points.buffer]);
  },
  commit({ tool, edges, stroke }) {
    renderer.post({ type: 'preview', points: new Float32Array(0), anchor: null });
    state.anchor = false;
    const changed = tool === 'feature' ? edits.addFeatures(edges) : tool === 'erase' ? edits.eraseFeatures(edges) : edits.addStroke(stroke);
    endGesture(changed ? 'commit' : 'none: nothing changed');
    if (changed) editsChanged();
  },
  none({ message }) {
    renderer.post({ type: 'preview', points: new Float32Array(0), anchor: null });
    endGesture(`none: ${message}`);
  },
});

/** Marks an edit gesture finished (tests wait on `data-edited`). */
function endGesture(outcome) {
  document.body.dataset.editOutcome = outcome;
  document.body.dataset.edited = String(++state.edited);
  showHint(outcome.startsWith('none') && outcome !== 'none: nothing changed' ? outcome.slice(6) : null);
}

/** The ArrayBuffers of an object's typed arrays, to move them to a worker. */
function buffers(arrays) {
  return Object.values(arrays).map((a) => a.buffer);
}

/** Marks a run finished for the page's state (and the tests). */
function finish(outcome) {
  document.body.dataset.state = outcome;
  document.body.dataset.runs = String(++runs);
  if (state.input) document.body.dataset.model = state.input.name;
}

/**
 * Runs the pipeline on a file's bytes with the current options. A new file
 * drops the edits; `keepEdits` (the same file again: Remesh, stage 0) keeps
 * them, and a new feature angle re-detects the features they edit.
 */
function run(name, bytes, { keepEdits = false } = {}) {
  state.keepEdits = keepEdits && state.input?.bytes === bytes;
  if (!state.keepEdits) {
    edits.reset(0, []);
    setTool(state.tool); // drops a half-done gesture
  }
  state.input = { name, bytes };
  state.mesh = null;
  state.residual = null;
  state.lastStep = 'Loading the WebAssembly module…';
  showError(null);
  setBusy(true);
  document.body.dataset.state = 'loading';
  pipeline.run(name, bytes, currentOptions(name), edits.payload());
  sentJob();
  writeHash();
}

/** Solves the open mesh again with the current options and edits (an edit, the density slider). */
function resolve() {
  if (!state.input || !state.mesh) return;
  state.residual = null;
  state.lastStep = pipeline.busy ? 'Waiting for the solve in progress…' : 'Solving again…';
  showError(null);
  setBusy(true);
  document.body.dataset.state = 'loading';
  pipeline.solve(currentOptions(state.input.name).remesh, edits.payload());
  sentJob();
  writeHash();
}

/** Counts the jobs sent to the pipeline (tests check that a slider drag sends one). */
function sentJob() {
  document.body.dataset.jobs = String(++state.jobs);
}

/**
 * The options of the controls, split as the session takes them: `read`,
 * how the file is read (createSession: a change opens the file again), and
 * `remesh`, how it is remeshed (a session's remesh, re-running only the
 * stages they affect).
 */
function currentOptions(name) {
  const read = {};
  const angle = Number(ui.featureAngle.value);
  if (Number.isFinite(angle) && angle > 0 && angle < 180) read.featureAngle = angle;
  const extension = name.split('.').pop().toLowerCase();
  if (['obj', 'off', 'stl', 'ply'].includes(extension)) read.format = extension;
  if (ui.repair.checked) read.repair = true;
  const remesh = { validate: ui.validate.checked, compareCg: true, retessellate: ui.retessellate.checked };
  const faces = Math.round(Number(ui.faces.value));
  if (ui.faces.value && Number.isFinite(faces) && faces >= 1) remesh.faces = faces;
  return { read, remesh };
}

async function runFile(file) {
  try {
    run(file.name, await file.arrayBuffer());
  } catch (error) {
    showError(`Could not read ${file.name}: ${error.message}`);
  }
}

async function runModel(name) {
  const url = MODELS[name] ?? MODELS[DEFAULT_MODEL];
  ui.model.value = MODELS[name] ? name : DEFAULT_MODEL;
  try {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    run(ui.model.value, await response.arrayBuffer());
  } catch (error) {
    showError(`Could not fetch ${url}: ${error.message}`);
    finish('error');
  }
}

// ---- progress, errors, info -------------------------------------------------

function setBusy(busy) {
  ui.progress.hidden = !busy;
  ui.cancel.disabled = !busy;
  clearInterval(state.ticker);
  if (busy) {
    state.runStart = performance.now();
    setProgress(0);
    state.ticker = setInterval(() => setProgress(), 200);
  }
}

function setProgress(fraction) {
  if (fraction !== undefined) {
    const percent = Math.round(100 * Math.max(0.03, fraction));
    ui.progressFill.style.width = `${percent}%`;
    ui.progressTrack.setAttribute('aria-valuenow', String(percent));
  }
  const seconds = ((performance.now() - state.runStart) / 1000).toFixed(1);
  const residual = state.residual !== null ? ` · Ricci residual ${state.residual.toExponential(1)}` : '';
  ui.progressText.textContent = `${state.lastStep} ${seconds} s${residual}`;
}

function showError(message) {
  ui.error.textContent = message ?? '';
  ui.error.hidden = !message;
}

function showInfo(info) {
  for (const dd of ui.info.querySelectorAll('dd[data-key]')) {
    const value = info[dd.dataset.key];
    dd.dataset.value = String(value);
    dd.textContent = dd.dataset.key === 'bbox_diagonal' ? formatReal(value) : grouped(value);
  }
}

/** 12345 → "12,345" (toLocaleString's first call loads locale data: tens of ms). */
function grouped(n) {
  return String(n).replace(/\B(?=(\d{3})+(?!\d))/g, ',');
}

function formatReal(x) {
  if (!Number.isFinite(x)) return String(x);
  return x === 0 || (Math.abs(x) >= 1e-3 && Math.abs(x) < 1e6) ? String(+x.toPrecision(4)) : x.toExponential(2);
}

/** The quality report as a small table; every value cell has `data-key`. */
function fillReport(report) {
  const q = report.quad;
  const irregular = (map) => Object.entries(map ?? {}).map(([k, n]) => `${n}×${k}`).join(', ') || 'none';
  const t = report.timings_ms;
  // Stage 0 of the largest component (null when it was turned off).
  const r = report.components[0]?.retessellation;
  const stage0 = r
    ? `${grouped(r.triangles_before)} → ${grouped(r.triangles_after)} triangles, min angle ${formatReal(r.min_angle_before)}° → ${formatReal(r.min_angle_after)}°`
    : 'off (input triangles kept)';
  const rows = [
    ['Re-tessellation', 'retessellation', stage0],
    ['Quads', 'quads', grouped(q.quads)],
    ['Non-quad faces', 'non_quads', String(q.non_quads), q.non_quads > 0],
    ['Vertices', 'vertices', grouped(q.vertices)],
    ['Genus / boundary loops', 'topology', `${q.topology.genus} / ${q.topology.boundary_loops}`],
    ['Irregular inside (valence)', 'irregular_interior', irregular(q.irregular_interior)],
    ['Irregular on boundary', 'irregular_boundary', irregular(q.irregular_boundary)],
    ['Scaled Jacobian min / p1 / mean', 'scaled_jacobian', `${formatReal(q.scaled_jacobian.min)} / ${formatReal(q.scaled_jacobian.p01)} / ${formatReal(q.scaled_jacobian.mean)}`, q.scaled_jacobian.min < 0.2],
    ['Angle deviation mean / max', 'angle_deviation', `${formatReal(q.angle_deviation_deg.mean)}° / ${formatReal(q.angle_deviation_deg.max)}°`],
    ['Aspect ratio mean / max', 'aspect_ratio', `${formatReal(q.aspect_ratio.mean)} / ${formatReal(q.aspect_ratio.max)}`],
    ['Flipped quads', 'flipped_quads', String(q.flipped_quads), q.flipped_quads > 0],
    ['T-junctions', 't_junctions', String(q.t_junctions), q.t_junctions > 0],
    ['Hausdorff / diagonal', 'hausdorff', `${(100 * q.hausdorff.relative).toFixed(2)} %`, q.hausdorff.relative > 0.01],
    ['Features kept', 'feature_preservation', `${(100 * q.feature_preservation.fraction).toFixed(1)} %`, q.feature_preservation.fraction < 0.95],
    ['Time', 'total_ms', timeText(t)],
  ];
  ui.reportBody.replaceChildren(
    ...rows.map(([label, key, value, warn]) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.scope = 'row';
      th.textContent = label;
      const td = document.createElement('td');
      td.dataset.key = key;
      td.textContent = value;
      if (warn) td.classList.add('warn');
      tr.append(th, td);
      return tr;
    }),
  );
}

/**
 * The run's time and its main stages. A session's run has no entry for a
 * stage it reused (a density change reuses the field and the flow).
 */
function timeText(t) {
  const seconds = (ms) => `${(ms / 1000).toFixed(2)} s`;
  const parts = [['Ricci', t.ricci], ['param', t.param]].filter(([, ms]) => ms !== undefined).map(([stage, ms]) => `${stage} ${seconds(ms)}`);
  if (t.cross_field === undefined && t.ricci === undefined) parts.push('field and Ricci flow reused');
  return `${seconds(t.total)} (${parts.join(', ')})`;
}

function setDownloads() {
  ui.downloadObj.disabled = !state.result;
  ui.downloadReport.disabled = !state.result;
  ui.downloadFeatures.disabled = !state.mesh;
  ui.downloadStrokes.disabled = !edits.current.strokes.length;
}

// ---- edits ------------------------------------------------------------------

/**
 * After the edits changed (an edit, undo, redo, clear, a new mesh): the
 * overlay, the edit tools' feature set, the buttons and, with `solve`, a
 * new solve of the open mesh.
 */
function editsChanged({ solve = true } = {}) {
  renderer.post({ type: 'edits', features: edits.addedEdges(), strokes: edits.current.strokes.map((s) => Float32Array.from(s)) });
  const features = edits.featureEdges();
  const body = document.body.dataset;
  body.featureEdges = String(features.length / 2);
  body.addedEdges = String(edits.current.added.size);
  body.erasedEdges = String(edits.current.removed.size);
  body.strokes = String(edits.current.strokes.length);
  editTools.features(features);
  ui.undo.disabled = !edits.canUndo;
  ui.redo.disabled = !edits.canRedo;
  ui.clearEdits.disabled = edits.isEmpty;
  ui.editSummary.textContent = edits.summary();
  setDownloads();
  showLegend(state.tab);
  if (solve) resolve();
}

function setTool(tool) {
  if (!TOOL_HINTS[tool]) return;
  state.tool = tool;
  state.anchor = false;
  for (const button of ui.tools) button.setAttribute('aria-pressed', String(button.dataset.tool === tool));
  ui.views.dataset.tool = tool;
  editTools.cancel();
  showHint();
}

/** The active tool's hint, or `message` (why the last gesture did nothing). */
function showHint(message = null) {
  const text = state.tool === 'feature' && state.anchor ? 'Add feature: now click the vertex where the curve ends (Esc cancels).' : TOOL_HINTS[state.tool];
  ui.toolHint.textContent = message ? `${text} (${message.replace(/^./, (c) => c.toUpperCase())}.)` : text;
}

function undo() {
  if (edits.undo()) editsChanged();
}

function redo() {
  if (edits.redo()) editsChanged();
}

// ---- tabs -------------------------------------------------------------------

function showTab(stage, { frame = false } = {}) {
  state.tab = stage;
  for (const tab of ui.tabs) {
    const selected = tab.dataset.stage === stage;
    tab.setAttribute('aria-selected', String(selected));
    tab.tabIndex = selected ? 0 : -1;
    tab.classList.toggle('available', stage === 'input' ? !!state.mesh : !!state.result);
  }
  ui.views.dataset.stage = stage;
  ui.views.setAttribute('aria-labelledby', `tab-${stage}`);
  ui.caption.textContent = CAPTIONS[stage];
  ui.pending.hidden = stage === 'input' || !!state.result;
  showLegend(stage);

  const flat = ['cut', 'param'].includes(stage) && !!state.result;
  ui.side2d.hidden = !flat;
  if (flat) {
    ui.side2dCaption.textContent = stage === 'cut' ? 'The cut disk immersed in the plane by the flat metric (Fig. 4, right).' : 'The uv domain: integer grid, feature edges (blue) on iso-lines.';
  }
  const plot = stage === 'ricci' || stage === 'param' ? plotPanels(stage) : null;
  ui.sidePlot.hidden = !plot;
  if (plot) {
    ui.sidePlotCaption.textContent = stage === 'ricci' ? 'Newton residual max |K̄ − K| (paper Fig. 9).' : 'CG relative residual on the Poisson system, from the Ricci-flow start and from zero.';
    requestAnimationFrame(() => drawPlots(ui.plot, plot));
  }
  const ricci = stage === 'ricci' && !!state.result;
  ui.colorbar.hidden = !ricci;
  if (ricci) {
    ui.colorbarMin.textContent = `≤ ${formatReal(-state.result.conformalRange)}`;
    ui.colorbarMax.textContent = `≥ ${formatReal(state.result.conformalRange)}`;
  }
  ui.report.hidden = stage !== 'quad' || !state.result;
  ui.side.hidden = ui.side2d.hidden && ui.sidePlot.hidden && ui.colorbar.hidden && ui.report.hidden;
  ui.views.classList.toggle('with-side', !ui.side.hidden);
  drawStage(stage, frame);
  writeHash();
}

/**
 * Asks the renderer to draw `stage`, right after the next frame: by then
 * that frame's layout has given the canvases their sizes for this tab and
 * their ResizeObserver has sent them to the renderer (reading them here
 * would force the layout inside this task), and the page has painted before
 * the renderer starts its heavy work. Of the requests made before then, the
 * last one goes. `#views[data-drawn]` becomes `data-shown` once it is on screen.
 */
function drawStage(stage, frame) {
  const seq = ++state.shows;
  ui.views.dataset.shown = String(seq);
  const waiting = state.show;
  state.show = { seq, stage, frame: frame || !!waiting?.frame };
  if (waiting) return;
  requestAnimationFrame(() =>
    setTimeout(() => {
      renderer.post({ type: 'show', ...state.show, jacobian: ui.jacobian.checked, original: ui.original.checked });
      state.show = null;
    }),
  );
}

function plotPanels(stage) {
  const a = state.result?.arrays;
  if (!a) return null;
  if (stage === 'ricci') {
    const iterations = Array.from(a.ricciResiduals, (_, i) => i);
    return [
      { title: 'vs iteration', xLabel: 'Newton iteration', series: [{ x: iterations, y: a.ricciResiduals, color: '#ff6b5b', label: 'residual' }] },
      { title: 'vs time', xLabel: 'ms', series: [{ x: a.ricciTimesMs, y: a.ricciResiduals, color: '#5b9bff', label: 'residual' }] },
    ];
  }
  const it = (y) => Array.from(y, (_, i) => i);
  return [
    {
      title: 'CG vs iteration',
      xLabel: 'CG iteration',
      series: [
        { x: it(a.cgRicciStart), y: a.cgRicciStart, color: '#ff7a29', label: 'Ricci start' },
        { x: it(a.cgZeroStart), y: a.cgZeroStart, color: '#9aa3ae', label: 'zero start' },
      ],
    },
  ];
}

function showLegend(stage) {
  const dot = (color, text) => `<span class="dot" style="background:rgb(${color.map((c) => Math.round(c * 255)).join(',')})"></span>${text}`;
  const a = state.result?.arrays;
  const mine = [
    edits.current.added.size ? '<span class="swatch" style="background:#ff4dd9"></span>your features' : '',
    edits.current.strokes.length ? '<span class="swatch" style="background:#33f2f2"></span>strokes' : '',
  ].filter(Boolean).join(' · ');
  const legends = {
    input: state.mesh ? `<span class="swatch" style="background:#ff7a29"></span>features · ${dot(rgb.corner, 'corners')}` : '',
    field: a ? `${dot(rgb.valence3, `+¼ (${count(a.singularityIndices, 1)})`)} ${dot(rgb.valence5, `−¼ (${count(a.singularityIndices, -1)})`)} ${dot(rgb.other, 'other')}` : '',
    ricci: a ? `cones: ${dot(rgb.valence3, '+π/2')} ${dot(rgb.valence5, '−π/2')}` : '',
    cut: a ? `<span class="swatch" style="background:#e62633"></span>cut graph (${a.cutEdges.length / 2} edges)` : '',
    param: a ? `<span class="swatch" style="background:#1a73e6"></span>features on iso-lines` : '',
    motorcycle: a ? `${state.result.patchCount} patches · ${a.motorcycleOffsets.length - 1} separatrices` : '',
    quad: a ? `${dot(rgb.valence3, 'valence 3')} ${dot(rgb.valence5, 'valence 5')} ${dot(rgb.other, 'other')}` : '',
  };
  const legend = [legends[stage], mine].filter(Boolean).join(' · ');
  ui.legend.innerHTML = legend;
  ui.legend.hidden = !legend;
}

const count = (array, value) => array.reduce((n, x) => n + (x === value ? 1 : 0), 0);

function selectTab(index) {
  const tab = ui.tabs[(index + ui.tabs.length) % ui.tabs.length];
  tab.focus();
  showTab(tab.dataset.stage);
}

ui.tabs.forEach((tab, i) => {
  tab.addEventListener('click', () => showTab(tab.dataset.stage));
  tab.addEventListener('keydown', (e) => {
    const moves = { ArrowRight: i + 1, ArrowLeft: i - 1, Home: 0, End: ui.tabs.length - 1 };
    if (e.key in moves) {
      e.preventDefault();
      selectTab(moves[e.key]);
    }
  });
});

// ---- URL hash ---------------------------------------------------------------

function readHash() {
  const params = new URLSearchParams(location.hash.slice(1));
  if (params.has('faces')) ui.faces.value = params.get('faces');
  if (params.has('angle')) ui.featureAngle.value = params.get('angle');
  if (params.get('strict') === '1') ui.validate.checked = true;
  if (params.has('retess')) ui.retessellate.checked = params.get('retess') !== '0';
  if (STAGES.includes(params.get('stage'))) state.tab = params.get('stage');
  return params.get('model') ?? DEFAULT_MODEL;
}

function writeHash() {
  const params = new URLSearchParams();
  params.set('model', MODELS[state.input?.name] ? state.input.name : ui.model.value);
  if (ui.faces.value) params.set('faces', ui.faces.value);
  if (ui.featureAngle.value !== '35') params.set('angle', ui.featureAngle.value);
  if (ui.validate.checked) params.set('strict', '1');
  if (!ui.retessellate.checked) params.set('retess', '0');
  params.set('stage', state.tab);
  // replaceState costs milliseconds (it goes through the browser process): only on a change.
  const hash = `#${params}`;
  if (location.hash !== hash) history.replaceState(null, '', hash);
}

// ---- downloads --------------------------------------------------------------

function download(name, blob) {
  const url = URL.createObjectURL(blob);
  const link = document.createElement('a');
  link.href = url;
  link.download = name;
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

const baseName = () => (state.input?.name ?? 'mesh').replace(/\.[^.]+$/, '');
ui.downloadObj.addEventListener('click', () => {
  if (state.result) download(`${baseName()}-quad.obj`, new Blob([state.result.obj], { type: 'text/plain' }));
});
ui.downloadReport.addEventListener('click', () => {
  if (state.result) download(`${baseName()}-report.json`, new Blob([JSON.stringify(state.result.report, null, 2)], { type: 'application/json' }));
});
ui.downloadPng.addEventListener('click', () => renderer.post({ type: 'png' }));
ui.downloadFeatures.addEventListener('click', () => {
  if (state.mesh) download(`${baseName()}-features.txt`, new Blob([edits.featuresText(state.input?.name)], { type: 'text/plain' }));
});
ui.downloadStrokes.addEventListener('click', () => {
  if (edits.current.strokes.length) download(`${baseName()}-strokes.txt`, new Blob([edits.strokesText(state.input?.name)], { type: 'text/plain' }));
});

// ---- controls ---------------------------------------------------------------

ui.fileInput.addEventListener('change', () => {
  const file = ui.fileInput.files?.[0];
  if (file) runFile(file);
  ui.fileInput.value = ''; // choosing the same file again still fires 'change'
});
ui.defaultModel.addEventListener('click', () => runModel(DEFAULT_MODEL));
ui.model.addEventListener('change', () => runModel(ui.model.value));
ui.remesh.addEventListener('click', () => {
  if (state.input) run(state.input.name, state.input.bytes, { keepEdits: true });
  else runModel(ui.model.value);
});
ui.cancel.addEventListener('click', () => {
  pipeline.cancel();
  setBusy(false);
  ui.modelName.textContent = `${state.input?.name ?? ''} · cancelled`;
  finish('cancelled');
});
// The density slider solves the open mesh again once it has rested for
// DENSITY_REST_MS, so a drag sends one solve rather than one per step; the
// session re-runs only the parameterization and extraction for it.
let densityTimer = 0;
ui.facesRange.addEventListener('input', () => {
  ui.faces.value = ui.facesRange.value;
  clearTimeout(densityTimer);
  densityTimer = setTimeout(() => {
    if (state.mesh) resolve();
  }, DENSITY_REST_MS);
});
ui.faces.addEventListener('input', () => {
  if (ui.faces.value) ui.facesRange.value = ui.faces.value;
});
for (const control of [ui.faces, ui.featureAngle]) {
  control.addEventListener('keydown', (e) => {
    if (e.key === 'Enter') ui.remesh.click();
  });
}
ui.validate.addEventListener('change', writeHash);
// Stage 0 changes every later stage: run again, as for the repair.
ui.retessellate.addEventListener('change', () => {
  if (state.input) run(state.input.name, state.input.bytes, { keepEdits: true });
  else writeHash();
});
// Repair changes what is read at all (and the vertex ids the edits name):
// re-run at once, as the error message suggests, without the edits.
ui.repair.addEventListener('change', () => {
  if (state.input) run(state.input.name, state.input.bytes);
});
for (const [option, box] of Object.entries(ui.toggles)) {
  box.addEventListener('change', () => renderer.post({ type: 'options', options: { [option]: box.checked } }));
}
// The quad scene is rebuilt with the other colouring when it is shown next.
ui.jacobian.addEventListener('change', () => {
  if (state.tab === 'quad') showTab('quad');
});
// Stage 1 toggles between the file's triangles and the re-tessellated ones.
ui.original.addEventListener('change', () => {
  if (state.tab === 'input') showTab('input');
});
ui.resetView.addEventListener('click', () => {
  for (const view of ['view', 'view2d']) renderer.post({ type: 'camera', view, op: 'frame', args: [] });
});
// The canvases' events drive the renderer's cameras, and it is told their
// sizes in CSS pixels (ResizeObservers run after layout: no layout forced).
listen(ui.canvas2d, (op, ...args) => renderer.post({ type: 'camera', view: 'view2d', op, args }));
// The 3D view also takes the edit tools' presses.
listen(ui.canvas, (op, ...args) => renderer.post({ type: 'camera', view: 'view', op, args }), {
  active: () => state.tool !== 'view' && !!state.mesh && !!state.camera,
  down: (x, y) => editTools.begin(state.tool, x, y, state.camera),
  drag: (x, y) => editTools.drag(x, y, state.camera),
  up: (x, y, dragged) => editTools.end(x, y, state.camera, dragged),
});
ui.showEdits.addEventListener('change', () => renderer.post({ type: 'options', options: { edits: ui.showEdits.checked } }));
for (const button of ui.tools) button.addEventListener('click', () => setTool(button.dataset.tool));
ui.undo.addEventListener('click', undo);
ui.redo.addEventListener('click', redo);
ui.clearEdits.addEventListener('click', () => {
  if (edits.clear()) editsChanged();
});
// Shortcuts: Ctrl+Z / Ctrl+Shift+Z (or Ctrl+Y) undo and redo the edits;
// V, F, E, S pick a tool; Esc drops a half-done gesture. Not while typing.
const TOOL_KEYS = { v: 'view', f: 'feature', e: 'erase', s: 'stroke' };
document.addEventListener('keydown', (e) => {
  const t = e.target;
  const typing = t instanceof HTMLElement && (t.isContentEditable || ['SELECT', 'TEXTAREA'].includes(t.tagName) || (t.tagName === 'INPUT' && !['checkbox', 'range', 'file'].includes(t.type)));
  if (typing) return;
  const key = e.key.toLowerCase();
  if ((e.ctrlKey || e.metaKey) && !e.altKey && (key === 'z' || key === 'y')) {
    e.preventDefault();
    if (key === 'y' || e.shiftKey) redo();
    else undo();
  } else if (!e.ctrlKey && !e.metaKey && !e.altKey && TOOL_KEYS[key]) {
    setTool(TOOL_KEYS[key]);
  } else if (e.key === 'Escape' && state.tool !== 'view') {
    if (state.anchor) setTool(state.tool);
    else setTool('view');
  }
});
const canvasSizes = new ResizeObserver((entries) => {
  for (const { target, contentRect } of entries) {
    const size = { width: contentRect.width, height: contentRect.height, dpr: window.devicePixelRatio || 1 };
    renderer.post({ type: 'resize', view: target.id, size });
  }
});
canvasSizes.observe(ui.canvas);
canvasSizes.observe(ui.canvas2d);
new ResizeObserver(() => {
  if (!ui.sidePlot.hidden) {
    const plot = plotPanels(state.tab);
    if (plot) drawPlots(ui.plot, plot);
  }
}).observe(ui.plot);

// Drag and drop anywhere on the page; the overlay marks the drop target.
let dragDepth = 0;
const hasFiles = (event) => [...(event.dataTransfer?.types ?? [])].includes('Files');
window.addEventListener('dragenter', (e) => {
  if (!hasFiles(e)) return;
  e.preventDefault();
  dragDepth += 1;
  ui.dropOverlay.hidden = false;
});
window.addEventListener('dragover', (e) => {
  if (hasFiles(e)) e.preventDefault();
});
window.addEventListener('dragleave', () => {
  dragDepth = Math.max(0, dragDepth - 1);
  if (dragDepth === 0) ui.dropOverlay.hidden = true;
});
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  ui.dropOverlay.hidden = true;
  const file = e.dataTransfer?.files?.[0];
  if (file) runFile(file);
});

const initialModel = readHash(); // before showTab, which writes the hash
setTool('view');
editsChanged({ solve: false });
showTab(state.tab);
runModel(initialModel);
