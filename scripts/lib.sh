# Shared helpers for the build and test scripts (sourced, not run).
# Paths are relative to the repository root, which every script cd's into.

# The wasm-bindgen version pinned in Cargo.lock; wasm-bindgen-cli must match it exactly.
wasm_bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock
}

# Where scripts/ensure-tools.sh installs that wasm-bindgen-cli (git-ignored).
wasm_bindgen_bin_dir() {
  echo "$PWD/.cache/wasm-bindgen-cli-$(wasm_bindgen_version)/bin"
}

# Cargo's target directory (honours CARGO_TARGET_DIR and .cargo/config).
cargo_target_dir() {
  if [ -n "${CARGO_TARGET_DIR:-}" ]; then
    echo "$CARGO_TARGET_DIR"
  else
    cargo metadata --format-version 1 --no-deps | node -e \
      'let s="";process.stdin.on("data",d=>s+=d).on("end",()=>console.log(JSON.parse(s).target_directory))'
  fi
}

# A section header that stands out in long CI logs.
header() {
  printf '\n======== %s ========\n' "$*"
}
