# Shared by benches/*.sh (sourced, not run): the project venv's Python, a release build
# of fatigue-bench, and a scratch folder removed on exit.

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"

python="$root/.venv/bin/python"
if [ ! -x "$python" ]; then
    echo "$(basename "$0"): $python is missing: run scripts/setup first (it creates .venv with usd-core and numpy)" >&2
    exit 2
fi
if ! "$python" -c "import pxr, numpy" 2>/dev/null; then
    echo "$(basename "$0"): $python cannot import pxr and numpy: run scripts/setup" >&2
    exit 2
fi

# One release build (incremental after the first); CARGO_TARGET_DIR is honoured.
# FATIGUE_BENCH_BIN=/path/to/fatigue-bench skips the build and uses that binary.
build_bench() {
    if [ -n "${FATIGUE_BENCH_BIN:-}" ]; then
        bench="$FATIGUE_BENCH_BIN"
        [ -x "$bench" ] || { echo "$(basename "$0"): FATIGUE_BENCH_BIN=$bench is not an executable" >&2; exit 2; }
        return
    fi
    echo "building fatigue-bench (release; the first build takes a few minutes)..." >&2
    cargo build --release --quiet -p fatigue-bench
    bench="${CARGO_TARGET_DIR:-$root/target}/release/fatigue-bench"
    [ -x "$bench" ] || { echo "$(basename "$0"): $bench was not built" >&2; exit 2; }
}

# Scratch space beside nothing of the user's; --keep leaves it for inspection.
make_workdir() {
    work="$(mktemp -d "${TMPDIR:-/tmp}/fatigue-bench.XXXXXX")"
    if [ "${keep:-0}" = 1 ]; then
        echo "keeping the outputs in $work" >&2
    else
        trap 'rm -rf "$work"' EXIT
    fi
}

machine_line() {
    local usd
    usd="$("$python" -c 'from pxr import Usd; print("usd-core %d.%d.%d" % Usd.GetVersion())' 2>/dev/null || echo "usd-core ?")"
    echo "machine: $(nproc 2>/dev/null || sysctl -n hw.ncpu) cores, $(uname -sm), $usd, $(date -u '+%Y-%m-%d %H:%M UTC')"
}
