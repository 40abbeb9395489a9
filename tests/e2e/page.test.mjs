// End to end: the built page (www/, after scripts/build-wasm.sh) in headless
// Chromium through playwright-core, which never downloads a browser: it
// drives the system's Chromium (Debian package `chromium`, or $CHROMIUM).
//
// Run: node --test tests/e2e/   (npm test does the build first)

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../../scripts/serve.mjs';

const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const ARTIFACTS = join(ROOT, 'artifacts');
const SHARED = join(ROOT, '..', 'shared', 'meshes');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
// Must match BACKGROUND in www/viewer.js.
const BACKGROUND = [22, 24, 29];

let server;
let url;
let browser;

before(async () => {
  assert.ok(existsSync(join(ROOT, 'www', 'pkg', 'ricciquad_bg.wasm')), 'www/pkg is built (scripts/build-wasm.sh)');
  assert.ok(existsSync(CHROMIUM), `Chromium at ${CHROMIUM} (Debian package chromium, or set CHROMIUM)`);
  ({ server, url } = await startServer());
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    // WebGL2 comes from SwiftShader (software); no --disable-gpu, which would
    // not matter here but says the wrong thing. The rest keeps Chromium from
    // reaching out to the network or showing first-run UI.
    args: [
      '--no-sandbox',
      '--enable-unsafe-swiftshader',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
      '--no-first-run',
    ],
  });
  mkdirSync(ARTIFACTS, { recursive: true });
});

after(async () => {
  await browser?.close();
  server?.close();
});

/** A fresh page with console errors and page errors collected. */
async function openPage() {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console: ${m.text()}`));
  await page.goto(url);
  return { page, problems };
}

/**
 * Waits until the page has finished `runs` runs (successful or not) and
 * checks the last one ended in `state`, failing with the page's own error text.
 */
async function waitForRun(page, { runs, state = 'ready' }) {
  await page.waitForFunction((runs) => Number(document.body.dataset.runs) >= runs, runs, { timeout: 60_000 });
  const outcome = await page.evaluate(() => ({ state: document.body.dataset.state, error: document.getElementById('error').textContent }));
  assert.equal(outcome.state, state, `run ended in state ${outcome.state}: ${outcome.error}`);
}

/** The info panel as numbers, from the raw values the page keeps. */
async function readInfo(page) {
  return page.$$eval('#info dd[data-key]', (dds) => Object.fromEntries(dds.map((dd) => [dd.dataset.key, Number(dd.dataset.value)])));
}

/** Share of canvas pixels that differ clearly from the background. */
async function meshCoverage(page) {
  const png = await page.locator('#view').screenshot();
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

function meshFile() {
  const shared = join(SHARED, 'fandisk.off');
  if (existsSync(shared)) {
    return { path: shared, name: 'fandisk.off', expect: { vertices: 7229, faces: 14454, genus: 0 } };
  }
  console.log(`# note: ${SHARED} is missing; uploading the bundled model instead of fandisk.off`);
  return { path: join(ROOT, 'www', 'models', 'spot.obj'), name: 'spot.obj', expect: { vertices: 2930, faces: 5856, genus: 0 } };
}

test('the page shows the default model, then an uploaded mesh, and survives a broken file', async () => {
  const { page, problems } = await openPage();

  // 1. The bundled default model is drawn on first load.
  await waitForRun(page, { runs: 1 });
  assert.equal(await page.evaluate(() => document.body.dataset.model), 'spot.obj');
  const defaultInfo = await readInfo(page);
  assert.ok(defaultInfo.vertices > 0 && defaultInfo.faces > 0, `default model has counts: ${JSON.stringify(defaultInfo)}`);
  assert.ok((await meshCoverage(page)) > 0.05, 'the default model covers the canvas');

  // 2. Upload through the file input.
  const file = meshFile();
  await page.setInputFiles('#file-input', file.path);
  await waitForRun(page, { runs: 2 });
  assert.equal(await page.evaluate(() => document.body.dataset.model), file.name);
  const info = await readInfo(page);
  assert.equal(info.vertices, file.expect.vertices);
  assert.equal(info.faces, file.expect.faces);
  assert.equal(info.genus, file.expect.genus);
  const panelText = await page.locator('#info').innerText();
  assert.match(panelText, new RegExp(file.expect.vertices.toLocaleString('en-US')), 'the panel shows the vertex count');
  const coverage = await meshCoverage(page);
  assert.ok(coverage > 0.05, `the mesh covers ${(coverage * 100).toFixed(1)}% of the canvas (need > 5%)`);
  await page.locator('#view').screenshot({ path: join(ARTIFACTS, `e2e-${file.name}.png`) });
  await page.screenshot({ path: join(ARTIFACTS, 'e2e-page.png') });

  // 3. A broken file: the error is shown next to the input, the page keeps working.
  await page.setInputFiles('#file-input', {
    name: 'broken.off',
    mimeType: 'application/octet-stream',
    buffer: Buffer.from('OFF\n4 2 0\n0 0 0\n1 0 0\n'),
  });
  await waitForRun(page, { runs: 3, state: 'error' });
  const errorText = await page.locator('#error').innerText();
  assert.match(errorText, /broken\.off/, 'the error names the file');
  assert.ok(errorText.length > 'Could not open broken.off: '.length, `the error says what is wrong: ${errorText}`);

  await page.click('#default-model');
  await waitForRun(page, { runs: 4 });
  assert.equal(await page.locator('#error').isHidden(), true, 'the error is cleared by a good load');
  assert.equal((await readInfo(page)).vertices, defaultInfo.vertices);
  assert.ok((await meshCoverage(page)) > 0.05, 'still drawing after the error');

  assert.deepEqual(problems, [], 'no page errors or console errors');
  await page.close();
});

test('display toggles change the picture', async () => {
  const { page } = await openPage();
  await waitForRun(page, { runs: 1 });
  const before = await page.locator('#view').screenshot();
  await page.check('#show-wireframe');
  await page.waitForTimeout(100);
  const after = await page.locator('#view').screenshot();
  assert.notDeepEqual(before, after, 'the wireframe toggle redraws');
  await page.close();
});

test('a narrow screen still shows the view and the panel', async () => {
  const page = await browser.newPage({ viewport: { width: 390, height: 844 } });
  await page.goto(url);
  await waitForRun(page, { runs: 1 });
  const view = await page.locator('#view').boundingBox();
  assert.ok(view.width >= 380 && view.height >= 300, `canvas is usable: ${JSON.stringify(view)}`);
  assert.ok((await meshCoverage(page)) > 0.03, 'the model is drawn on a narrow screen');
  await page.screenshot({ path: join(ARTIFACTS, 'e2e-narrow.png'), fullPage: true });
  await page.close();
});

test('an invalid mesh is explained, and the repair option loads it', async () => {
  const { page } = await openPage();
  await waitForRun(page, { runs: 1 });
  // A unit cube (OFF) with one face listed twice.
  const cube = [
    'OFF', '8 13 0',
    '0 0 0', '1 0 0', '1 1 0', '0 1 0', '0 0 1', '1 0 1', '1 1 1', '0 1 1',
    '3 0 3 2', '3 0 2 1', '3 4 5 6', '3 4 6 7', '3 0 1 5', '3 0 5 4', '3 1 2 6',
    '3 1 6 5', '3 2 3 7', '3 2 7 6', '3 3 0 4', '3 3 4 7', '3 0 3 2', '',
  ].join('\n');
  await page.setInputFiles('#file-input', { name: 'doubled.off', mimeType: 'text/plain', buffer: Buffer.from(cube) });
  await waitForRun(page, { runs: 2, state: 'error' });
  assert.match(await page.locator('#error').innerText(), /Repair input/, 'the error suggests the repair option');
  await page.check('#repair');
  await waitForRun(page, { runs: 3 });
  const info = await readInfo(page);
  assert.equal(info.faces, 12, 'the duplicate face is dropped');
  assert.match(await page.locator('#model-name').innerText(), /repaired \(1 change\)/);
  await page.close();
});
