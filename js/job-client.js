// The main-thread side of a worker job, shared by browsers and Node: posts
// the job, forwards progress, settles with a RemeshResult, and terminates
// the worker when done, failed or aborted.

import { RemeshResult, checkOptions, optionError, progressEvent } from './index.js';
import { abortReason, reviveError } from './worker-job.js';

/**
 * Runs one job on `worker` (a browser Worker or a Node worker_threads Worker,
 * both adapted to `{ post, onMessage, onError, terminate }`).
 */
export function runOnWorker(adapter, input, options, control = {}) {
  const { onProgress, signal } = control ?? {};
  if (onProgress !== undefined && typeof onProgress !== 'function') {
    return Promise.reject(optionError('onProgress', `expected a function, got ${typeof onProgress}`, TypeError));
  }
  let checked;
  try {
    // Checked here too, so a typo fails before a worker is started.
    checked = checkOptions(options);
  } catch (error) {
    return Promise.reject(error);
  }
  if (signal?.aborted) return Promise.reject(abortReason(signal));

  return new Promise((resolve, reject) => {
    let worker;
    const finish = (settle, value) => {
      signal?.removeEventListener('abort', onAbort);
      worker?.terminate();
      worker = null;
      settle(value);
    };
    const onAbort = () => finish(reject, abortReason(signal));
    signal?.addEventListener('abort', onAbort, { once: true });
    Promise.resolve(adapter.start())
      .then((started) => {
        if (signal?.aborted) {
          started.terminate();
          return;
        }
        worker = started;
        worker.onMessage((message) => {
          if (!worker) return;
          if (message.type === 'progress') {
            try {
              onProgress?.(progressEvent(message.event));
            } catch (error) {
              finish(reject, error);
            }
          } else if (message.type === 'done') {
            finish(resolve, new RemeshResult(null, message));
          } else if (message.type === 'error') {
            finish(reject, reviveError(message.error));
          }
        });
        worker.onError((error) => worker && finish(reject, error instanceof Error ? error : new Error(`ricciquad worker failed: ${error?.message ?? error}`)));
        worker.post({ type: 'run', input, options: checked });
      })
      .catch((error) => finish(reject, error));
  });
}
