// The module worker of `remeshInWorker` (browsers). The page posts the
// compiled WebAssembly.Module first, so the worker never fetches anything:
//   main → worker  { type: 'init', module }   then one { type: 'run', … } (see worker-job.js)

import initGlue, * as glue from '../dist/ricciquad.js';
import { runJob, describeError } from './worker-job.js';

let ready = null;

self.onmessage = async ({ data }) => {
  const post = (message, transfer = []) => self.postMessage(message, transfer);
  if (data?.type === 'init') {
    ready = initGlue({ module_or_path: data.module });
    return;
  }
  if (data?.type !== 'run') return;
  try {
    if (!ready) throw new Error('ricciquad worker: run before init');
    await ready;
  } catch (error) {
    post({ type: 'error', error: describeError(error) });
    return;
  }
  runJob(glue, data, post);
};
