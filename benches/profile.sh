#!/usr/bin/env bash
# Where the CPU time of an author run goes (needs Linux `perf`): samples a
# `fatigue-bench author` take and groups the samples by library and function.
# The release profile keeps line tables (debug = 1), so our symbols resolve.
#
#   benches/profile.sh [--seconds 120] [--vertices 10000] [--keep]
set -euo pipefail
seconds=120 vertices=10000 keep=0
while [ $# -gt 0 ]; do
    case "$1" in
        --seconds) seconds="$2"; shift 2 ;;
        --vertices) vertices="$2"; shift 2 ;;
        --keep) keep=1; shift ;;
        -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
        *) echo "profile.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
command -v perf >/dev/null || { echo "profile.sh: needs perf (linux-tools)" >&2; exit 2; }
source "$(dirname "$0")/lib/common.sh"
build_bench
make_workdir
machine_line
perf record --quiet -F 999 -o "$work/perf.data" -- "$bench" author --seconds "$seconds" --vertices "$vertices" --out "$work/take" >"$work/take.json"
perf report --quiet -i "$work/perf.data" --sort dso,sym --stdio 2>/dev/null | "$python" benches/lib/perf_categories.py "$work/take.json"
