#!/usr/bin/env bash
# CI smoke run of every fuzz target: build them all, then run each for SMOKE_SECONDS (default
# 20) from its corpus (or from nothing, in a fresh clone). Exits non-zero when any target crashes
# (the input is left in fuzz/artifacts/<target>/). Exits 0 with a message when cargo-fuzz cannot
# be installed, so a CI runner without network access skips rather than fails.
#
# cargo-fuzz needs nightly-only compiler flags; RUSTC_BOOTSTRAP=1 lets the stable toolchain
# accept them.
set -euo pipefail

cd "$(dirname "$0")"
seconds="${SMOKE_SECONDS:-20}"
export RUSTC_BOOTSTRAP=1
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"

if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "ci-smoke: cargo-fuzz not found; installing it from crates.io"
    if ! cargo install cargo-fuzz --locked >/dev/null 2>&1 && ! cargo install cargo-fuzz >/dev/null 2>&1; then
        echo "ci-smoke: SKIPPED: cargo-fuzz could not be installed (no network?)"
        exit 0
    fi
fi

cargo fuzz build --target-dir "$CARGO_TARGET_DIR"

# The crash inputs kept as regression tests seed each target too (libFuzzer only reads them;
# new inputs go to the first folder, corpus/<target>).
regression_cases() {
    case "$1" in
        bvh | c3d) echo "../crates/fatigue-motion/tests/fuzz-cases/$1" ;;
        jointmap_toml) echo "../crates/fatigue-motion/tests/fuzz-cases/jointmap" ;;
        subject_toml) echo "../crates/fatigue-physiology/tests/fuzz-cases/subject_toml" ;;
        *) echo "../crates/fatigue-signals/tests/fuzz-cases/$1" ;;
    esac
}

failed=()
for target in $(cargo fuzz list); do
    mkdir -p "corpus/$target" "artifacts/$target"
    seeds=("corpus/$target")
    cases="$(regression_cases "$target")"
    if [ -d "$cases" ]; then seeds+=("$cases"); fi
    echo "ci-smoke: $target for ${seconds}s"
    # Without -fork, libFuzzer stops at the first crash and exits non-zero.
    if ! cargo fuzz run --target-dir "$CARGO_TARGET_DIR" "$target" "${seeds[@]}" -- \
        -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
        -artifact_prefix="artifacts/$target/" 2>"artifacts/$target/smoke.log"; then
        echo "ci-smoke: $target FAILED; last lines of its log:"
        tail -n 30 "artifacts/$target/smoke.log"
        failed+=("$target")
    else
        grep -E '^Done [0-9]+ runs' "artifacts/$target/smoke.log" || true
    fi
done

if ((${#failed[@]})); then
    echo "ci-smoke: crashes in: ${failed[*]}"
    exit 1
fi
echo "ci-smoke: every target ran ${seconds}s without a crash"
