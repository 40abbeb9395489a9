// Native and wasm in one run: for every mesh, the native bench_stages and
// its wasm32-wasip1 build (under Node's WASI, via wasi-run.mjs) each measure
// the mesh in a fresh process (`--one`), one right after the other so both
// see the same machine load; prints the median ms of every stage for both
// and the wasm/native ratio (table on stderr, JSON on stdout).
//
//   node bench/run.mjs [--runs N] [--warmup W] [--scaling] [--scaling-levels 1,2,3,5]
//                      [--scaling-runs R]
//                      [--scaling-warmup W] [--scaling-mesh MESH] [--native-only] [MESH...]
//
// Expects both builds (bench/run.sh makes them). The build folder is
// $CARGO_TARGET_DIR, or ./target.
import { spawnSync } from 'node:child_process';
import { existsSync, readdirSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { loadavg } from 'node:os';

const argv = process.argv.slice(2);
const opt = { runs: '5', warmup: '1', scalingRuns: '3', scalingWarmup: '1', levels: '1,2,3,5', scaling: false, nativeOnly: false,
  scalingMesh: '../shared/meshes/fandisk.off' };
const meshes = [];
while (argv.length) {
  const a = argv.shift();
  if (a === '--runs') opt.runs = argv.shift();
  else if (a === '--warmup') opt.warmup = argv.shift();
  else if (a === '--scaling') opt.scaling = true;
  else if (a === '--scaling-levels') { opt.scaling = true; opt.levels = argv.shift(); }
  else if (a === '--scaling-runs') opt.scalingRuns = argv.shift();
  else if (a === '--scaling-warmup') opt.scalingWarmup = argv.shift();
  else if (a === '--scaling-mesh') { opt.scaling = true; opt.scalingMesh = argv.shift(); }
  else if (a === '--native-only') opt.nativeOnly = true;
  else if (a.startsWith('--')) { console.error(`unknown option ${a}`); process.exit(2); }
  else meshes.push(a);
}
if (meshes.length === 0 && !opt.scaling) {
  const dir = '../shared/meshes';
  if (existsSync(dir)) {
    for (const f of readdirSync(dir).sort()) if (/\.(off|obj|stl|ply)$/.test(f)) meshes.push(join(dir, f));
  } else console.error(`note: ${dir} not found and no mesh given`);
}

const target = process.env.CARGO_TARGET_DIR || 'target';
const nativeExe = join(target, 'release', 'bench_stages');
const wasmModule = join(target, 'wasm32-wasip1', 'release', 'bench_stages.wasm');
const here = dirname(new URL(import.meta.url).pathname);

// The last stdout line of a child, parsed; or an error record.
function runChild(cmd, args, spec) {
  const r = spawnSync(cmd, args, { stdio: ['ignore', 'pipe', 'inherit'], maxBuffer: 1 << 28, encoding: 'utf8' });
  const last = (r.stdout || '').trim().split('\n').pop();
  const why = r.error ? r.error.message : `exit status ${r.status}${r.signal ? ` (signal ${r.signal})` : ''}`;
  try {
    const result = last ? JSON.parse(last) : null;
    // A complete result line counts even if the process died afterwards
    // (Node 20 has crashed in teardown after a large wasm run); it is noted.
    if (result && result.mesh) return r.status === 0 ? result : { ...result, process_exit: why };
  } catch (_) { /* fall through */ }
  return { mesh: spec.name, error: { code: 'bench', stage: 'process', message: why } };
}

function measure(spec, runs, warmup) {
  const common = ['--subdivide', String(spec.k), '--runs', runs, '--warmup', warmup];
  const native = runChild(nativeExe, ['--one', spec.path, ...common], spec);
  if (opt.nativeOnly) return { native };
  const wasiRun = join(here, 'wasi-run.mjs');
  const wasm = runChild(process.execPath, ['--no-warnings', wasiRun, wasmModule, '--meshes', resolve(dirname(spec.path)),
    '--one', `/meshes/${basename(spec.path)}`, ...common], spec);
  return { native, wasm };
}

const short = { cross_field: 'field', quantization: 'quant', extraction: 'extract' };
const fmt = (v, d = 1) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '-').padStart(8);
let stages = null;

function ratios(pair) {
  const out = {};
  for (const s of stages) {
    const n = pair.native?.median_ms?.[s], w = pair.wasm?.median_ms?.[s];
    out[s] = n > 0 && w > 0 ? w / n : null;
  }
  return out;
}

function header() {
  console.error(`${'mesh'.padEnd(22)} ${'build'.padEnd(6)} ${'F'.padStart(7)} valid${stages.map((s) => ` ${(short[s] || s).padStart(8)}`).join('')} ${'peak MiB'.padStart(8)}  note`);
}

function rows(spec, pair) {
  for (const build of ['native', 'wasm']) {
    const r = pair[build];
    if (!r) continue;
    const valid = r.valid === true ? 'yes' : r.valid === false ? 'no' : '-';
    const mib = typeof r.peak_memory_bytes === 'number' ? r.peak_memory_bytes / 2 ** 20 : null;
    const note = r.error ? `failed in ${r.error.stage}: [${r.error.code}] ${r.error.message}` : (r.invalid_reason || '');
    console.error(`${spec.name.padEnd(22)} ${build.padEnd(6)} ${String(r.faces ?? '-').padStart(7)} ${valid.padStart(5)}${stages.map((s) => ` ${fmt(r.median_ms?.[s])}`).join('')} ${fmt(mib)}  ${note}`);
  }
  if (pair.wasm) {
    const q = ratios(pair);
    const mem = pair.native?.peak_memory_bytes > 0 && pair.wasm?.peak_memory_bytes > 0
      ? pair.wasm.peak_memory_bytes / pair.native.peak_memory_bytes : null;
    console.error(`${spec.name.padEnd(22)} ${'ratio'.padEnd(6)} ${''.padStart(7)} ${''.padStart(5)}${stages.map((s) => ` ${fmt(q[s], 2)}`).join('')} ${fmt(mem, 2)}  wasm/native`);
  }
}

// Least-squares slope of ln t against ln F over the points with t > 0.
function exponent(points) {
  const p = points.filter(([n, t]) => n > 0 && t > 0).map(([n, t]) => [Math.log(n), Math.log(t)]);
  if (p.length < 2) return null;
  const mx = p.reduce((a, [x]) => a + x, 0) / p.length, my = p.reduce((a, [, y]) => a + y, 0) / p.length;
  const sxx = p.reduce((a, [x]) => a + (x - mx) ** 2, 0), sxy = p.reduce((a, [x, y]) => a + (x - mx) * (y - my), 0);
  return sxx > 0 ? sxy / sxx : null;
}

function series(specs, runs, warmup) {
  const results = [];
  for (const spec of specs) {
    const pair = measure(spec, runs, warmup);
    stages ??= pair.native?.stages || pair.wasm?.stages;
    if (stages) {
      if (results.length === 0) header();
      rows(spec, pair);
    }
    results.push({ mesh: spec.name, path: spec.path, subdivide: spec.k, ...pair, ratio: stages && pair.wasm ? ratios(pair) : null });
  }
  return results;
}

const git = (args) => spawnSync('git', args, { encoding: 'utf8' }).stdout?.trim() || null;
const out = {
  revision: git(['rev-parse', '--short', 'HEAD']),
  uncommitted_changes: (git(['status', '--porcelain', '--untracked-files=no']) || '') !== '',
  loadavg_before: loadavg(),
  runs: Number(opt.runs),
  warmup: Number(opt.warmup),
};
console.error(`revision ${out.revision}${out.uncommitted_changes ? ' (+ uncommitted changes)' : ''}; load average ${out.loadavg_before.map((l) => l.toFixed(2)).join(' ')}`);
console.error(`median ms per stage over ${opt.runs} runs after ${opt.warmup} warm-up (param = cut + layout + poisson + quant + rest)`);
out.results = series(meshes.map((path) => ({ path, k: 1, name: basename(path) })), opt.runs, opt.warmup);

if (opt.scaling) {
  const specs = opt.levels.split(',').map(Number).map((k) => ({ path: opt.scalingMesh, k, name: `${basename(opt.scalingMesh)} k=${k}` }));
  console.error(`\nscaling series: ${basename(opt.scalingMesh)} split k×k per triangle, ${opt.scalingRuns} runs after ${opt.scalingWarmup} warm-up`);
  const results = series(specs, opt.scalingRuns, opt.scalingWarmup);
  const exponents = {};
  for (const build of opt.nativeOnly ? ['native'] : ['native', 'wasm']) {
    exponents[build] = {};
    for (const s of stages || []) {
      exponents[build][s] = exponent(results.map((r) => [r[build]?.faces, r[build]?.median_ms?.[s]]));
    }
    console.error(`${`fitted exponent, ${build}`.padEnd(44)}${(stages || []).map((s) => ` ${fmt(exponents[build][s], 2)}`).join('')}`);
  }
  out.scaling = { runs: Number(opt.scalingRuns), results, exponents };
}
out.loadavg_after = loadavg();
console.error(`load average after: ${out.loadavg_after.map((l) => l.toFixed(2)).join(' ')}`);
console.log(JSON.stringify(out));
