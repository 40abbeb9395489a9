#!/usr/bin/env bash
# Installs what the wasm build needs and a fresh machine lacks:
#   - the rustup target wasm32-unknown-unknown;
#   - wasm-bindgen-cli at exactly Cargo.lock's wasm-bindgen version, into the
#     git-ignored .cache/ (about 4 minutes once; skipped when present).
# Prints the wasm-bindgen bin directory on its last line.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib.sh

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "ensure-tools: adding rustup target wasm32-unknown-unknown" >&2
  rustup target add wasm32-unknown-unknown >&2
fi

version=$(wasm_bindgen_version)
if [ -z "$version" ]; then
  echo "ensure-tools: no wasm-bindgen in Cargo.lock" >&2
  exit 1
fi
bin=$(wasm_bindgen_bin_dir)
if [ ! -x "$bin/wasm-bindgen" ] || [ ! -x "$bin/wasm-bindgen-test-runner" ]; then
  echo "ensure-tools: installing wasm-bindgen-cli $version into .cache/ (one time, a few minutes)" >&2
  # No --locked: the CLI's own lock file names a crate version the registry
  # no longer has; the resolver picks compatible ones.
  cargo install wasm-bindgen-cli --version "$version" --root ".cache/wasm-bindgen-cli-$version" >&2
fi
if ! "$bin/wasm-bindgen" --version | grep -q " $version\$"; then
  echo "ensure-tools: $bin/wasm-bindgen is not version $version" >&2
  exit 1
fi
echo "$bin"
