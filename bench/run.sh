#!/usr/bin/env bash
# Builds bench_stages natively and for wasm32-wasip1, then measures every
# given mesh (default: all of ../shared/meshes) with both, printing the
# median ms per stage, peak memory and the wasm/native ratio (table on
# stderr, JSON on stdout). Arguments go to bench/run.mjs, e.g.
#   bash bench/run.sh ../shared/meshes/fandisk.off
#   bash bench/run.sh --runs 3 --scaling
# Run from the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --bin bench_stages
cargo build --release --bin bench_stages --target wasm32-wasip1
node --no-warnings bench/run.mjs "$@"
