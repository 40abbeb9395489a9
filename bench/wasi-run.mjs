// Runs a wasm32-wasip1 command (e.g. the bench_ldlt benchmark) under Node's
// built-in WASI, with the shared mesh folder preopened as /meshes.
//
//   node bench/wasi-run.mjs <module.wasm> [--meshes DIR] [args for the module...]
//
// DIR defaults to ../shared/meshes relative to the working directory; the
// module sees it as /meshes, so pass e.g. `--mesh /meshes/beetle.off`.
import { readFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { WASI } from 'node:wasi';

const argv = process.argv.slice(2);
if (argv.length === 0) {
  console.error('usage: node bench/wasi-run.mjs <module.wasm> [--meshes DIR] [args...]');
  process.exit(2);
}
const wasmPath = argv.shift();
let meshDir = resolve('../shared/meshes');
if (argv[0] === '--meshes') {
  argv.shift();
  meshDir = resolve(argv.shift());
}
const preopens = existsSync(meshDir) ? { '/meshes': meshDir } : {};
if (!existsSync(meshDir)) console.error(`note: ${meshDir} not found; no mesh folder preopened`);

const wasi = new WASI({ version: 'preview1', args: [wasmPath, ...argv], env: {}, preopens });
const module = await WebAssembly.compile(await readFile(wasmPath));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
// WASI writes stdout synchronously, so exiting at once loses nothing; it also
// skips a teardown during which Node 20 once crashed (after all output) with
// a large wasm memory.
process.exit(wasi.start(instance));
