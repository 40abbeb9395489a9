// `remeshInWorker` for Node: a worker_threads Worker running node-worker.js.

import { Worker } from 'node:worker_threads';
import { runOnWorker } from './job-client.js';

const SCRIPT = new URL('./node-worker.js', import.meta.url);

export function runInNodeWorker(input, options, control) {
  return runOnWorker({ start: startNodeWorker }, input, options, control);
}

function startNodeWorker() {
  const worker = new Worker(SCRIPT);
  return {
    post: (message) => worker.postMessage(message),
    onMessage: (listener) => worker.on('message', listener),
    onError: (listener) => {
      worker.on('error', listener);
      worker.on('exit', (code) => code !== 0 && listener(new Error(`ricciquad worker exited with code ${code}`)));
    },
    terminate: () => void worker.terminate(),
  };
}
