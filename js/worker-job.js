// The job a worker runs, shared by the browser's module worker (worker.js)
// and Node's worker_threads worker (node-worker.js).
//
// Protocol, one job per worker:
//   main → worker  { type: 'run', input, options }
//   worker → main  { type: 'progress', event }          after each stage of each component
//                  { type: 'done', positions, quads, polygons, polygonOffsets, report }   arrays transferred
//                  { type: 'error', error: { name, message, code, option, panic } }

import { bindApi } from './index.js';

/**
 * Runs `remesh` for one 'run' message with an instantiated `glue` and
 * reports through `post(message, transfer)`.
 */
export function runJob(glue, data, post) {
  try {
    const { remesh } = bindApi(glue, () => {});
    const result = remesh(data.input, data.options, (event) => post({ type: 'progress', event }));
    const { positions, quads, polygons, polygonOffsets, report } = result;
    result.free();
    const transfer = [positions.buffer, quads.buffer, polygons.buffer, polygonOffsets.buffer].filter((b) => b.byteLength > 0);
    post({ type: 'done', positions, quads, polygons, polygonOffsets, report }, transfer);
  } catch (error) {
    post({ type: 'error', error: describeError(error, glue) });
  }
}

/** A structured-clone-safe description of a thrown value. */
export function describeError(error, glue) {
  if (error instanceof WebAssembly.RuntimeError) {
    // A Rust panic trapped the instance; the hook recorded its message.
    let message = null;
    try {
      message = glue?.takePanicMessage?.() ?? null;
    } catch {
      // A trapped instance may refuse even this.
    }
    return { name: 'Error', message: message ?? `internal error: ${error.message}`, code: 'internal', panic: true };
  }
  if (error instanceof Error) {
    return { name: error.name, message: error.message, code: error.code ?? 'error', option: error.option, panic: error.panic === true };
  }
  return { name: 'Error', message: String(error), code: 'error', panic: false };
}

/** The thrown value on the main thread for a described error. */
export function reviveError(description) {
  const Kind = { TypeError, RangeError }[description.name] ?? Error;
  const error = new Kind(description.message);
  error.code = description.code;
  if (description.option !== undefined) error.option = description.option;
  if (description.panic) error.panic = true;
  return error;
}

/** The rejection of an aborted job: the signal's reason, or an AbortError. */
export function abortReason(signal) {
  if (signal.reason !== undefined) return signal.reason;
  return new DOMException('The remesh was aborted', 'AbortError');
}
