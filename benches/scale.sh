#!/usr/bin/env bash
# Scale (issue 9, benchmark 3): author time and peak RSS of takes of growing length at
# 30 fps on the 10,000-vertex procedural character, one process per take (so each peak
# RSS is that take's own). Prints time per frame (author run, and author run plus the
# write-back of its files to disk) and peak RSS per take, and whether the time grows
# linearly (per-frame times to disk within 1.25x: a short take returns with its files still
# in the page cache, a long one waits on the disk during the run) and memory stays flat
# (peaks within 1.25x; issue 9 wants a 60-minute take under 1 GB).
#
#   benches/scale.sh [--minutes "1 10"] [--fps 30] [--vertices 10000] [--chunk-frames N] [--keep]
#
# The default stays under ~5 minutes; the 60-minute take of issue 9 (108,000 frames) is
#   benches/scale.sh --minutes "1 10 60"
# and needs the pipeline's value clips (the default): as one layer (--chunk-frames 0) its
# chest samples alone would be ~13 GB of RAM.
set -euo pipefail
minutes="1 10" fps=30 vertices=10000 keep=0 chunk=()
while [ $# -gt 0 ]; do
    case "$1" in
        --minutes) minutes="$2"; shift 2 ;;
        --fps) fps="$2"; shift 2 ;;
        --vertices) vertices="$2"; shift 2 ;;
        --chunk-frames) chunk=(--chunk-frames "$2"); shift 2 ;;
        --keep) keep=1; shift ;;
        -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
        *) echo "scale.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done
source "$(dirname "$0")/lib/common.sh"
build_bench
make_workdir
machine_line
takes=()
for m in $minutes; do
    gib="$(awk -v m="$m" -v f="$fps" -v v="$vertices" 'BEGIN { printf "%.1f", m * 60 * f * v * 12 / 2^30 }')"
    echo "a $m minute take: $gib GiB of chest points (in RAM until saved only with --chunk-frames 0)" >&2
    echo "authoring a $m minute take..." >&2
    out="$work/take-$m"
    sync  # start with nothing of the previous take left to write back
    "$bench" author --seconds "$(awk -v m="$m" 'BEGIN { print m * 60 }')" --fps "$fps" --vertices "$vertices" "${chunk[@]}" --out "$out" >"$out.json"
    # The author run returns once its files are in the page cache; a short take stays there,
    # a long one waits on the disk as it goes. Time the rest of the write-back too, so every
    # take is measured to the same point: its files on disk.
    flush_started="$(date +%s.%N)"; sync; flush_ended="$(date +%s.%N)"
    "$python" -c 'import json, sys; d = json.load(open(sys.argv[1])); d["flush_s"] = float(sys.argv[3]) - float(sys.argv[2]); json.dump(d, open(sys.argv[1], "w"))' "$out.json" "$flush_started" "$flush_ended"
    rm -rf "$out"  # the next take must not share the disk cache or the space
    takes+=("$out.json")
done
"$python" benches/lib/report.py scale "${takes[@]}"
