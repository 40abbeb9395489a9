#!/usr/bin/env bash
# Runs every cargo-fuzz target in fuzz/ for a fixed number of executions
# (FUZZ_RUNS, default 20000) from its committed corpus; new inputs go to a
# scratch directory under fuzz/target, never into fuzz/corpus. Fails on the
# first crash (libFuzzer writes the input to fuzz/artifacts/<target>/).
#
# Needs cargo-fuzz: the one on PATH, else it is installed from crates.io into
# .cache/cargo-fuzz (git-ignored). libFuzzer needs nightly compiler flags
# (-Z sanitizer coverage): the stable toolchain runs with RUSTC_BOOTSTRAP=1.
# Without AddressSanitizer (--sanitizer none): our code is safe Rust, and
# the run is several times faster.
#
# The reader targets (read_*) also start from the raw CAD and scan exports
# in ../shared/meshes/wild/ when that folder exists: they are copied into
# the target's scratch directory, not into fuzz/corpus, to keep the
# repository small. libFuzzer reads at most FUZZ_MAX_LEN bytes of each seed
# (it truncates longer ones), so the headers and first records of every
# large file are seeds too.
#
# Usage: scripts/fuzz-short.sh [TARGET...]   (default: every target)
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${FUZZ_RUNS:-20000}"
max_len="${FUZZ_MAX_LEN:-4096}"

if ! command -v cargo-fuzz >/dev/null 2>&1; then
    if [ ! -x .cache/cargo-fuzz/bin/cargo-fuzz ]; then
        cargo install cargo-fuzz --locked --root .cache/cargo-fuzz
    fi
    export PATH="$PWD/.cache/cargo-fuzz/bin:$PATH"
fi

# FUZZ_TOOLCHAIN=nightly uses a nightly toolchain; the default is the
# project's (stable) toolchain with its nightly flags unlocked.
toolchain=()
if [ -n "${FUZZ_TOOLCHAIN:-}" ]; then
    toolchain=("+$FUZZ_TOOLCHAIN")
else
    export RUSTC_BOOTSTRAP=1
fi
# cargo-fuzz keeps its own build in fuzz/target.
unset CARGO_TARGET_DIR

wild="$PWD/../shared/meshes/wild"

cd fuzz
if [ "$#" -gt 0 ]; then targets=("$@"); else mapfile -t targets < <(cargo "${toolchain[@]}" fuzz list); fi
for target in "${targets[@]}"; do
    work="target/work/$target"
    mkdir -p "$work" "corpus/$target"
    if [[ "$target" == read_* ]] && [ -d "$wild" ]; then
        seeds=0
        for file in "$wild"/*; do
            case "${file,,}" in
                *.obj | *.off | *.stl | *.ply) install -m 0644 "$file" "$work/wild-$(basename "$file")"; seeds=$((seeds + 1)) ;;
            esac
        done
        echo "fuzz $target: $seeds seeds from $wild"
    fi
    start=$(date +%s)
    cargo "${toolchain[@]}" fuzz run --sanitizer none "$target" "$work" "corpus/$target" -- \
        -runs="$runs" -max_len="$max_len" -print_final_stats=1 2>&1 |
        grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb|==|thread|panicked|Done|INFO: Seed)|SUMMARY|error' || true
    status=${PIPESTATUS[0]}
    echo "fuzz $target: $runs runs, exit $status, $(( $(date +%s) - start )) s"
    [ "$status" -eq 0 ] || exit "$status"
done
