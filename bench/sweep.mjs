// The density sweep of issue 18: every mesh is remeshed by the CLI with its
// defaults, then at 0.25×, 0.5×, 2× and 4× the quad count the defaults gave
// (`--faces`), and each run is classed by what its report says:
//   structural  the output has a flipped quad or a scaled Jacobian ≤ 0
//   bounds      it misses a quality bound (Hausdorff ≥ 1%, features < 95%,
//               min scaled Jacobian ≤ 0.2)
//   error       a typed error (exit 2 or 3) or an internal one (exit 4),
//               with the CLI's `error [code]` line
//   crash       any other exit: a panic or a signal
// and whether a refinement pass or a retry ran. A table goes to stderr, the
// runs as JSON to stdout. It measures; it asserts nothing (see bench/README.md).
//
//   node bench/sweep.mjs [--jobs N] [--factors 0.25,0.5,2,4] [MESH...]
//
// With no mesh, every mesh of ../shared/meshes and ../shared/meshes/wild.
// Organic files keep only their boundaries as features, as tests/wild.rs
// runs them. Expects the release CLI (cargo build --release); the build
// folder is $CARGO_TARGET_DIR, or ./target.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';

const argv = process.argv.slice(2);
let jobs = 1;
let factors = [0.25, 0.5, 2, 4];
const meshes = [];
while (argv.length) {
  const a = argv.shift();
  if (a === '--jobs') jobs = Math.max(1, Number(argv.shift()));
  else if (a === '--factors') factors = argv.shift().split(',').map(Number);
  else if (a.startsWith('--')) { console.error(`unknown option ${a}`); process.exit(2); }
  else meshes.push(a);
}
if (meshes.length === 0) {
  for (const dir of ['../shared/meshes', '../shared/meshes/wild']) {
    if (!existsSync(dir)) continue;
    for (const f of readdirSync(dir).sort()) if (/\.(off|obj|stl|ply)$/i.test(f)) meshes.push(join(dir, f));
  }
}
// The wild set's organic files (../shared/meshes/wild/SOURCES.md): their
// creases are the faceting of a scan, so they keep their boundaries only.
const ORGANIC = new Set(['busted.STL', 'dino.off', 'face.obj']);

const cli = join(process.env.CARGO_TARGET_DIR || 'target', 'release', 'ricciquad');
if (!existsSync(cli)) { console.error(`${cli} not found: run cargo build --release first`); process.exit(2); }
const scratch = mkdtempSync(join(tmpdir(), 'ricciquad-sweep-'));
const noFeatures = join(scratch, 'no-features.txt');
writeFileSync(noFeatures, '');

// One CLI run; resolves to its record.
function remesh(mesh, faces) {
  const name = basename(mesh);
  const tag = `${name}-${faces ?? 'default'}`;
  const out = join(scratch, `${tag}.obj`);
  const report = join(scratch, `${tag}.json`);
  const args = ['remesh', mesh, '-o', out, '--report', report];
  if (faces !== undefined) args.push('--faces', String(faces));
  if (ORGANIC.has(name)) args.push('--features', noFeatures, '--replace-features');
  const start = process.hrtime.bigint();
  return new Promise((resolve) => {
    const child = spawn(cli, args, { stdio: ['ignore', 'ignore', 'pipe'] });
    let stderr = '';
    child.stderr.on('data', (d) => { stderr += d; });
    child.on('close', (code, signal) => {
      const seconds = Number(process.hrtime.bigint() - start) / 1e9;
      const record = { mesh: name, faces: faces ?? null, code, signal, seconds };
      if (code === 0) Object.assign(record, summarize(JSON.parse(readFileSync(report, 'utf8'))));
      else record.error = stderr.trim().split('\n').pop() || '';
      rmSync(out, { force: true });
      rmSync(report, { force: true });
      resolve(record);
    });
  });
}

// What the table shows of a report.
function summarize(r) {
  const q = r.quad;
  const passes = [];
  for (const c of r.components) {
    if (c.refinement?.length) passes.push(`ref${c.refinement.length}`);
    if (c.curvature_retry) passes.push('curv');
    if (c.density_retry) passes.push('dens');
  }
  const minSj = q.scaled_jacobian.min;
  const hausdorff = q.hausdorff.relative;
  const features = q.feature_preservation.fraction;
  const structural = q.flipped_quads > 0 || !(minSj > 0);
  const bounds = structural || !(hausdorff < 0.01) || !(features >= 0.95) || !(minSj > 0.2);
  return { quads: q.quads, flipped: q.flipped_quads, minSj, hausdorff, features, structural, bounds, passes };
}

function classOf(run) {
  if (run.code === 0) return run.structural ? 'structural' : run.bounds ? 'bounds' : 'ok';
  return run.code === 2 || run.code === 3 || run.code === 4 ? 'error' : 'crash';
}

// Runs `tasks` (functions returning promises) at most `jobs` at a time, in order.
async function pool(tasks) {
  const results = new Array(tasks.length);
  let next = 0;
  const worker = async () => {
    while (next < tasks.length) {
      const i = next++;
      results[i] = await tasks[i]();
    }
  };
  await Promise.all(Array.from({ length: Math.min(jobs, tasks.length) }, worker));
  return results;
}

function row(run, factor) {
  const cls = classOf(run);
  const head = `${run.mesh.padEnd(22)} ${String(factor).padStart(5)}× ${String(run.faces ?? '').padStart(6)} ${run.seconds.toFixed(1).padStart(6)} s  ${cls.padEnd(10)}`;
  if (run.code !== 0) return `${head} ${run.error ?? run.signal}`;
  const h = (100 * run.hausdorff).toFixed(2);
  return `${head} quads ${String(run.quads).padStart(6)}  flipped ${run.flipped}  min SJ ${run.minSj.toFixed(3)}  H ${h}%  features ${run.features.toFixed(3)}  ${run.passes.join(' ')}`;
}

const defaults = await pool(meshes.map((m) => () => remesh(m)));
const sweep = [];
defaults.forEach((run) => sweep.push({ factor: 1, run }));
const scaled = [];
for (const d of defaults) {
  if (d.code !== 0) continue;
  for (const factor of factors) scaled.push({ factor, mesh: meshes[defaults.indexOf(d)], faces: Math.max(1, Math.round(d.quads * factor)) });
}
const runs = await pool(scaled.map((s) => () => remesh(s.mesh, s.faces)));
scaled.forEach((s, i) => sweep.push({ factor: s.factor, run: runs[i] }));
sweep.sort((a, b) => a.run.mesh.localeCompare(b.run.mesh) || a.factor - b.factor);
for (const { factor, run } of sweep) console.error(row(run, factor));
const counts = {};
for (const { run } of sweep) counts[classOf(run)] = (counts[classOf(run)] || 0) + 1;
console.error(`\n${sweep.length} runs: ${Object.entries(counts).map(([k, v]) => `${v} ${k}`).join(', ')}`);
console.log(JSON.stringify({ factors: [1, ...factors], counts, runs: sweep.map(({ factor, run }) => ({ factor, ...run })) }, null, 1));
rmSync(scratch, { recursive: true, force: true });
