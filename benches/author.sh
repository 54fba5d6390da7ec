#!/usr/bin/env bash
# A whole take against plain usd-core (issue 9, benchmark 2): `fatigue-usd author`'s
# pipeline, all layers on, for a synthetic capture and procedural jumping jacks on the
# procedural character; against the time a plain Python Sdf script needs to write that
# take's chest time samples alone (the same arrays, read back from our chest layers and
# prebuilt as numpy before its clock starts), into .usdc.
# Prints both sides (median of the runs, which alternate between the sides), where our time
# goes layer by layer (wall and CPU), the ratio and the goal (<= 2x). Also, for comparison, a
# tighter floor: the same script filling each Vt array by one memcpy, as our bridge does.
#
#   benches/author.sh [--seconds 120] [--fps 30] [--vertices 10000] [--chunk-frames N] [--runs 3] [--keep]
set -euo pipefail
seconds=120 fps=30 vertices=10000 runs=3 keep=0 chunk=()
while [ $# -gt 0 ]; do
    case "$1" in
        --seconds) seconds="$2"; shift 2 ;;
        --fps) fps="$2"; shift 2 ;;
        --vertices) vertices="$2"; shift 2 ;;
        --chunk-frames) chunk=(--chunk-frames "$2"); shift 2 ;;
        --runs) runs="$2"; shift 2 ;;
        --keep) keep=1; shift ;;
        -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
        *) echo "author.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
source "$(dirname "$0")/lib/common.sh"
build_bench
make_workdir
machine_line
for run in $(seq 1 "$runs"); do
    echo "run $run/$runs: authoring the take (fatigue-bench author)..." >&2
    rm -rf "$work/take" "$work/sdf_chest.usdc"; sync
    "$bench" author --seconds "$seconds" --fps "$fps" --vertices "$vertices" "${chunk[@]}" --out "$work/take" --time-signals >>"$work/ours.jsonl"
    echo "run $run/$runs: writing the same chest samples with plain Sdf (benches/peers/sdf_points.py)..." >&2
    # chest.usdc, or its value-clip chunks once the pipeline writes those (chest*.usdc).
    mapfile -t chest < <(find "$work/take/shot" -name 'chest*.usdc' | sort)
    [ "${#chest[@]}" -gt 0 ] || { echo "author.sh: the take has no chest*.usdc" >&2; exit 1; }
    compare=()
    [ "${#chest[@]}" = 1 ] && [ "$run" = "$runs" ] && compare=(--compare-with "${chest[0]}")
    sync
    "$python" benches/peers/sdf_points.py --from-layer "${chest[@]}" --out "$work/sdf_chest.usdc" "${compare[@]}" >>"$work/peer.jsonl"
    rm -f "$work/sdf_chest.usdc"; sync
    "$python" benches/peers/sdf_points.py --fill memcpy --from-layer "${chest[@]}" --out "$work/sdf_chest.usdc" >>"$work/peer_memcpy.jsonl"
done
"$python" benches/lib/report.py author "$work/ours.jsonl" "$work/peer.jsonl" "$work/peer_memcpy.jsonl"
