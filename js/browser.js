// Browser and bundler entry point (`exports["."].browser` and `default`).
// `init()` fetches and compiles the wasm module that ships next to this
// file, once; `remeshInWorker` hands the compiled module to a module worker,
// so the bytes are fetched and compiled only once per page.

import initGlue, * as glue from '../dist/ricciquad.js';
import { bindApi } from './index.js';
import { runOnWorker } from './job-client.js';

export { RemeshResult, Session } from './index.js';

// Written as `new URL('…', import.meta.url)` so that Vite, webpack and
// Parcel see the asset and copy it into the build.
const DEFAULT_WASM = new URL('../dist/ricciquad_bg.wasm', import.meta.url);

let compiled = null;
let instantiated = null;
let ready = false;
/** The module `init()` instantiated, for `reinstantiate()`. */
let module = null;

/** The compiled module from any accepted source, cached once it succeeded. */
function compile(source) {
  if (compiled) return compiled;
  compiled = compileFrom(source ?? DEFAULT_WASM).catch((error) => {
    compiled = null; // let a later call try again
    throw error;
  });
  return compiled;
}

async function compileFrom(source) {
  if (source instanceof WebAssembly.Module) return source;
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) return WebAssembly.compile(source);
  const response = source instanceof Response ? source : await fetch(source);
  if (!response.ok) {
    throw new Error(`ricciquad: cannot load the wasm module from ${response.url || source}: HTTP ${response.status}`);
  }
  if (typeof WebAssembly.compileStreaming === 'function' && response.headers.get('content-type')?.startsWith('application/wasm')) {
    return WebAssembly.compileStreaming(response);
  }
  // A server without the application/wasm type: compile from the bytes.
  return WebAssembly.compile(await response.arrayBuffer());
}

/**
 * Fetches, compiles and instantiates the wasm module. Call (and await) it
 * once before `remesh`; later calls return the same promise.
 *
 * @param {string | URL | Request | Response | BufferSource | WebAssembly.Module} [wasm]
 *   Where the module is, when a bundler did not keep it next to this file
 *   (default: `ricciquad_bg.wasm` resolved against this module's URL).
 */
export function init(wasm) {
  if (!instantiated) {
    instantiated = compile(wasm)
      .then((compiledModule) => {
        module = compiledModule;
        return initGlue({ module_or_path: compiledModule });
      })
      .then(() => {
        ready = true;
      })
      .catch((error) => {
        instantiated = null;
        throw error;
      });
  }
  return instantiated;
}

function ensure() {
  if (!ready) {
    const error = new Error('ricciquad: call and await init() before remesh() in a browser');
    error.code = 'not_initialized';
    throw error;
  }
}

/**
 * Replaces an instance that trapped with a fresh one of the compiled module
 * (synchronous: instantiating an already compiled module needs no fetch).
 */
function reinstantiate() {
  glue.__wbg_reset();
  glue.initSync({ module });
}

export const { remesh, createSession, meshInfo, version, __testPanic } = bindApi(glue, ensure, reinstantiate);

/**
 * `remesh` in a module worker: the page stays responsive, `onProgress`
 * gets an event after every stage, and aborting `signal` terminates the
 * worker and rejects with an AbortError (or the signal's reason).
 */
export function remeshInWorker(input, options, control = {}) {
  const workerUrl = control?.worker ?? new URL('./worker.js', import.meta.url);
  const start = async () => {
    const module = await compile(control?.wasm);
    const worker = typeof workerUrl === 'function' ? workerUrl() : new Worker(workerUrl, { type: 'module' });
    worker.postMessage({ type: 'init', module });
    return {
      post: (message) => worker.postMessage(message),
      onMessage: (listener) => worker.addEventListener('message', (event) => listener(event.data)),
      onError: (listener) => {
        worker.addEventListener('error', (event) => {
          event.preventDefault?.();
          listener(new Error(`ricciquad worker failed: ${event.message || 'could not load the worker script'}`));
        });
        worker.addEventListener('messageerror', () => listener(new Error('ricciquad worker: a message could not be cloned')));
      },
      terminate: () => worker.terminate(),
    };
  };
  return runOnWorker({ start }, input, options, control);
}
