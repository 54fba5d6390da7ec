#!/usr/bin/env bash
# The bridge against plain usd-core (issue 2): N time samples of an M-point point3f[]
# into .usdc, written through fatigue-pxr from Rust and by a plain Python Sdf script
# (benches/peers/sdf_points.py) from the same prebuilt arrays, bit for bit. The runs
# alternate between the sides so load from elsewhere on the machine hits both alike.
# Prints author, save and total time per side (median of the runs), the ratio and the goal
# (bridge <= 1.3x plain Sdf). Each side starts with its output removed and the disk synced.
#
#   benches/bridge.sh [--frames 1000] [--points 10000] [--runs 3] [--keep]
set -euo pipefail
frames=1000 points=10000 runs=3 keep=0
while [ $# -gt 0 ]; do
    case "$1" in
        --frames) frames="$2"; shift 2 ;;
        --points) points="$2"; shift 2 ;;
        --runs) runs="$2"; shift 2 ;;
        --keep) keep=1; shift ;;
        -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
        *) echo "bridge.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
source "$(dirname "$0")/lib/common.sh"
build_bench
make_workdir
machine_line
results="$work/runs.jsonl"
for run in $(seq 1 "$runs"); do
    echo "run $run/$runs: bridge, then plain Sdf" >&2
    # Each side starts with no old file to unlink and no dirty pages of the other's to flush.
    rm -f "$work/bridge.usdc" "$work/sdf.usdc"; sync
    "$bench" bridge --frames "$frames" --points "$points" --out "$work/bridge.usdc" >>"$results"
    compare=()
    [ "$run" = "$runs" ] && compare=(--compare-with "$work/bridge.usdc")
    sync
    "$python" benches/peers/sdf_points.py --frames "$frames" --points "$points" --out "$work/sdf.usdc" "${compare[@]}" >>"$results"
done
"$python" benches/lib/report.py bridge "$results"
