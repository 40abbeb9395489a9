// Node entry point (`exports["."].node`). The wasm module is read from disk
// and instantiated synchronously on first use, so `init()` has nothing to
// wait for; it is there so the same code runs in browsers and in Node.

import { readFileSync } from 'node:fs';
import { initSync } from '../dist/ricciquad.js';
import { bindApi } from './index.js';
import * as glue from '../dist/ricciquad.js';
import { runInNodeWorker } from './node-worker-client.js';

export { RemeshResult, Session } from './index.js';

const WASM = new URL('../dist/ricciquad_bg.wasm', import.meta.url);
let compiled = null;
let ready = false;

/** Instantiates the module once; synchronous, as Node allows. */
function ensure() {
  if (ready) return;
  compiled ??= new WebAssembly.Module(readFileSync(WASM));
  initSync({ module: compiled });
  ready = true;
}

/** Replaces an instance that trapped with a fresh one of the same module. */
function reinstantiate() {
  glue.__wbg_reset();
  ready = false;
  ensure();
}

/**
 * Loads the wasm module now rather than on the first call (the first call
 * would). Resolves when it is ready; rejects if the file cannot be read or
 * compiled. The argument is accepted and ignored, for symmetry with the
 * browser's `init(wasm)`.
 */
export async function init(_wasm) {
  ensure();
}

export const { remesh, createSession, meshInfo, version, __testPanic } = bindApi(glue, ensure, reinstantiate);

/**
 * `remesh` on a `worker_threads` worker, with the browser helper's contract.
 */
export function remeshInWorker(input, options, control) {
  return runInNodeWorker(input, options, control);
}
