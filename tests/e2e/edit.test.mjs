// End to end: live editing on the page (issue 19 item 2) — the stroke, add
// feature and erase feature tools on the bundled default model, undo and
// redo, the edits downloads, the density slider (on the small torus), in
// headless Chromium (playwright-core, the
// system's Chromium; see page.test.mjs). Every wait is on page state the
// page sets (body[data-runs], body[data-edited], #views[data-drawn]), never
// on a sleep, so software WebGL (SwiftShader) may be as slow as it likes.
//
// Run: node --test tests/e2e/   (after scripts/build-wasm.sh)

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import {
  ARTIFACTS,
  DRAW_TIMEOUT,
  POLLING,
  RUN_TIMEOUT,
  checkLongTasks,
  longTasksSince,
  openPage as openSessionPage,
  showStage,
  startBrowser,
  waitForDrawn,
  waitForRun as waitForRuns,
} from './support.mjs';

let session;

before(async () => {
  session = await startBrowser();
});

after(async () => {
  await session?.close();
});

/** A fresh page (see support.mjs). */
const openPage = (hash = '') => openSessionPage(session, { hash });

/** Waits until the page has finished `runs` runs and checks the last one succeeded. */
const waitForRun = (page, runs) => waitForRuns(page, { runs, timeout: RUN_TIMEOUT });

/** Waits until the edit tools have finished `n` gestures and checks the last one made an edit. */
async function waitForEdit(page, n) {
  await page.waitForFunction((n) => Number(document.body.dataset.edited) >= n, n, { timeout: 30_000, polling: POLLING });
  assert.equal(await page.evaluate(() => document.body.dataset.editOutcome), 'commit', `gesture ${n} made an edit`);
}

/** Keeps the 3D view's pixels, as RGBA decoded in the page, under `window.__pixels[name]`. */
async function grab(page, name) {
  const png = await page.locator('#view').screenshot();
  await page.evaluate(
    async ({ b64, name }) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = canvas.getContext('2d');
      ctx.drawImage(bitmap, 0, 0);
      window.__pixels ??= {};
      window.__pixels[name] = ctx.getImageData(0, 0, bitmap.width, bitmap.height);
    },
    { b64: png.toString('base64'), name },
  );
}

/** Share of the pixels in `rect` (CSS pixels in the view; default all) that differ clearly between two grabs. */
function pixelDifference(page, a, b, rect = null) {
  return page.evaluate(
    ({ a, b, rect }) => {
      const A = window.__pixels[a];
      const B = window.__pixels[b];
      const r = rect ?? { x: 0, y: 0, width: A.width, height: A.height };
      let differing = 0;
      let total = 0;
      for (let y = Math.max(0, r.y); y < Math.min(A.height, r.y + r.height); y++) {
        for (let x = Math.max(0, r.x); x < Math.min(A.width, r.x + r.width); x++) {
          const i = 4 * (y * A.width + x);
          const d = Math.max(Math.abs(A.data[i] - B.data[i]), Math.abs(A.data[i + 1] - B.data[i + 1]), Math.abs(A.data[i + 2] - B.data[i + 2]));
          if (d > 24) differing += 1;
          total += 1;
        }
      }
      return differing / Math.max(1, total);
    },
    { a, b, rect },
  );
}

/** Every report value but the timings, by key. */
function reportValues(page) {
  return page.$$eval('#report-table td[data-key]', (tds) => Object.fromEntries(tds.filter((td) => td.dataset.key !== 'total_ms').map((td) => [td.dataset.key, td.textContent])));
}

/** The current result's report, as the Report JSON button downloads it. */
async function downloadedReport(page) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-report')]);
  return JSON.parse(readFileSync(await download.path(), 'utf8'));
}

const edits = (page) => page.evaluate(() => {
  const d = document.body.dataset;
  return { features: Number(d.featureEdges), added: Number(d.addedEdges), erased: Number(d.erasedEdges), strokes: Number(d.strokes) };
});

/** A drag on the 3D view from (x0, y0) to (x1, y1), view-relative CSS pixels, in `steps` moves. */
async function drag(page, [x0, y0], [x1, y1], steps = 24) {
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + x0, box.y + y0);
  await page.mouse.down();
  for (let i = 1; i <= steps; i++) await page.mouse.move(box.x + x0 + ((x1 - x0) * i) / steps, box.y + y0 + ((y1 - y0) * i) / steps);
  await page.mouse.up();
}

async function clickView(page, [x, y]) {
  const box = await page.locator('#view').boundingBox();
  await page.mouse.click(box.x + x, box.y + y);
}

// Spot in the default camera, 1280 × 800, on a stage without a side panel
// (input, field, motorcycle): the view is 960 × 627 CSS pixels and the body
// spans about x 380–640, y 300–420 (view-relative) — the strokes and
// features below stay on it. (The quad tab's report narrows the view.)
const STROKE = [[330, 330], [630, 360]];
const FEATURE = [[420, 380], [580, 400]];

test('a stroke dragged across the default model re-solves: the field changes where it was drawn, the quad stage re-renders, no long task', async () => {
  const { page, problems } = await openPage('#stage=field');
  await waitForRun(page, 1);
  await waitForDrawn(page, DRAW_TIMEOUT);
  await grab(page, 'field-before');
  await showStage(page, 'quad', DRAW_TIMEOUT);
  await grab(page, 'quad-before');
  const quadsBefore = (await reportValues(page)).quads;
  await showStage(page, 'field', DRAW_TIMEOUT);

  // S picks the stroke tool (the hint line says what it does).
  await page.keyboard.press('s');
  assert.equal(await page.getAttribute('#tool-stroke', 'aria-pressed'), 'true');
  assert.match(await page.locator('#tool-hint').innerText(), /^Stroke:/);

  const t0 = await page.evaluate(() => performance.now());
  const started = Date.now();
  await drag(page, ...STROKE);
  await waitForEdit(page, 1);
  assert.equal((await edits(page)).strokes, 1);
  await waitForRun(page, 2);
  await waitForDrawn(page, DRAW_TIMEOUT);
  const editMs = Date.now() - started;
  checkLongTasks('a stroke edit and its re-solve', await longTasksSince(page, t0), editMs);
  await page.locator('.stage').screenshot({ path: join(ARTIFACTS, 'edit-stroke-field.png') });

  // The field itself, without the stroke drawn over it: it differs where the stroke went.
  await page.uncheck('#show-edits');
  await showStage(page, 'field', DRAW_TIMEOUT);
  await grab(page, 'field-after');
  const [[x0, y0], [x1, y1]] = STROKE;
  const region = { x: Math.min(x0, x1) - 30, y: Math.min(y0, y1) - 40, width: Math.abs(x1 - x0) + 60, height: Math.abs(y1 - y0) + 80 };
  const near = await pixelDifference(page, 'field-before', 'field-after', region);
  console.log(`# field pixels that changed around the stroke: ${(100 * near).toFixed(1)}%`);
  assert.ok(near > 0.02, `the cross field view changes around the stroke (${(100 * near).toFixed(1)}% of the pixels there)`);

  // The quad stage is re-rendered from the new result (the stroke stays an overlay on every stage).
  await page.check('#show-edits');
  await showStage(page, 'quad', DRAW_TIMEOUT);
  await grab(page, 'quad-after');
  const quadChange = await pixelDifference(page, 'quad-before', 'quad-after');
  const quadsAfter = (await reportValues(page)).quads;
  console.log(`# quads ${quadsBefore} → ${quadsAfter}; quad view pixels changed: ${(100 * quadChange).toFixed(1)}%`);
  assert.ok(quadChange > 0.005, 'the quad stage shows the new quad mesh');
  await page.locator('.stage').screenshot({ path: join(ARTIFACTS, 'edit-stroke-quad.png') });

  // The strokes download is the CLI's --strokes format: one polyline per line, x y z ….
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-strokes')]);
  const lines = readFileSync(await download.path(), 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#'));
  assert.equal(lines.length, 1, 'one stroke, one line');
  const numbers = lines[0].trim().split(/\s+/).map(Number);
  assert.ok(numbers.length >= 6 && numbers.length % 3 === 0 && numbers.every(Number.isFinite), `x y z triples: ${lines[0].slice(0, 80)}`);
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

test('add a feature line and erase it; undo and redo restore the earlier results exactly; the features download is the CLI format', async () => {
  const { page, problems } = await openPage('#stage=field');
  await waitForRun(page, 1);
  await waitForDrawn(page, DRAW_TIMEOUT);
  const detected = await edits(page);
  const plain = await reportValues(page);

  // Add feature (F): a drag along the body becomes the shortest edge path under it.
  await page.keyboard.press('f');
  await drag(page, ...FEATURE);
  await waitForEdit(page, 1);
  const withFeature = await edits(page);
  assert.ok(withFeature.added >= 4, `the path has edges (${withFeature.added})`);
  assert.equal(withFeature.features, detected.features + withFeature.added);
  await waitForRun(page, 2);
  const featured = await reportValues(page);
  assert.notDeepEqual(featured, plain, 'the feature changes the result');
  await showStage(page, 'motorcycle', DRAW_TIMEOUT);
  await page.locator('.stage').screenshot({ path: join(ARTIFACTS, 'edit-feature-motorcycle.png') });

  // Erase feature (E): a click on the new curve removes all its edges, and the result is the plain one.
  await page.keyboard.press('e');
  const [[x0, y0], [x1, y1]] = FEATURE;
  await clickView(page, [(x0 + x1) / 2, (y0 + y1) / 2]);
  await waitForEdit(page, 2);
  assert.deepEqual(await edits(page), detected, 'the erased curve was the added one');
  await waitForRun(page, 3);
  assert.deepEqual(await reportValues(page), plain, 'erasing the added curve gives the plain result again');

  // Undo (Ctrl+Z): the feature is back and so is its result, value for value.
  await page.keyboard.press('Control+z');
  assert.deepEqual(await edits(page), withFeature);
  await waitForRun(page, 4);
  assert.deepEqual(await reportValues(page), featured, 'undo restores the result with the feature');
  // Undo again (the button): no edits, the first result.
  await page.click('#undo');
  assert.deepEqual(await edits(page), detected);
  await waitForRun(page, 5);
  assert.deepEqual(await reportValues(page), plain, 'undo restores the first result');
  // Redo (Ctrl+Shift+Z) brings the feature back.
  await page.keyboard.press('Control+Shift+z');
  assert.deepEqual(await edits(page), withFeature);
  await waitForRun(page, 6);
  assert.deepEqual(await reportValues(page), featured, 'redo restores the result with the feature');

  // The features download: the edited set as the CLI's "i j" lines.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-features')]);
  const lines = readFileSync(await download.path(), 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#'));
  assert.equal(lines.length, withFeature.features, 'one line per feature edge');
  assert.ok(lines.every((l) => /^\d+ \d+$/.test(l)), 'every line is "i j"');
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

// The torus (960 vertices): its first run makes stage 0's triangles for a
// quad per vertex, and 1400 target quads is within the 2× of that count a
// density change may move before stage 0, and so every stage, runs again.
const DENSITY_TARGET = 1400;

test('the density slider re-solves with the parameterization and extraction only: the quad stage shows another quad count, the report has no field or Ricci time, one solve per drag', async () => {
  const { page, problems } = await openPage('#model=torus.obj&stage=quad');
  await waitForRun(page, 1);
  await waitForDrawn(page, DRAW_TIMEOUT);
  await grab(page, 'density-before');
  const first = await downloadedReport(page);
  assert.ok('cross_field' in first.timings_ms && 'ricci' in first.timings_ms, 'the first run computes the field and the flow');
  const jobs = () => page.evaluate(() => Number(document.body.dataset.jobs));
  const jobsBefore = await jobs();

  // Arrow keys step the slider by 100 quicker than it rests: one solve for all the steps.
  const slider = page.locator('#faces-range');
  await slider.focus();
  for (let value = Number(await slider.inputValue()); value < DENSITY_TARGET; value += 100) await page.keyboard.press('ArrowRight');
  assert.equal(await slider.inputValue(), String(DENSITY_TARGET));
  const started = Date.now();
  await waitForRun(page, 2);
  await waitForDrawn(page, DRAW_TIMEOUT);
  const solveMs = Date.now() - started;
  assert.equal(await jobs(), jobsBefore + 1, 'the steps sent one solve');

  const second = await downloadedReport(page);
  const t = second.timings_ms;
  console.log(`# torus: ${first.quad.quads} quads in ${first.timings_ms.total.toFixed(0)} ms; slider at ${DENSITY_TARGET}: ${second.quad.quads} quads in ${t.total.toFixed(0)} ms (${solveMs} ms until drawn); stages that ran: ${Object.keys(t).join(', ')}`);
  for (const stage of ['features', 'retessellation', 'cross_field', 'ricci']) assert.ok(!(stage in t), `${stage} was reused, not run`);
  assert.ok('param' in t && 'extraction' in t, 'the parameterization and extraction ran');
  assert.notEqual(second.quad.quads, first.quad.quads, 'another quad count');
  // The quad stage shows the new result: its report and its pixels.
  assert.equal((await reportValues(page)).quads.replace(/,/g, ''), String(second.quad.quads));
  await grab(page, 'density-after');
  const change = await pixelDifference(page, 'density-before', 'density-after');
  console.log(`# quad view pixels changed: ${(100 * change).toFixed(1)}%`);
  assert.ok(change > 0.005, 'the quad stage is drawn again');
  assert.match(await page.locator('#report-table td[data-key="total_ms"]').innerText(), /field and Ricci flow reused/);
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});
