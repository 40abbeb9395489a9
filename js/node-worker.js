// The worker_threads worker of `remeshInWorker` in Node: the same job as the
// browser's module worker, with the module read from disk.

import { parentPort } from 'node:worker_threads';
import { readFileSync } from 'node:fs';
import { initSync } from '../dist/ricciquad.js';
import * as glue from '../dist/ricciquad.js';
import { runJob, describeError } from './worker-job.js';

parentPort.on('message', (data) => {
  if (data?.type !== 'run') return;
  const post = (message, transfer = []) => parentPort.postMessage(message, transfer);
  try {
    initSync({ module: readFileSync(new URL('../dist/ricciquad_bg.wasm', import.meta.url)) });
  } catch (error) {
    post({ type: 'error', error: describeError(error) });
    return;
  }
  runJob(glue, data, post);
});
