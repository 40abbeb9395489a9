// The page: wires the controls to the pipeline worker and the viewer.
//
// The main thread only moves bytes and typed arrays around; every mesh
// computation happens in worker.js. A run is one job with an id; messages
// of a job that is no longer current are dropped, so a quick second file
// wins over a slow first one.

import { Viewer } from './viewer.js';

const DEFAULT_MODEL = { name: 'spot.obj', url: 'models/spot.obj' };

const $ = (id) => document.getElementById(id);
const ui = {
  fileInput: $('file-input'),
  defaultModel: $('default-model'),
  featureAngle: $('feature-angle'),
  repair: $('repair'),
  modelName: $('model-name'),
  progress: $('progress'),
  progressText: $('progress-text'),
  error: $('error'),
  info: $('info'),
  canvas: $('view'),
  dropOverlay: $('drop-overlay'),
  noWebgl: $('no-webgl'),
  version: $('version'),
  toggles: {
    wireframe: $('show-wireframe'),
    features: $('show-features'),
    corners: $('show-corners'),
    smooth: $('smooth-shading'),
  },
  resetView: $('reset-view'),
};

const STAGE_LABELS = {
  wasm: 'Loading the WebAssembly module…',
  input: 'Reading the mesh and detecting features…',
};

/** Runs jobs on a pipeline worker, replacing the worker after a crash. */
class Pipeline {
  constructor(handlers) {
    this.handlers = handlers;
    this.current = 0;
    this.#spawn();
  }

  /** Starts a job; earlier jobs' messages are ignored from now on. */
  run(name, bytes, options) {
    const id = ++this.current;
    // A copy goes to the worker (transferred), the caller keeps its bytes for re-runs.
    const copy = bytes.slice(0);
    this.worker.postMessage({ type: 'run', id, name, bytes: copy, options }, [copy]);
    return id;
  }

  /** Stops the current job at once (the worker is replaced); for a Cancel button. */
  cancel() {
    this.current += 1;
    this.#respawn();
  }

  #spawn() {
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = ({ data }) => {
      if (data.type === 'ready') this.handlers.ready?.(data);
      if (data.id !== this.current) return;
      if (data.type === 'error' && data.panic) this.#respawn();
      this.handlers[data.type]?.(data);
    };
    // Script errors outside a job (e.g. the module failed to load).
    this.worker.onerror = (event) => {
      event.preventDefault();
      this.#respawn();
      this.handlers.error?.({ id: this.current, message: event.message || 'the worker failed to start', code: 'worker' });
    };
  }

  #respawn() {
    this.worker.terminate();
    this.#spawn();
  }
}

let viewer = null;
try {
  viewer = new Viewer(ui.canvas);
} catch (error) {
  ui.noWebgl.textContent = `Cannot draw: ${error.message}.`;
  ui.noWebgl.hidden = false;
}

let input = null; // { name, bytes } of the last file run, for re-runs with new options
let lastRepair = null; // the repair report of the last result, if repaired
let loads = 0; // successful runs
let runs = 0; // finished runs, successful or not (tests wait on this)

const pipeline = new Pipeline({
  ready({ version }) {
    ui.version.textContent = version;
  },
  progress({ stage }) {
    ui.progressText.textContent = STAGE_LABELS[stage] ?? `${stage}…`;
  },
  stage(result) {
    if (result.stage !== 'input') return;
    viewer?.setMesh(result);
    showInfo(result.info);
    lastRepair = result.info.repair ?? null;
  },
  done({ elapsedMs }) {
    loads += 1;
    setBusy(false);
    const changes = lastRepair ? Object.values(lastRepair).reduce((a, b) => a + b, 0) : 0;
    ui.modelName.textContent = `${input.name} · ${elapsedMs} ms${lastRepair ? ` · repaired (${changes} ${changes === 1 ? "change" : "changes"})` : ''}`;
    document.body.dataset.model = input.name;
    document.body.dataset.loads = String(loads);
    document.body.dataset.state = 'ready';
    document.body.dataset.runs = String(++runs);
  },
  error({ message, code }) {
    setBusy(false);
    // Invalid meshes (not unreadable files or bad options) may be repairable.
    const repairable = !ui.repair.checked && !['parse_error', 'invalid_option', 'internal', 'worker'].includes(code);
    const hint = repairable ? ' Tick “Repair input” to try fixing it.' : '';
    showError(`Could not open ${input?.name ?? 'the file'}: ${message}.${hint}`.replace('..', '.'));
    document.body.dataset.state = 'error';
    document.body.dataset.runs = String(++runs);
  },
});

/** Runs the pipeline on a file's bytes with the current options. */
function run(name, bytes) {
  input = { name, bytes };
  showError(null);
  setBusy(true);
  document.body.dataset.state = 'loading';
  pipeline.run(name, bytes, currentOptions(name));
}

function currentOptions(name) {
  const options = {};
  const angle = Number(ui.featureAngle.value);
  if (Number.isFinite(angle) && angle > 0 && angle < 180) options.featureAngle = angle;
  const extension = name.split('.').pop().toLowerCase();
  if (['obj', 'off', 'stl', 'ply'].includes(extension)) options.format = extension;
  if (ui.repair.checked) options.repair = true;
  return options;
}

async function runFile(file) {
  try {
    run(file.name, await file.arrayBuffer());
  } catch (error) {
    showError(`Could not read ${file.name}: ${error.message}`);
  }
}

async function runDefault() {
  try {
    const response = await fetch(DEFAULT_MODEL.url);
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    run(DEFAULT_MODEL.name, await response.arrayBuffer());
  } catch (error) {
    showError(`Could not fetch the default model: ${error.message}`);
    document.body.dataset.state = 'error';
    document.body.dataset.runs = String(++runs);
  }
}

function showInfo(info) {
  for (const dd of ui.info.querySelectorAll('dd[data-key]')) {
    const value = info[dd.dataset.key];
    dd.dataset.value = String(value);
    dd.textContent = dd.dataset.key === 'bbox_diagonal' ? formatReal(value) : value.toLocaleString('en-US');
  }
}

function formatReal(x) {
  return Math.abs(x) >= 1e-3 && Math.abs(x) < 1e6 ? x.toPrecision(5) : x.toExponential(3);
}

function showError(message) {
  ui.error.textContent = message ?? '';
  ui.error.hidden = !message;
}

function setBusy(busy) {
  ui.progress.hidden = !busy;
  if (busy) ui.progressText.textContent = 'Starting…';
}

// ---- controls ---------------------------------------------------------------

ui.fileInput.addEventListener('change', () => {
  const file = ui.fileInput.files?.[0];
  if (file) runFile(file);
  ui.fileInput.value = ''; // choosing the same file again still fires 'change'
});
ui.defaultModel.addEventListener('click', runDefault);
for (const control of [ui.featureAngle, ui.repair]) {
  control.addEventListener('change', () => {
    if (input) run(input.name, input.bytes);
  });
}
for (const [option, box] of Object.entries(ui.toggles)) {
  box.addEventListener('change', () => viewer?.setOptions({ [option]: box.checked }));
}
ui.resetView.addEventListener('click', () => viewer?.frameMesh());
viewer?.setOptions(Object.fromEntries(Object.entries(ui.toggles).map(([k, box]) => [k, box.checked])));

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

runDefault();
