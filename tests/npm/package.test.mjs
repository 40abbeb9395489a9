// Consumer tests of the npm package, as a user gets it: `npm pack`, install
// the tarball into a scratch project in a temporary folder (with pinned
// typescript and esbuild from the registry), then
//   (a) Node: the README/issue contract on fandisk, as an ESM script;
//   (b) TypeScript: `tsc --noEmit` of a strict file using the declarations;
//   (c) browser: a tiny page bundled by esbuild, run in headless Chromium
//       through playwright-core (the system's Chromium; never a download).
//
// Run: node --test tests/npm/   (npm test runs it after building the wasm)
// RICCIQUAD_REUSE_WASM=1 makes `npm pack` reuse www/pkg/ instead of rebuilding.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync, mkdirSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { dirname, extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
// Pinned so a registry release cannot change what this test checks.
const DEV_DEPENDENCIES = { typescript: '5.9.3', esbuild: '0.25.9' };

// The issue's mesh; the bundled model when the shared meshes are absent.
const SHARED_FANDISK = join(ROOT, '..', 'shared', 'meshes', 'fandisk.off');
const ISSUE_MESH = existsSync(SHARED_FANDISK)
  ? { path: SHARED_FANDISK, file: 'fandisk.off', format: 'off', faces: 7000 }
  : { path: join(ROOT, 'www', 'models', 'spot.obj'), file: 'spot.obj', format: 'obj', faces: 3000 };
if (ISSUE_MESH.file !== 'fandisk.off') console.log('note: ../shared/meshes is missing; the issue contract runs on www/models/spot.obj');
// The session test's mesh (issue 19): skipped when the shared meshes are absent.
const SHARED_SPHERE = join(ROOT, '..', 'shared', 'meshes', 'sphere.obj');
// Generated, so it needs no shared files; a clean genus-1 mesh of 2304 vertices.
const MESH = { file: 'torus.off', format: 'off', faces: 2000 };

let scratch;
let tarball;

/** Runs a command, returning stdout; on failure the error carries stdout and stderr. */
function run(command, args, cwd, extraEnv = {}) {
  try {
    return execFileSync(command, args, { cwd, encoding: 'utf8', env: { ...process.env, ...extraEnv }, stdio: ['ignore', 'pipe', 'pipe'], maxBuffer: 64 << 20 });
  } catch (error) {
    throw new Error(`${command} ${args.join(' ')} failed:\n${error.stdout ?? ''}\n${error.stderr ?? ''}`);
  }
}

before(() => {
  scratch = mkdtempSync(join(tmpdir(), 'ricciquad-consumer-'));
  // The build runs here rather than as npm's prepack, whose output would mix with --json.
  run('bash', ['scripts/build-package.sh'], ROOT);
  const packed = JSON.parse(run('npm', ['pack', '--json', '--ignore-scripts', '--pack-destination', scratch], ROOT));
  tarball = { ...packed[0], path: join(scratch, packed[0].filename) };
  const project = join(scratch, 'app');
  mkdirSync(project);
  writeFileSync(
    join(project, 'package.json'),
    JSON.stringify({ name: 'consumer', private: true, type: 'module', dependencies: { ricciquad: `file:${tarball.path}` }, devDependencies: DEV_DEPENDENCIES }, null, 2),
  );
  run('npm', ['install', '--no-audit', '--no-fund', '--loglevel=error'], project);
  copyFileSync(ISSUE_MESH.path, join(project, ISSUE_MESH.file));
  writeFileSync(join(project, MESH.file), torusOFF());
  scratch = project;
});

after(() => {
  if (scratch && !process.env.KEEP_SCRATCH) rmSync(dirname(scratch), { recursive: true, force: true });
});

test('the tarball holds only runtime files', () => {
  const files = tarball.files.map((f) => f.path).sort();
  console.log(`tarball ${tarball.filename}: ${tarball.size} bytes packed, ${tarball.unpackedSize} unpacked`);
  for (const f of tarball.files) console.log(`  ${String(f.size).padStart(9)}  ${f.path}`);
  const wasm = join(scratch, 'node_modules', 'ricciquad', 'dist', 'ricciquad_bg.wasm');
  const gzipped = run('bash', ['-c', 'gzip -9 -c "$0" | wc -c', wasm], scratch).trim();
  console.log(`  ricciquad_bg.wasm gzipped: ${gzipped} bytes`);
  for (const required of ['package.json', 'README.md', 'CHANGELOG.md', 'js/index.d.ts', 'js/node.js', 'js/browser.js', 'js/worker.js', 'dist/ricciquad.js', 'dist/ricciquad_bg.wasm']) {
    assert.ok(files.includes(required), `${required} is in the tarball`);
  }
  const allowed = /^(package\.json|README\.md|CHANGELOG\.md|LICENSE[-\w.]*|js\/[\w-]+\.(js|d\.ts)|dist\/ricciquad(\.js|_bg\.wasm))$/;
  assert.deepEqual(files.filter((f) => !allowed.test(f)), [], 'no dev files (sources, tests, scripts, www) in the tarball');
});

test('(a) Node ESM: the contract of the issue, all quads (generated torus)', () => contract(MESH));
test(`(a) Node ESM: the contract of the issue on ${ISSUE_MESH.file}`, () => contract(ISSUE_MESH));

/** The issue's contract verbatim on `MESH`, with its checks. */
function contract(MESH) {
  // The issue's contract verbatim, with the mesh's name and format filled in.
  const script = `
import { readFileSync } from 'node:fs';
import { init, remesh } from 'ricciquad';
await init();                                   // no-op where nothing needs loading
const result = remesh(readFileSync(${JSON.stringify(MESH.file)}), { format: ${JSON.stringify(MESH.format)}, faces: ${MESH.faces} });
result.positions;                 // Float32Array or Float64Array, 3 per vertex
result.quads;                     // Uint32Array, 4 per quad
result.report.quad.non_quads;     // 0
const obj = result.toOBJ();       // string
const summary = {
  positionsType: result.positions.constructor.name,
  positionsLength: result.positions.length,
  quadsType: result.quads.constructor.name,
  quadsLength: result.quads.length,
  maxIndex: result.quads.reduce((m, i) => Math.max(m, i), 0),
  finite: result.positions.every(Number.isFinite),
  report: { nonQuads: result.report.quad.non_quads, quads: result.report.quad.quads, vertices: result.report.quad.vertices, inputFaces: result.report.input.faces },
  objType: typeof obj,
  objVertices: obj.split('\\n').filter((l) => l.startsWith('v ')).length,
  objQuads: obj.split('\\n').filter((l) => /^f( \\d+){4}$/.test(l)).length,
  objFaces: obj.split('\\n').filter((l) => l.startsWith('f ')).length,
};
result.free();
result.free(); // idempotent
summary.afterFree = result.quads.length === summary.quadsLength;
console.log(JSON.stringify(summary));
`;
  writeFileSync(join(scratch, `contract-${MESH.file}.mjs`), script);
  const summary = JSON.parse(run('node', [`contract-${MESH.file}.mjs`], scratch).trim().split('\n').pop());
  assert.ok(['Float32Array', 'Float64Array'].includes(summary.positionsType), `positions is a float array, not ${summary.positionsType}`);
  assert.equal(summary.quadsType, 'Uint32Array');
  assert.equal(summary.positionsLength % 3, 0);
  assert.equal(summary.quadsLength % 4, 0);
  const vertices = summary.positionsLength / 3;
  const quads = summary.quadsLength / 4;
  assert.ok(quads > 0.5 * MESH.faces && quads < 2 * MESH.faces, `${quads} quads, near the ${MESH.faces} asked for`);
  assert.ok(summary.maxIndex < vertices, 'every quad index names a vertex');
  assert.ok(summary.finite, 'finite positions');
  assert.equal(summary.report.nonQuads, 0, 'all quads');
  assert.equal(summary.report.quads, quads, 'the report counts the returned quads');
  assert.equal(summary.objType, 'string');
  assert.equal(summary.objVertices, vertices, 'toOBJ writes every vertex');
  assert.equal(summary.objFaces, quads, 'toOBJ writes every face');
  assert.equal(summary.objQuads, quads, 'every OBJ face has 4 corners');
  assert.ok(summary.afterFree, 'the JS arrays survive free()');
}

test('(a) Node: every file of tests/data/bad gets its expected error code from remesh (issue 8)', () => {
  const dir = join(ROOT, 'tests', 'data', 'bad');
  const expected = readFileSync(join(dir, 'EXPECTED'), 'utf8')
    .split('\n')
    .filter((line) => line.trim() && !line.startsWith('#'))
    .map((line) => line.trim().split(/\s+/));
  const script = `
import { readFileSync } from 'node:fs';
import { init, remesh } from 'ricciquad';
await init();
const out = [];
for (const [file] of ${JSON.stringify(expected)}) {
  const bytes = readFileSync(${JSON.stringify(dir)} + '/' + file);
  // As the command line does: the format from the file's extension, else sniffed.
  const ext = file.split('.').pop();
  const options = ['obj', 'off', 'stl', 'ply'].includes(ext) ? { format: ext } : {};
  const start = performance.now();
  try {
    remesh(bytes, options);
    out.push({ file, code: null, ms: performance.now() - start });
  } catch (e) {
    out.push({ file, code: e.code, isError: e instanceof Error, message: e.message, ms: performance.now() - start });
  }
}
console.log(JSON.stringify(out));
`;
  writeFileSync(join(scratch, 'bad-corpus.mjs'), script);
  const results = JSON.parse(run('node', ['bad-corpus.mjs'], scratch).trim().split('\n').pop());
  assert.equal(results.length, expected.length);
  for (const [i, [file, code]] of expected.entries()) {
    const r = results[i];
    assert.equal(r.code, code, `${file}: expected ${code}, got ${r.code} (${r.message})`);
    assert.ok(r.isError && r.message.length > 0, `${file}: a JS Error with a message`);
    assert.ok(r.ms < 5000, `${file}: answered in ${r.ms.toFixed(0)} ms`);
  }
  console.log(`# bad corpus through JS: ${results.length} files, slowest ${Math.max(...results.map((r) => r.ms)).toFixed(0)} ms`);
});

test('(a) Node: inputs, option errors and the worker helper', () => {
  const script = `
import { readFileSync } from 'node:fs';
import { init, remesh, remeshInWorker, meshInfo, version } from 'ricciquad';
await init();
const out = {};
out.version = version();
// A tetrahedron as typed arrays, and as OFF text: the same mesh.
const positions = new Float64Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1]);
const indices = new Uint32Array([0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
const off = 'OFF\\n4 4 0\\n0 0 0\\n1 0 0\\n0 1 0\\n0 0 1\\n3 0 2 1\\n3 0 1 3\\n3 0 3 2\\n3 1 2 3\\n';
out.arrays = meshInfo({ positions, indices });
out.text = meshInfo(off, { format: 'off' });
out.bytes = meshInfo(new TextEncoder().encode(off).buffer);
function failure(f) {
  try { f(); return null; } catch (e) { return { name: e.name, code: e.code, option: e.option, message: e.message }; }
}
const file = readFileSync(${JSON.stringify(MESH.file)});
out.unknown = failure(() => remesh(file, { facez: 10 }));
out.wrongType = failure(() => remesh(file, { faces: '7000' }));
out.range = failure(() => remesh(file, { featureAngle: 200 }));
out.badIndex = failure(() => meshInfo({ positions, indices: new Uint32Array([0, 1, 9]) }));
out.badInput = failure(() => remesh(42));
out.parse = failure(() => meshInfo('this is not a mesh', { format: 'off' }));
// The worker helper: aborted before it starts, then a full run whose progress is reported.
const controller = new AbortController();
controller.abort();
out.aborted = await remeshInWorker(file, { format: ${JSON.stringify(MESH.format)} }, { signal: controller.signal }).then(() => null, (e) => e.name);
const late = new AbortController();
const pending = remeshInWorker(file, { format: ${JSON.stringify(MESH.format)}, faces: ${MESH.faces} }, { signal: late.signal, onProgress: () => late.abort() });
out.abortedDuringRun = await pending.then(() => null, (e) => e.name);
const events = [];
const viaWorker = await remeshInWorker(file, { format: ${JSON.stringify(MESH.format)}, faces: ${MESH.faces} }, { onProgress: (e) => events.push(e) });
const direct = remesh(file, { format: ${JSON.stringify(MESH.format)}, faces: ${MESH.faces} });
out.worker = { quads: viaWorker.quads.length / 4, nonQuads: viaWorker.report.quad.non_quads, sameAsDirect: viaWorker.quads.length === direct.quads.length && viaWorker.positions.every((x, i) => x === direct.positions[i]), objFaces: viaWorker.toOBJ().split('\\n').filter((l) => l.startsWith('f ')).length };
out.events = events;
direct.free();
// Node 20 has Symbol.dispose but not the \`using\` syntax: call it directly.
const disposable = remesh(file, { format: ${JSON.stringify(MESH.format)}, faces: 500 });
disposable[Symbol.dispose]();
disposable.free();
out.disposableQuads = disposable.quads.length / 4;
out.disposedOBJFaces = disposable.toOBJ().split('\\n').filter((l) => l.startsWith('f ')).length;
console.log(JSON.stringify(out));
`;
  writeFileSync(join(scratch, 'details.mjs'), script);
  const out = JSON.parse(run('node', ['details.mjs'], scratch).trim().split('\n').pop());
  const pkg = JSON.parse(readFileSync(join(ROOT, 'package.json'), 'utf8'));
  assert.equal(out.version, pkg.version, 'the wasm version is the package version');
  for (const info of [out.arrays, out.text, out.bytes]) {
    assert.equal(info.vertices, 4);
    assert.equal(info.faces, 4);
    assert.equal(info.genus, 0);
    assert.equal(info.boundary_loops, 0);
  }
  assert.equal(out.unknown?.code, 'invalid_option');
  assert.equal(out.unknown.option, 'facez');
  assert.match(out.unknown.message, /unknown option/);
  assert.equal(out.wrongType?.name, 'TypeError');
  assert.equal(out.wrongType.option, 'faces');
  assert.equal(out.range?.name, 'RangeError');
  assert.equal(out.range.option, 'featureAngle');
  assert.equal(out.badIndex?.option, 'input.indices');
  assert.equal(out.badInput?.name, 'TypeError');
  assert.equal(out.parse?.code, 'parse_error', `an unreadable file is a parse_error, got ${JSON.stringify(out.parse)}`);
  assert.equal(out.aborted, 'AbortError');
  assert.equal(out.abortedDuringRun, 'AbortError');
  assert.equal(out.worker.nonQuads, 0);
  assert.ok(out.worker.sameAsDirect, 'the worker computes the same mesh as a direct call');
  assert.equal(out.worker.objFaces, out.worker.quads);
  assert.ok(out.events.length >= 6, `a progress event per stage, got ${out.events.length}`);
  const fractions = out.events.map((e) => e.fraction);
  assert.ok(fractions.every((f, i) => f >= 0 && f <= 1 && (i === 0 || f >= fractions[i - 1])), `fractions rise within [0, 1]: ${fractions}`);
  assert.equal(fractions.at(-1), 1, 'the last event completes the run');
  assert.ok(out.events.some((e) => e.stage === 'ricci' && typeof e.residual === 'number'), 'the ricci event carries its residual');
  assert.ok(out.disposableQuads > 0);
  assert.equal(out.disposedOBJFaces, out.disposableQuads, 'toOBJ still works from the arrays after dispose');
});

test('(a) Node: a session on sphere.obj: a stroke and a feature loop along a great circle, re-runs and errors (issue 19)', { skip: !existsSync(SHARED_SPHERE) && 'no ../shared/meshes/sphere.obj' }, () => {
  copyFileSync(SHARED_SPHERE, join(scratch, 'sphere.obj'));
  const script = `
import { readFileSync } from 'node:fs';
import { init, createSession, Session } from 'ricciquad';
await init();
const text = readFileSync('sphere.obj', 'utf8');
// The input as the session numbers it (a clean file: the weld merges nothing).
const points = [], faces = [];
for (const line of text.split('\\n')) {
  const f = line.trim().split(/\\s+/);
  if (f[0] === 'v') points.push(f.slice(1, 4).map(Number));
  if (f[0] === 'f') faces.push(f.slice(1).map((c) => parseInt(c, 10) - 1));
}
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
const norm = (a) => Math.sqrt(dot(a, a));
const unit = (a) => scale(a, 1 / norm(a));
const lo = [0, 1, 2].map((k) => Math.min(...points.map((p) => p[k])));
const hi = [0, 1, 2].map((k) => Math.max(...points.map((p) => p[k])));
const diagonal = norm(sub(hi, lo));
const centre = scale([0, 1, 2].map((k) => lo[k] + hi[k]), 0.5);
const radius = points.reduce((s, p) => s + norm(sub(p, centre)), 0) / points.length;
// The great circle in the plane with normal (1,1,1)/√3.
const n = unit([1, 1, 1]), u = unit([1, -1, 0]), v = cross(n, u);
const at = (a) => [0, 1, 2].map((k) => centre[k] + radius * (u[k] * Math.cos(a) + v[k] * Math.sin(a)));
const samples = Array.from({ length: 257 }, (_, k) => at((2 * Math.PI * k) / 256));
const stroke = Float64Array.from(samples.flat());
function distanceToCircle(p) {
  const d = sub(p, centre), h = dot(d, n), r = norm(sub(d, scale(n, h)));
  return Math.hypot(h, r - radius);
}
function tangent(p) {
  const d = sub(p, centre);
  return unit(cross(n, sub(d, scale(n, dot(d, n)))));
}
/** Median angle (degrees, in [0°, 45°]) between the circle and the quad edges whose midpoint is within 0.1·radius of it, in the sphere's tangent plane: the nearest of the quads' two directions. */
function medianAngle(result) {
  const P = (i) => [result.positions[3 * i], result.positions[3 * i + 1], result.positions[3 * i + 2]];
  const angles = [];
  for (const [a, b] of quadEdges(result)) {
    const m = scale([0, 1, 2].map((k) => P(a)[k] + P(b)[k]), 0.5);
    if (distanceToCircle(m) >= 0.1 * radius) continue;
    const normal = unit(sub(m, centre));
    const flat = (d) => unit(sub(d, scale(normal, dot(d, normal))));
    const angle = (Math.acos(Math.min(1, Math.abs(dot(flat(sub(P(b), P(a))), flat(tangent(m)))))) * 180) / Math.PI;
    angles.push(Math.min(angle, 90 - angle));
  }
  angles.sort((x, y) => x - y);
  return angles[Math.floor(angles.length / 2)];
}
function quadEdges(result) {
  const seen = new Set(), edges = [];
  for (let q = 0; q < result.quads.length; q += 4) {
    for (let k = 0; k < 4; k++) {
      const a = result.quads[q + k], b = result.quads[q + ((k + 1) % 4)];
      const key = Math.min(a, b) * 1e7 + Math.max(a, b);
      if (!seen.has(key)) { seen.add(key); edges.push([a, b]); }
    }
  }
  return edges;
}
// The shortest edge path (Dijkstra on edge lengths) through the input vertices nearest to the circle's samples.
const neighbours = points.map(() => new Map());
for (const face of faces) face.forEach((a, k) => { const b = face[(k + 1) % face.length]; const l = norm(sub(points[a], points[b])); neighbours[a].set(b, l); neighbours[b].set(a, l); });
const nearest = (p) => points.reduce((best, q, i) => (norm(sub(q, p)) < norm(sub(points[best], p)) ? i : best), 0);
function shortestPath(from, to) {
  const dist = new Map([[from, 0]]), previous = new Map(), done = new Set();
  while (!done.has(to)) {
    let best = -1;
    for (const [i, d] of dist) if (!done.has(i) && (best < 0 || d < dist.get(best))) best = i;
    done.add(best);
    for (const [j, l] of neighbours[best]) if (!dist.has(j) || dist.get(best) + l < dist.get(j)) { dist.set(j, dist.get(best) + l); previous.set(j, best); }
  }
  const path = [to];
  while (path[0] !== from) path.unshift(previous.get(path[0]));
  return path;
}
const waypoints = samples.map(nearest).filter((w, k, all) => k === 0 || w !== all[k - 1]);
const loop = [waypoints[0]];
for (let k = 1; k < waypoints.length; k++) loop.push(...shortestPath(waypoints[k - 1], waypoints[k]).slice(1));
const pairs = [];
const pairKeys = new Set();
for (let k = 1; k < loop.length; k++) {
  const [a, b] = [loop[k - 1], loop[k]], key = Math.min(a, b) * 1e7 + Math.max(a, b);
  if (a !== b && !pairKeys.has(key)) { pairKeys.add(key); pairs.push([a, b]); }
}
/** Share of the loop's length within 0.5% of the diagonal of a quad edge (10 samples per edge). */
function featureShare(result) {
  const P = (i) => [result.positions[3 * i], result.positions[3 * i + 1], result.positions[3 * i + 2]];
  const segments = quadEdges(result).map(([a, b]) => [P(a), P(b)]);
  const toSegment = (p, [a, b]) => { const d = sub(b, a); const t = Math.max(0, Math.min(1, dot(sub(p, a), d) / dot(d, d))); return norm(sub(p, [0, 1, 2].map((k) => a[k] + t * d[k]))); };
  let near = 0, total = 0;
  for (const [a, b] of pairs) {
    const l = norm(sub(points[b], points[a]));
    for (let s = 0; s < 10; s++) {
      const t = (s + 0.5) / 10, p = [0, 1, 2].map((k) => points[a][k] + t * (points[b][k] - points[a][k]));
      total += l / 10;
      if (segments.some((seg) => toSegment(p, seg) < 0.005 * diagonal)) near += l / 10;
    }
  }
  return near / total;
}
function failure(f) {
  try { f(); return null; } catch (e) { return { name: e.name, code: e.code, message: e.message }; }
}
const ran = (result) => Object.keys(result.report.timings_ms).filter((k) => k !== 'total');
const out = { radius, diagonal, loopEdges: pairs.length };
const session = createSession(readFileSync('sphere.obj'), { format: 'obj' });
out.isSession = session instanceof Session;
const plain = session.remesh({ faces: 1500 });
out.plain = { quads: plain.quadCount, ran: ran(plain), median: medianAngle(plain) };
const denser = session.remesh({ faces: 2250 });
out.denser = { quads: denser.quadCount, ran: ran(denser) };
session.remesh({ faces: 1500 }).free();
session.setStrokes([stroke]);
const stroked = session.remesh();
out.stroked = { quads: stroked.quadCount, ran: ran(stroked), median: medianAngle(stroked) };
session.setStrokes([]);
session.editFeatures({ add: pairs });
const featured = session.remesh();
out.featured = { quads: featured.quadCount, ran: ran(featured), share: featureShare(featured), reportShare: featured.report.quad.feature_preservation.fraction, featureEdges: featured.report.input.feature_edges };
out.notAnEdge = failure(() => session.editFeatures({ add: [[0, points.length + 5]] }));
// Vertex 0 and the vertex farthest from it: no edge joins them.
const far = [0, points.reduce((best, p, i) => (norm(sub(p, points[0])) > norm(sub(points[best], points[0])) ? i : best), 0)];
out.notAnEdgeApart = failure(() => session.editFeatures({ remove: [far] }));
out.offSurface = failure(() => session.setStrokes([Float64Array.of(0, 0, 10 * radius, 0, 0.1, 10 * radius)]));
out.badPair = failure(() => session.editFeatures({ add: [[1, 2, 3]] }));
out.strokesKey = failure(() => session.remesh({ strokes: [stroke] }));
out.readingKey = failure(() => session.remesh({ format: 'obj' }));
const again = session.remesh();
out.afterErrors = { quads: again.quadCount, sameAsFeatured: again.quadCount === featured.quadCount && again.positions.every((x, i) => x === featured.positions[i]) };
session.editFeatures({ clear: true });
const cleared = session.remesh();
out.cleared = { sameAsPlain: cleared.quadCount === plain.quadCount && cleared.positions.every((x, i) => x === plain.positions[i]) };
session.free();
session[Symbol.dispose]();
out.freed = failure(() => session.remesh());
out.resultAfterFree = featured.quads.length / 4 === out.featured.quads;
console.log(JSON.stringify(out));
`;
  writeFileSync(join(scratch, 'session.mjs'), script);
  const out = JSON.parse(run('node', ['session.mjs'], scratch).trim().split('\n').pop());
  console.log(`sphere.obj (radius ${out.radius.toFixed(3)}), ${out.plain.quads} quads: median stroke-to-quad-edge angle ${out.stroked.median.toFixed(2)}° with the stroke, ${out.plain.median.toFixed(2)}° without`);
  console.log(`feature loop of ${out.loopEdges} input edges: ${(100 * out.featured.share).toFixed(1)}% of its length within 0.5% of the diagonal of a quad edge (report: ${(100 * out.featured.reportShare).toFixed(1)}% of all features), ${out.featured.quads} quads`);
  console.log(`stages run: first ${out.plain.ran.join(' ')}; density ${out.denser.ran.join(' ')}; stroke ${out.stroked.ran.join(' ')}; features ${out.featured.ran.join(' ')}`);
  assert.ok(out.isSession, 'createSession returns a Session');
  assert.ok(out.stroked.median < 8, `with the stroke the median angle is under 8°: ${out.stroked.median}`);
  assert.ok(out.plain.median > 16, `without it the quads ignore the circle: ${out.plain.median}`);
  assert.ok(out.featured.share >= 0.95, `the feature loop lies on quad edges: ${out.featured.share}`);
  assert.ok(out.featured.featureEdges >= out.loopEdges, 'the report counts the added feature edges');
  for (const stage of ['features', 'cross_field', 'ricci', 'param']) assert.ok(out.plain.ran.includes(stage), `the first run runs ${stage}`);
  for (const stage of ['features', 'retessellation', 'cross_field', 'ricci']) assert.ok(!out.denser.ran.includes(stage), `a density-only run skips ${stage}: ${out.denser.ran}`);
  assert.ok(out.denser.ran.includes('param') && out.denser.quads > out.plain.quads, 'and redoes the parameterization');
  assert.ok(!out.stroked.ran.includes('features') && out.stroked.ran.includes('cross_field'), `a stroke re-runs from the field: ${out.stroked.ran}`);
  assert.ok(out.featured.ran.includes('features'), `an edit re-runs from the features: ${out.featured.ran}`);
  assert.equal(out.notAnEdge?.code, 'not_an_edge', JSON.stringify(out.notAnEdge));
  assert.equal(out.notAnEdge.name, 'Error');
  assert.match(out.notAnEdge.message, /not joined by an edge/);
  assert.equal(out.notAnEdgeApart?.code, 'not_an_edge', JSON.stringify(out.notAnEdgeApart));
  assert.equal(out.offSurface?.code, 'stroke_off_surface', JSON.stringify(out.offSurface));
  assert.equal(out.badPair?.code, 'invalid_option');
  assert.equal(out.strokesKey?.code, 'invalid_option', 'strokes go through setStrokes');
  assert.equal(out.readingKey?.code, 'invalid_option', 'reading options go to createSession');
  assert.ok(out.afterErrors.sameAsFeatured, 'failed edits change nothing');
  assert.ok(out.cleared.sameAsPlain, 'clearing the edits gives the first result again');
  assert.equal(out.freed?.code, 'session_freed');
  assert.ok(out.resultAfterFree, 'results outlive their session');
});

test('(b) TypeScript: the declarations type-check a strict consumer', () => {
  writeFileSync(
    join(scratch, 'tsconfig.json'),
    JSON.stringify({
      compilerOptions: { strict: true, noEmit: true, target: 'ES2022', module: 'NodeNext', moduleResolution: 'NodeNext', lib: ['ES2022', 'DOM'], types: [], skipLibCheck: false, exactOptionalPropertyTypes: true, noUncheckedIndexedAccess: true },
      files: ['consumer.ts'],
    }),
  );
  writeFileSync(
    join(scratch, 'consumer.ts'),
    `import { init, remesh, remeshInWorker, meshInfo, version, createSession } from 'ricciquad';
import type { RemeshOptions, RemeshResult, RemeshReport, ProgressEvent, MeshInfo, RicciquadError, Session, SessionRemeshOptions } from 'ricciquad';

declare const bytes: Uint8Array;
await init();
const options: RemeshOptions = { format: 'off', faces: 7000, featureAngle: 35, repair: false, smallComponents: 'copy', validate: true };
const result: RemeshResult = remesh(bytes, options, (event: ProgressEvent) => {
  const fraction: number = event.fraction;
  const residual: number | null = event.residual;
  void fraction; void residual;
});
const positions: Float64Array = result.positions;
const quads: Uint32Array = result.quads;
const nonQuads: number = result.report.quad.non_quads;
const report: RemeshReport = result.report;
const hausdorff: number = report.quad.hausdorff.relative;
const residuals: number[] = report.ricci.residuals;
const skipped: 'drop' | 'copy' | undefined = report.skipped_components[0]?.action;
const obj: string = result.toOBJ();
result.free();
{
  using disposable = remesh({ positions: new Float32Array(9), indices: new Uint32Array([0, 1, 2]) });
  void disposable.quadCount;
}
const info: MeshInfo = meshInfo('OFF', { featureAngle: 30 });
const v: string = version();
const controller = new AbortController();
const later: Promise<RemeshResult> = remeshInWorker(bytes, { faces: 100 }, { signal: controller.signal, onProgress: (e) => void e.stage });
later.catch((error: RicciquadError) => error.code);

const session: Session = createSession(bytes, { format: 'off', featureAngle: 30 });
const sessionOptions: SessionRemeshOptions = { faces: 3000, retessellate: true };
const first: RemeshResult = session.remesh(sessionOptions);
session.editFeatures({ add: [[0, 1]], remove: [[2, 3]] });
session.editFeatures({ clear: true });
session.setStrokes([Float64Array.of(0, 0, 0, 1, 1, 1)]);
const fieldMs: number | undefined = session.remesh().report.timings_ms.cross_field;
const totalMs: number = first.report.timings_ms.total;
session.free();
{
  using disposableSession = createSession(bytes);
  void disposableSession;
}
// @ts-expect-error a session's remesh takes no reading options
session.remesh({ format: 'off' });
// @ts-expect-error strokes go through setStrokes
session.remesh({ strokes: [] });
// @ts-expect-error a pair has two indices
session.editFeatures({ add: [[0, 1, 2]] });
void [fieldMs, totalMs];

// Each of these must be a type error; an unused @ts-expect-error fails the check.
// @ts-expect-error unknown option
remesh(bytes, { facez: 10 });
// @ts-expect-error wrong type
remesh(bytes, { faces: '7000' });
// @ts-expect-error unknown format
remesh(bytes, { format: 'fbx' });
// @ts-expect-error meshInfo takes the input options only
meshInfo(bytes, { faces: 10 });
// @ts-expect-error the report is read-only
result.report = report;
// @ts-expect-error not an input
remesh(42);

void [positions, quads, nonQuads, hausdorff, residuals, skipped, obj, info, v];
`,
  );
  run(join(scratch, 'node_modules', '.bin', 'tsc'), ['--noEmit', '-p', 'tsconfig.json'], scratch);
});

test('(a) Node: a Rust panic is an Error with code internal, and the next call works', () => {
  // __testPanic is a test-only export (not in index.d.ts) that panics in Rust.
  const script = `
import { readFileSync } from 'node:fs';
import { remesh, meshInfo, __testPanic } from 'ricciquad';
const file = readFileSync(${JSON.stringify(MESH.file)});
const options = { format: ${JSON.stringify(MESH.format)}, faces: 500 };
const before = remesh(file, options); // a result of the instance that will trap
const out = { infoBefore: meshInfo(file, { format: options.format }).vertices };
try { __testPanic(); } catch (e) { out.caught = { name: e.name, code: e.code, panic: e.panic, message: e.message, runtimeError: e instanceof WebAssembly.RuntimeError }; }
const after = remesh(file, options);
out.after = { quads: after.quads.length / 4, nonQuads: after.report.quad.non_quads };
out.beforeQuads = before.quads.length / 4;
out.beforeOBJFaces = before.toOBJ().split('\\n').filter((l) => l.startsWith('f ')).length;
before.free(); // detached with its instance: harmless
after.free();
out.info = meshInfo(file, { format: options.format }).vertices;
try { __testPanic(); } catch (e) { out.second = e.code; }
out.third = remesh(file, options).quads.length / 4;
console.log(JSON.stringify(out));
`;
  writeFileSync(join(scratch, 'panic.mjs'), script);
  const out = JSON.parse(run('node', ['panic.mjs'], scratch).trim().split('\n').pop());
  assert.equal(out.caught?.code, 'internal', JSON.stringify(out.caught));
  assert.equal(out.caught.panic, true);
  assert.equal(out.caught.name, 'Error');
  assert.equal(out.caught.runtimeError, false, 'an Error, not the raw WebAssembly.RuntimeError');
  assert.match(out.caught.message, /__testPanic: a deliberate panic/, 'the recorded panic message');
  assert.ok(out.after.quads > 0 && out.after.nonQuads === 0, `remesh works after the panic: ${JSON.stringify(out.after)}`);
  assert.equal(out.after.quads, out.beforeQuads, 'the fresh instance computes what the old one did');
  assert.equal(out.beforeOBJFaces, out.beforeQuads, 'a result of the trapped instance still writes OBJ from its arrays');
  assert.equal(out.info, out.infoBefore, 'meshInfo works after the panic');
  assert.equal(out.second, 'internal', 'a second panic is caught the same way');
  assert.equal(out.third, out.after.quads);
});

test('(c) browser: an esbuild bundle remeshes in headless Chromium', async () => {
  assert.ok(existsSync(CHROMIUM), `Chromium at ${CHROMIUM} (Debian package chromium, or set CHROMIUM)`);
  const web = join(scratch, 'web');
  mkdirSync(web);
  copyFileSync(join(scratch, MESH.file), join(web, MESH.file));
  writeFileSync(
    join(web, 'index.html'),
    '<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><title>ricciquad consumer</title><script type="module" src="./out/page.js"></script>\n',
  );
  writeFileSync(
    join(scratch, 'page.js'),
    `import { init, remesh, remeshInWorker, __testPanic } from 'ricciquad';
// esbuild copies the module into out/ and gives its path relative to the
// bundle (--loader:.wasm=file), hence the URL against import.meta.url.
import wasmUrl from 'ricciquad/ricciquad_bg.wasm';

const MESH = ${JSON.stringify({ file: MESH.file, format: MESH.format, faces: MESH.faces })};
async function main() {
  const text = await (await fetch(MESH.file)).text();
  await init(new URL(wasmUrl, import.meta.url));
  const result = remesh(text, { format: MESH.format, faces: MESH.faces });
  const direct = { vertices: result.positions.length / 3, quads: result.quads.length / 4, nonQuads: result.report.quad.non_quads, maxIndex: result.quads.reduce((m, i) => Math.max(m, i), 0), objFaces: result.toOBJ().split('\\n').filter((l) => l.startsWith('f ')).length, positionsType: result.positions.constructor.name };
  result.free();
  // A Rust panic (the test-only export) is an internal Error, and the module works afterwards.
  let panicked = null;
  try { __testPanic(); } catch (e) { panicked = { code: e.code, message: e.message }; }
  const again = remesh(text, { format: MESH.format, faces: MESH.faces });
  const afterPanic = { panicked, quads: again.quads.length / 4, nonQuads: again.report.quad.non_quads };
  again.free();
  const events = [];
  // The worker script is out/worker.js, next to this bundle (the second entry point).
  const viaWorker = await remeshInWorker(text, { format: MESH.format, faces: MESH.faces }, { onProgress: (e) => events.push(e.fraction) });
  const worker = { quads: viaWorker.quads.length / 4, nonQuads: viaWorker.report.quad.non_quads, events };
  const controller = new AbortController();
  const aborted = await remeshInWorker(text, { format: MESH.format }, { signal: controller.signal, onProgress: () => controller.abort() }).then(() => 'resolved', (e) => e.name);
  return { direct, worker, aborted, afterPanic };
}
main().then((value) => { window.__outcome = { value }; }, (error) => { window.__outcome = { error: String(error?.stack ?? error), code: error?.code }; });
`,
  );
  run(
    join(scratch, 'node_modules', '.bin', 'esbuild'),
    ['page.js', 'worker=ricciquad/worker', '--bundle', '--format=esm', '--outdir=web/out', '--loader:.wasm=file', '--log-level=warning'],
    scratch,
  );
  const { server, url } = await serve(web);
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    args: ['--no-sandbox', '--enable-unsafe-swiftshader', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  try {
    const page = await browser.newPage();
    const problems = [];
    page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
    // The panic hook logs the deliberate panic of __testPanic: expected.
    page.on('console', (m) => m.type() === 'error' && !m.text().includes('__testPanic') && problems.push(`console: ${m.text()}`));
    await page.goto(url);
    await page.waitForFunction(() => window.__outcome !== undefined, null, { timeout: 300_000 });
    const outcome = await page.evaluate(() => window.__outcome);
    assert.equal(outcome.error, undefined, `the page failed: ${outcome.error} (${problems.join('; ')})`);
    const { direct, worker, aborted, afterPanic } = outcome.value;
    assert.equal(afterPanic.panicked?.code, 'internal', JSON.stringify(afterPanic.panicked));
    assert.match(afterPanic.panicked.message, /__testPanic: a deliberate panic/);
    assert.equal(afterPanic.quads, direct.quads, 'the re-instantiated module remeshes as before');
    assert.equal(afterPanic.nonQuads, 0);
    assert.equal(direct.nonQuads, 0, 'all quads in the page');
    assert.ok(direct.quads > 0.5 * MESH.faces && direct.quads < 2 * MESH.faces, `${direct.quads} quads`);
    assert.ok(direct.maxIndex < direct.vertices);
    assert.equal(direct.objFaces, direct.quads);
    assert.equal(worker.quads, direct.quads, 'the worker computes the same mesh');
    assert.equal(worker.nonQuads, 0);
    assert.equal(worker.events.at(-1), 1, 'progress reaches 1');
    assert.equal(aborted, 'AbortError');
    assert.deepEqual(problems, []);
  } finally {
    await browser.close();
    server.close();
  }
});

/** A torus (R = 1, r = 0.4) of n × m quads split into triangles, as OFF text. */
function torusOFF(n = 48, m = 24) {
  const vertices = [];
  const faces = [];
  for (let i = 0; i < n; i++) {
    for (let j = 0; j < m; j++) {
      const a = (2 * Math.PI * i) / n;
      const b = (2 * Math.PI * j) / m;
      vertices.push(`${(1 + 0.4 * Math.cos(b)) * Math.cos(a)} ${(1 + 0.4 * Math.cos(b)) * Math.sin(a)} ${0.4 * Math.sin(b)}`);
    }
  }
  const id = (i, j) => (i % n) * m + (j % m);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j < m; j++) faces.push(`3 ${id(i, j)} ${id(i + 1, j)} ${id(i + 1, j + 1)}`, `3 ${id(i, j)} ${id(i + 1, j + 1)} ${id(i, j + 1)}`);
  }
  return `OFF\n${vertices.length} ${faces.length} 0\n${vertices.join('\n')}\n${faces.join('\n')}\n`;
}

/** A static server of `dir` on 127.0.0.1 with the wasm MIME type. */
function serve(dir) {
  const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.off': 'text/plain', '.obj': 'text/plain' };
  const server = createServer((request, response) => {
    const path = join(dir, decodeURIComponent(new URL(request.url, 'http://x').pathname).replace(/^\/+/, '') || 'index.html');
    if (!path.startsWith(dir) || !existsSync(path)) {
      response.writeHead(404).end();
      return;
    }
    response.writeHead(200, { 'content-type': types[extname(path)] ?? 'application/octet-stream' }).end(readFileSync(path));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({ server, url: `http://127.0.0.1:${server.address().port}/index.html` })));
}
