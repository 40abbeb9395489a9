#!/usr/bin/env bash
# Builds the wasm module and its JS glue:
#   www/pkg/  --target web    (ES module; the page and its worker import it)
#   pkg/      --target nodejs (CommonJS; Node scripts, benchmarks, later npm)
# Order matters: Debian binaryen 108's wasm-opt breaks the module when run on
# wasm-bindgen's output, but is fine on rustc's raw output, so it runs first.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib.sh

bin=$(bash scripts/ensure-tools.sh | tail -n 1)
target_dir=$(cargo_target_dir)

header "cargo build (wasm32, release)"
cargo build --release --lib --target wasm32-unknown-unknown
raw="$target_dir/wasm32-unknown-unknown/release/ricciquad.wasm"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if command -v wasm-opt >/dev/null; then
  # The features rustc's wasm32 target enables by default; binaryen 108
  # refuses a module that uses a feature it was not told about.
  wasm-opt -O3 \
    --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-mutable-globals --enable-reference-types --enable-multivalue \
    "$raw" -o "$work/ricciquad.wasm"
  echo "wasm-opt -O3: $(wc -c <"$raw") -> $(wc -c <"$work/ricciquad.wasm") bytes"
else
  echo "wasm-opt not found (Debian package binaryen): skipping optimization"
  cp "$raw" "$work/ricciquad.wasm"
fi

header "wasm-bindgen"
rm -rf www/pkg pkg
"$bin/wasm-bindgen" --target web --out-dir www/pkg "$work/ricciquad.wasm"
"$bin/wasm-bindgen" --target nodejs --out-dir pkg "$work/ricciquad.wasm"
# The repository's package.json says "type": "module"; the nodejs glue is CommonJS.
echo '{ "type": "commonjs" }' >pkg/package.json
echo "wrote www/pkg/ and pkg/ ($(wc -c <www/pkg/ricciquad_bg.wasm) bytes of wasm)"
