// What every end-to-end test file shares: the page server and the system's
// Chromium (playwright-core never downloads a browser), a fresh page that
// records errors and main-thread long tasks, and waits on the state the page
// sets (body[data-runs], #views[data-drawn]) — never on a sleep, so software
// WebGL (SwiftShader) may be as slow as it likes. Not a test file itself
// (node --test runs *.test.mjs).

import assert from 'node:assert/strict';
import { existsSync, mkdirSync } from 'node:fs';
import { loadavg } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer } from '../../scripts/serve.mjs';

export const ROOT = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const ARTIFACTS = join(ROOT, 'artifacts');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

// Waits poll the page every 50 ms rather than at every animation frame: rAF
// polling makes the page render 60 frames a second on the very thread whose
// long tasks the tests measure.
export const POLLING = 50;

/**
 * How long a wait for a whole pipeline run may take. The waits poll the
 * page's state, so a generous bound costs nothing when the run is quick; it
 * only has to hold on a loaded CI machine, where the default model took
 * more than 3 minutes.
 */
export const RUN_TIMEOUT = 600_000;

/** A stage redraw in software WebGL while the machine is busy. */
export const DRAW_TIMEOUT = 60_000;

/** The issue 7 bound, for runs and edits alike: no main-thread task longer than this. */
export const LONG_TASK_LIMIT_MS = 100;

/** The built page served and Chromium launched: `{ url, browser, close }`. */
export async function startBrowser() {
  assert.ok(existsSync(join(ROOT, 'www', 'pkg', 'ricciquad_bg.wasm')), 'www/pkg is built (scripts/build-wasm.sh)');
  assert.ok(existsSync(CHROMIUM), `Chromium at ${CHROMIUM} (Debian package chromium, or set CHROMIUM)`);
  const { server, url } = await startServer();
  const browser = await chromium.launch({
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
  const close = async () => {
    await browser.close();
    server.close();
  };
  return { url, browser, close };
}

/**
 * A fresh page of `session` (from [`startBrowser`]) with console errors and
 * page errors collected, and every main-thread long task (> 50 ms) recorded
 * from the start.
 */
export async function openPage(session, { hash = '', viewport = { width: 1280, height: 800 } } = {}) {
  const page = await session.browser.newPage({ viewport, acceptDownloads: true });
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console: ${m.text()}`));
  await page.addInitScript(() => {
    window.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const entry of list.getEntries()) window.__longTasks.push({ start: entry.startTime, duration: entry.duration });
    }).observe({ type: 'longtask', buffered: true });
  });
  await page.goto(session.url + hash);
  return { page, problems };
}

/**
 * Waits until the page has finished `runs` runs (successful or not) and
 * checks the last one ended in `state`, failing with the page's own error text.
 */
export async function waitForRun(page, { runs, state = 'ready', timeout = RUN_TIMEOUT }) {
  await page.waitForFunction((runs) => Number(document.body.dataset.runs) >= runs, runs, { timeout, polling: POLLING });
  const outcome = await page.evaluate(() => ({ state: document.body.dataset.state, error: document.getElementById('error').textContent }));
  assert.equal(outcome.state, state, `run ${runs} ended in state ${outcome.state}: ${outcome.error}`);
}

/**
 * Waits until the renderer (in its worker) has drawn the last stage the page
 * asked for: `#views` has data-drawn = data-shown.
 */
export async function waitForDrawn(page, timeout = DRAW_TIMEOUT) {
  await page.waitForFunction(() => {
    const views = document.getElementById('views').dataset;
    return views.shown !== undefined && views.drawn === views.shown;
  }, null, { timeout, polling: POLLING });
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

/** Shows a stage tab and waits for its redraw. */
export async function showStage(page, stage, timeout = DRAW_TIMEOUT) {
  await page.click(`#tab-${stage}`);
  await page.waitForFunction((s) => document.getElementById('views').dataset.stage === s, stage);
  await waitForDrawn(page, timeout);
}

/**
 * Durations (ms) of the main-thread long tasks that started at or after `t0`
 * (page time). The browser reports only tasks over 50 ms.
 */
export function longTasksSince(page, t0) {
  return page.evaluate((t0) => window.__longTasks.filter((t) => t.start >= t0).map((t) => t.duration), t0);
}

/** The 1-minute load average, printed next to timings. */
export const loadAverage = () => loadavg()[0].toFixed(1);

/** Prints the longest of `durations` (long tasks during `what`, which took `ms`) and asserts the bound. */
export function checkLongTasks(what, durations, ms) {
  const longest = Math.max(0, ...durations);
  const shown = durations.length ? `${longest.toFixed(0)} ms (${durations.length} tasks over 50 ms)` : 'none over 50 ms';
  console.log(`# longest main-thread task during ${what}: ${shown} in ${ms.toFixed(0)} ms; load average ${loadAverage()}; limit ${LONG_TASK_LIMIT_MS} ms`);
  assert.ok(longest < LONG_TASK_LIMIT_MS, `no main-thread task over ${LONG_TASK_LIMIT_MS} ms during ${what} (longest ${longest.toFixed(0)} ms, load average ${loadAverage()})`);
}
