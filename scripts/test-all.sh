#!/usr/bin/env bash
# `npm test`: every test, in order, each under a header with its runner's own
# summary lines. All parts run even if one fails; the exit code is non-zero
# if any failed.
#   1. cargo test                      native Rust: unit, integration, doc tests
#   2. wasm-bindgen-test in Node       tests/wasm_api.rs
#   3. wasm-bindgen-test in Chromium   the same binary, headless (chromedriver)
#   4. Playwright end to end           tests/e2e/ against the built page
#   5. npm package consumer tests      tests/npm/: npm pack, install the tarball
#                                      in a scratch project, Node + tsc + esbuild/Chromium
set -uo pipefail
cd "$(dirname "$0")/.."
. scripts/lib.sh

failed=()
step() {
  local name=$1
  shift
  header "$name"
  local start=$SECONDS
  if "$@"; then
    echo "-- $name: ok ($((SECONDS - start)) s)"
  else
    echo "-- $name: FAILED ($((SECONDS - start)) s)"
    failed+=("$name")
  fi
}

if [ ! -d node_modules/playwright-core ]; then
  header "npm ci (node_modules/ is missing)"
  npm ci --no-audit --no-fund || { echo "npm ci failed"; exit 1; }
fi
bin=$(bash scripts/ensure-tools.sh | tail -n 1) || { echo "cannot set up the wasm tools"; exit 1; }
export CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER="$bin/wasm-bindgen-test-runner"

chromedriver=${CHROMEDRIVER:-$(command -v chromedriver || true)}

wasm_in_node() {
  cargo test --target wasm32-unknown-unknown --test wasm_api
}
wasm_in_chromium() {
  if [ -z "$chromedriver" ]; then
    echo "chromedriver not found: install Debian's chromium and chromium-driver, or set CHROMEDRIVER"
    return 1
  fi
  # The runner's budget is for the whole suite (default 20 s), and a test
  # runs synchronously on the page's thread, so its polls wait for it: the
  # suite takes minutes in the browser as in Node (each test remeshes with
  # the defaults: stage 0 and the sized grid). Each poll is a WebDriver
  # script, which ChromeDriver gives up on after 30 s by default ("Timed out
  # receiving message from renderer: 30.000" on a loaded machine): the
  # runner reads the session's capabilities from webdriver.json in the
  # crate root, which raises the script and page-load timeouts to 15 min.
  WASM_BINDGEN_USE_BROWSER=1 CHROMEDRIVER="$chromedriver" WASM_BINDGEN_TEST_TIMEOUT=${WASM_BINDGEN_TEST_TIMEOUT:-900} \
    cargo test --target wasm32-unknown-unknown --test wasm_api
}
e2e() {
  # One test file at a time: node --test otherwise runs files in parallel
  # on a machine with more cores, each with its own Chromium, and the
  # browsers' pipeline workers then compete for the CPU that the tests'
  # main-thread bounds (no task over 100 ms) are measured on.
  bash scripts/build-wasm.sh && node --test --test-concurrency=1 tests/e2e/
}
npm_package() {
  # Reuses the wasm that step 4 built (build-package.sh builds it if missing).
  RICCIQUAD_REUSE_WASM=1 node --test tests/npm/
}

step "1/5 Rust (native): cargo test" cargo test
step "2/5 wasm in Node: wasm-bindgen-test" wasm_in_node
step "3/5 wasm in headless Chromium: wasm-bindgen-test" wasm_in_chromium
step "4/5 browser end to end: Playwright (node --test)" e2e
step "5/5 npm package: consumer tests (node --test)" npm_package

header "summary"
if [ ${#failed[@]} -gt 0 ]; then
  printf 'failed: %s\n' "${failed[@]}"
  exit 1
fi
echo "all 5 test parts passed"
