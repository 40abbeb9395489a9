#!/usr/bin/env bash
# Assembles the npm package's generated part, dist/ (git-ignored):
#   dist/ricciquad.js       wasm-bindgen glue, --target web (ES module)
#   dist/ricciquad_bg.wasm  the optimized module
# The hand-written layer in js/ imports both. One glue serves every entry
# point: browsers fetch the .wasm, Node reads it from disk and instantiates
# it with the glue's initSync (js/node.js), so the tarball carries one copy.
#
# `npm pack` runs this first (package.json "prepack").
# RICCIQUAD_REUSE_WASM=1 skips the wasm build when www/pkg/ is already built
# (the test run builds it just before).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib.sh

cargo_version=$(awk -F'"' '/^version = / { print $2; exit }' Cargo.toml)
npm_version=$(node -p 'require("./package.json").version')
if [ "$cargo_version" != "$npm_version" ]; then
  echo "build-package: package.json version $npm_version differs from Cargo.toml's $cargo_version" >&2
  exit 1
fi

if [ "${RICCIQUAD_REUSE_WASM:-}" = 1 ] && [ -f www/pkg/ricciquad_bg.wasm ]; then
  echo "build-package: reusing www/pkg/"
else
  bash scripts/build-wasm.sh
fi

header "package: dist/"
rm -rf dist
mkdir -p dist
cp www/pkg/ricciquad.js www/pkg/ricciquad_bg.wasm dist/
# js/node.js and js/browser.js replace an instance that trapped on a Rust
# panic (js/index.js bindApi). The glue keeps its instance's exports in a
# module-level `let … wasm;` and instantiates only while that is unset (its
# finalize step then resets the cached memory views), so the package's copy
# gets a function that unsets it.
if ! grep -Eq '^let ([A-Za-z0-9_]+, )*wasm;$' dist/ricciquad.js; then
  echo "build-package: the wasm-bindgen glue declares no module-level 'let … wasm;'; cannot add __wbg_reset" >&2
  exit 1
fi
cat >>dist/ricciquad.js <<'EOF'

/** Forgets the instance, so that the next initSync/init instantiates afresh (added by build-package.sh). */
export function __wbg_reset() { wasm = undefined; }
EOF
# The raw glue's declarations, for reference while developing; js/index.d.ts is what ships.
cp www/pkg/ricciquad.d.ts dist/ 2>/dev/null || true
wasm_bytes=$(wc -c <dist/ricciquad_bg.wasm)
gzip_bytes=$(gzip -9 -c dist/ricciquad_bg.wasm | wc -c)
echo "dist/ricciquad_bg.wasm: $wasm_bytes bytes ($gzip_bytes gzipped)"
