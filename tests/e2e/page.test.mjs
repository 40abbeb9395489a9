// End to end: the built page (www/, after scripts/build-wasm.sh) in headless
// Chromium through playwright-core, which never downloads a browser: it
// drives the system's Chromium (Debian package `chromium`, or $CHROMIUM).
//
// Run: node --test tests/e2e/   (npm test does the build first)

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import {
  ARTIFACTS,
  POLLING,
  RUN_TIMEOUT,
  ROOT,
  checkLongTasks,
  longTasksSince,
  openPage as openSessionPage,
  showStage,
  startBrowser,
  waitForDrawn,
  waitForRun,
} from './support.mjs';

const SHARED = join(ROOT, '..', 'shared', 'meshes');
const STAGES = ['input', 'field', 'ricci', 'cut', 'param', 'motorcycle', 'quad'];
// Must match BACKGROUND in www/viewer.js.
const BACKGROUND = [22, 24, 29];

let session;

before(async () => {
  session = await startBrowser();
});

after(async () => {
  await session?.close();
});

/** A fresh page (see support.mjs). */
const openPage = (options) => openSessionPage(session, options);

/** The info panel as numbers, from the raw values the page keeps. */
async function readInfo(page) {
  return page.$$eval('#info dd[data-key]', (dds) => Object.fromEntries(dds.map((dd) => [dd.dataset.key, Number(dd.dataset.value)])));
}

/** Share of an element's pixels that differ clearly from the background. */
async function coverage(page, selector = '#view') {
  const png = await page.locator(selector).screenshot();
  // Decode the PNG in the page itself (no image library needed in Node).
  return page.evaluate(
    async ({ b64, bg }) => {
      const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
      const bitmap = await createImageBitmap(blob);
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = canvas.getContext('2d');
      ctx.drawImage(bitmap, 0, 0);
      const { data } = ctx.getImageData(0, 0, bitmap.width, bitmap.height);
      let differing = 0;
      for (let i = 0; i < data.length; i += 4) {
        const d = Math.max(Math.abs(data[i] - bg[0]), Math.abs(data[i + 1] - bg[1]), Math.abs(data[i + 2] - bg[2]));
        if (d > 12) differing += 1;
      }
      return differing / (data.length / 4);
    },
    { b64: png.toString('base64'), bg: BACKGROUND },
  );
}

/** Checks every stage tab draws, saving a screenshot of each as `<prefix>-<stage>.png`. */
async function checkEveryStage(page, prefix) {
  for (const stage of STAGES) {
    await showStage(page, stage);
    const main = await coverage(page, '#view');
    assert.ok(main > 0.03, `${prefix}: stage ${stage} draws on the 3D view (${(100 * main).toFixed(1)}% of pixels)`);
    if (stage === 'cut' || stage === 'param') {
      const flat = await coverage(page, '#view2d');
      assert.ok(flat > 0.03, `${prefix}: stage ${stage} draws its 2D view (${(100 * flat).toFixed(1)}%)`);
    }
    if (stage === 'ricci' || stage === 'param') {
      assert.equal(await page.locator('#side-plot').isVisible(), true, `${prefix}: stage ${stage} shows its residual plot`);
    }
    await page.locator('.stage').screenshot({ path: join(ARTIFACTS, `${prefix}-${stage}.png`) });
  }
}

/** The shared mesh to upload: one that remeshes validly, or a bundled sample without the shared folder. */
function uploadFile() {
  const shared = join(SHARED, 'torus.off');
  if (existsSync(shared)) return { path: shared, name: 'torus.off' };
  console.log(`# note: ${SHARED} is missing; uploading the bundled torus instead of torus.off`);
  return { path: join(ROOT, 'www', 'models', 'torus.obj'), name: 'torus.obj' };
}

/** Report table cell text by key. */
const reportCell = (page, key) => page.locator(`#report-table td[data-key="${key}"]`).innerText();

test('the default model runs the whole method on first load; every stage draws; the main thread stays free', async () => {
  const { page, problems } = await openPage();
  await page.waitForFunction(() => document.body.dataset.state === 'loading');
  const runStart = await page.evaluate(() => performance.now());
  await waitForRun(page, { runs: 1 });
  await waitForDrawn(page);
  const runMs = (await page.evaluate(() => performance.now())) - runStart;
  assert.equal(await page.evaluate(() => document.body.dataset.model), 'spot.obj');
  const info = await readInfo(page);
  assert.equal(info.vertices, 2930);
  // Long tasks from the start of the run until its result is drawn (page load
  // before it excluded). The method runs in the pipeline worker and the
  // drawing in the render worker, so the page's thread only handles messages
  // and the DOM (issue 7: no task over 100 ms).
  checkLongTasks('the spot run', await longTasksSince(page, runStart), runMs);

  await checkEveryStage(page, 'stage-spot');
  const tabs = await longTasksSince(page, runStart);
  console.log(`# longest main-thread task during the run and the first view of every tab: ${tabs.length ? `${Math.max(...tabs).toFixed(0)} ms` : 'none over 50 ms'}`);
  assert.ok(Number(await reportCell(page, 'quads').then((t) => t.replace(/,/g, ''))) > 100, 'the report counts the quads');
  await page.screenshot({ path: join(ARTIFACTS, 'page-spot.png') });
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

test('an uploaded mesh remeshes to all quads under strict validation; the OBJ download has only quads', async () => {
  const { page, problems } = await openPage({ hash: '#strict=1' });
  await waitForRun(page, { runs: 1, state: 'error' }).catch(() => {}); // spot may fail strict validation on this branch
  await page.waitForFunction(() => Number(document.body.dataset.runs) >= 1);
  const file = uploadFile();
  await page.setInputFiles('#file-input', file.path);
  await waitForRun(page, { runs: 2 });
  assert.equal(await page.evaluate(() => document.body.dataset.model), file.name);
  assert.equal((await readInfo(page)).genus, 1, 'a torus has genus 1');

  await showStage(page, 'quad');
  assert.equal(await reportCell(page, 'non_quads'), '0', 'the report table shows all-quad output');
  assert.match(await reportCell(page, 'topology'), /^1 \/ 0$/, 'genus 1, no boundary');
  await checkEveryStage(page, `stage-${file.name.replace('.', '-')}`);

  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-obj')]);
  const text = readFileSync(await download.path(), 'utf8');
  const vertices = text.split('\n').filter((l) => l.startsWith('v ')).length;
  const faces = text.split('\n').filter((l) => l.startsWith('f '));
  assert.ok(faces.length > 100, `the OBJ has faces (${faces.length})`);
  for (const face of faces) {
    const indices = face.trim().split(/\s+/).slice(1).map((t) => Number(t.split('/')[0]));
    assert.equal(indices.length, 4, `a quad: ${face}`);
    assert.ok(indices.every((i) => Number.isInteger(i) && i >= 1 && i <= vertices), `indices in range: ${face}`);
  }
  const quads = Number((await reportCell(page, 'quads')).replace(/,/g, ''));
  assert.equal(faces.length, quads, 'the OBJ has the reported quads');

  const [report] = await Promise.all([page.waitForEvent('download'), page.click('#download-report')]);
  const json = JSON.parse(readFileSync(await report.path(), 'utf8'));
  for (const key of ['input', 'features', 'cross_field', 'ricci', 'param', 'quad', 'timings_ms']) assert.ok(key in json, `report has ${key}`);
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#download-png')]);
  assert.deepEqual([...readFileSync(await png.path()).subarray(1, 4)].map((c) => String.fromCharCode(c)).join(''), 'PNG');

  // A bundled CAD-like sample through the model picker, also strict.
  await page.selectOption('#model', 'block.obj');
  await waitForRun(page, { runs: 3 });
  await showStage(page, 'quad');
  assert.equal(await reportCell(page, 'non_quads'), '0');
  await page.locator('.stage').screenshot({ path: join(ARTIFACTS, 'stage-block-quad.png') });
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

test('fandisk.off through the file input: the panel reads its counts, the canvas shows it, every stage draws', async (t) => {
  const fandisk = join(SHARED, 'fandisk.off');
  if (!existsSync(fandisk)) {
    t.skip(`${SHARED} is missing`);
    return;
  }
  const { page, problems } = await openPage();
  await page.waitForFunction(() => Number(document.body.dataset.runs) >= 1, null, { timeout: RUN_TIMEOUT, polling: POLLING });
  await waitForDrawn(page);
  // Long tasks from the upload until fandisk's result is drawn (issue 7).
  const runStart = await page.evaluate(() => performance.now());
  await page.setInputFiles('#file-input', fandisk);
  await waitForRun(page, { runs: 2 });
  await waitForDrawn(page);
  const runMs = (await page.evaluate(() => performance.now())) - runStart;
  checkLongTasks('the fandisk run', await longTasksSince(page, runStart), runMs);
  assert.equal(await page.evaluate(() => document.body.dataset.model), 'fandisk.off');
  const info = await readInfo(page);
  assert.deepEqual([info.vertices, info.faces, info.genus], [7229, 14454, 0], 'the info panel reads fandisk');
  await showStage(page, 'input');
  const shown = await coverage(page, '#view');
  assert.ok(shown > 0.05, `the canvas shows the mesh (${(100 * shown).toFixed(1)}% of pixels differ from the background)`);
  await page.screenshot({ path: join(ARTIFACTS, 'page-fandisk.png') });
  await checkEveryStage(page, 'stage-fandisk');
  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

test('a broken upload shows the error next to the input, and the page keeps working', async () => {
  const { page } = await openPage();
  await waitForRun(page, { runs: 1 });
  await page.setInputFiles('#file-input', {
    name: 'broken.off',
    mimeType: 'application/octet-stream',
    buffer: Buffer.from('OFF\n4 2 0\n0 0 0\n1 0 0\n'),
  });
  await waitForRun(page, { runs: 2, state: 'error' });
  const errorText = await page.locator('#error').innerText();
  assert.match(errorText, /broken\.off/, 'the error names the file');
  assert.ok(errorText.length > 'Could not open broken.off: '.length, `the error says what is wrong: ${errorText}`);
  // The previous result is still shown.
  await showStage(page, 'quad');
  assert.ok((await coverage(page)) > 0.03, 'still drawing after the error');

  await page.selectOption('#model', 'torus.obj');
  await waitForRun(page, { runs: 3 });
  assert.equal(await page.locator('#error').isHidden(), true, 'the error is cleared by a good run');
  assert.equal((await readInfo(page)).genus, 1);
  await page.close();
});

test('Cancel stops a run at once and the next run works', async () => {
  const { page } = await openPage();
  // The first-load run of spot takes seconds: cancel it mid-way.
  await page.waitForFunction(() => document.body.dataset.state === 'loading');
  await page.waitForFunction(() => /Ricci|Cross|Cut|features/i.test(document.getElementById('progress-text').textContent));
  assert.equal(await page.locator('#cancel').isEnabled(), true);
  await page.click('#cancel');
  await waitForRun(page, { runs: 1, state: 'cancelled' });
  assert.equal(await page.locator('#progress').isHidden(), true, 'the progress bar goes away');
  await page.waitForTimeout(1500);
  assert.equal(await page.evaluate(() => document.body.dataset.runs), '1', 'the cancelled run never reports back');
  assert.equal(await page.locator('#download-obj').isDisabled(), true, 'no result to download');

  await page.selectOption('#model', 'block.obj');
  await waitForRun(page, { runs: 2 });
  assert.equal(await page.locator('#download-obj').isEnabled(), true);
  await page.close();
});

test('settings live in the URL hash', async () => {
  const { page } = await openPage({ hash: '#model=block.obj&faces=400&stage=quad' });
  await waitForRun(page, { runs: 1 });
  assert.equal(await page.evaluate(() => document.body.dataset.model), 'block.obj');
  assert.equal(await page.inputValue('#faces'), '400');
  assert.equal(await page.getAttribute('#tab-quad', 'aria-selected'), 'true');
  const quads = Number((await reportCell(page, 'quads')).replace(/,/g, ''));
  assert.ok(quads > 200 && quads < 800, `about 400 quads asked, ${quads} made`);
  await showStage(page, 'field');
  assert.match(page.url(), /stage=field/, 'the hash follows the tab');
  // Tabs are keyboard-reachable: arrows move between them.
  await page.focus('#tab-field');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.getAttribute('#tab-ricci', 'aria-selected'), 'true');
  await page.close();
});

test('stage 0 runs by default, the input view toggles to the file as read, and turning it off lives in the hash', async () => {
  const { page, problems } = await openPage({ hash: '#model=torus.obj&faces=400&stage=input' });
  await waitForRun(page, { runs: 1 });
  assert.equal(await page.isChecked('#retessellate'), true, 'on by default');
  assert.doesNotMatch(page.url(), /retess=/, 'the default is not written to the hash');
  assert.match(await reportCell(page, 'retessellation'), /triangles, min angle/);
  // Stage 1: the re-tessellated triangles, then the file's own, each drawn.
  await waitForDrawn(page);
  assert.ok((await coverage(page)) > 0.05, 'the re-tessellated input is drawn');
  await page.check('#show-original');
  await waitForDrawn(page);
  assert.ok((await coverage(page)) > 0.05, 'the input as read is drawn');
  await page.uncheck('#retessellate');
  assert.match(page.url(), /retess=0/, 'turned off, it is in the hash');
  await waitForRun(page, { runs: 2 });
  assert.equal(await reportCell(page, 'retessellation'), 'off (input triangles kept)');
  const quads = Number((await reportCell(page, 'quads')).replace(/,/g, ''));
  assert.ok(quads > 200 && quads < 800, `about 400 quads asked, ${quads} made`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a narrow screen still shows the view and the panel', async () => {
  const { page } = await openPage({ viewport: { width: 390, height: 844 } });
  await waitForRun(page, { runs: 1 });
  const view = await page.locator('#view').boundingBox();
  assert.ok(view.width >= 380 && view.height >= 300, `canvas is usable: ${JSON.stringify(view)}`);
  await showStage(page, 'quad');
  assert.ok((await coverage(page)) > 0.03, 'the quad mesh is drawn on a narrow screen');
  await page.screenshot({ path: join(ARTIFACTS, 'page-narrow.png'), fullPage: true });
  await page.close();
});
