#!/usr/bin/env python3
"""Prints a benchmark's two sides, the ratio and the goal from the JSON lines the
benchmark programs wrote (fatigue-bench on one side, benches/peers/*.py on the other).

  report.py bridge RUNS.jsonl           median of the runs of each side
  report.py author OURS.jsonl PEER.jsonl  medians of the runs, with our per-layer breakdown
  report.py scale TAKE.json ...         one author run per take length
"""
import json
import statistics
import sys

BRIDGE_GOAL = 1.3  # issue 2: the bridge within 1.3x of plain Sdf
AUTHOR_GOAL = 2.0  # issue 9: a whole take within 2x of writing its chest samples alone
LINEAR_TOLERANCE = 1.25  # per-frame time may vary this much between takes and still be "linear"
FLAT_TOLERANCE = 1.25  # peak RSS may vary this much between takes and still be "flat"
RSS_LIMIT_MIB = 1024.0  # issue 9: a 60-minute take under 1 GB


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def verdict(ratio, goal):
    return "MET" if ratio <= goal else "MISSED"


def bridge(path):
    runs = load(path)
    ours = [r for r in runs if r.get("bench") == "bridge"]
    peer = [r for r in runs if r.get("bench") != "bridge"]
    if not ours or not peer:
        sys.exit(f"report.py: {path}: needs runs of both sides")
    med = lambda rows, key: statistics.median(r[key] for r in rows)
    first = ours[0]
    print(f"\nbridge: {first['frames']} time samples x {first['points']} points (point3f[]) into .usdc, "
          f"median of {len(ours)} runs each side")
    keys = ("author_s", "save_s", "total_s", "cpu_s")
    print(f"{'(wall seconds; cpu = user+system)':34}{'author s':>10}{'save s':>10}{'total s':>10}{'cpu s':>10}{'min total':>11}")
    for rows in (ours, peer):
        print(f"{rows[0]['side']:34}" + "".join(f"{med(rows, k):10.3f}" for k in keys) + f"{min(r['total_s'] for r in rows):11.3f}")
    ratios = {k: med(ours, k) / med(peer, k) for k in keys}
    best = min(r["total_s"] for r in ours) / min(r["total_s"] for r in peer)
    print(f"{'ratio (bridge / plain Sdf)':34}" + "".join(f"{ratios[k]:9.2f}x" for k in keys) + f"{best:10.2f}x")
    print(f"goal: total <= {BRIDGE_GOAL}x plain Sdf -> {verdict(ratios['total_s'], BRIDGE_GOAL)} "
          f"(median total {ratios['total_s']:.2f}x; cpu {ratios['cpu_s']:.2f}x)")
    same = [r["same_data"] for r in peer if "same_data" in r]
    if same:
        print(f"same data on both sides (first/middle/last sample compared bitwise): {same[-1]}")


def author(ours_path, peer_path, memcpy_path=None):
    ours_runs, peer_runs = load(ours_path), load(peer_path)
    med = lambda rows, key: statistics.median(r[key] for r in rows)
    ours = ours_runs[-1]
    total, cpu = med(ours_runs, "total_s"), med(ours_runs, "cpu_s")
    print(f"\nauthor: {ours['seconds']:.0f} s take at {ours['fps']:g} fps = {ours['frames']} frames "
          f"(expected {ours['expected_frames']}), {ours['vertices']}-vertex procedural character, all layers on; "
          f"median of {len(ours_runs)} runs each side")
    print("where our time goes (between the layers' saves, in pipeline order; median per layer):")
    print(f"  {'layer':15}{'wall s':>8}{'wall %':>8}{'cpu s':>8}{'cpu %':>7}{'MB':>8}  includes")
    for row in ours["layers"]:
        same = [r for run in ours_runs for r in run["layers"] if r["layer"] == row["layer"]]
        wall = statistics.median(r["seconds"] for r in same)
        layer_cpu = statistics.median(r.get("cpu_s", float("nan")) for r in same)
        print(f"  {row['layer']:15}{wall:8.2f}{100 * wall / total:7.1f}%{layer_cpu:8.2f}{100 * layer_cpu / cpu:6.1f}%"
              f"{row['bytes'] / 1e6:8.1f}  {row['includes']}")
    if ours.get("signals_s") is not None:
        print(f"  (signal conditioning alone, timed separately: {med(ours_runs, 'signals_s'):.2f} s wall, inside state.usda's share)")
    peer = peer_runs[-1]
    print(f"{'':52}{'total s':>10}{'cpu s':>10}{'peak RSS MiB':>14}")
    print(f"{ours['side']:52}{total:10.2f}{cpu:10.2f}{med(ours_runs, 'peak_rss_mib'):14.0f}")
    label = f"{peer['side']}, chest samples only"
    print(f"{label:52}{med(peer_runs, 'total_s'):10.2f}{med(peer_runs, 'cpu_s'):10.2f}{med(peer_runs, 'peak_rss_mib'):14.0f}"
          f"   ({peer['attributes']} attr x {peer['frames']} samples x {peer['points']} points; "
          f"author {med(peer_runs, 'author_s'):.2f} s + save {med(peer_runs, 'save_s'):.2f} s)")
    ratio = total / med(peer_runs, "total_s")
    cpu_ratio = cpu / med(peer_runs, "cpu_s")
    runs = ", ".join(f"{o['total_s'] / p['total_s']:.2f}x" for o, p in zip(ours_runs, peer_runs))
    print(f"ratio (whole take / chest floor): {ratio:.2f}x wall, {cpu_ratio:.2f}x cpu (run by run, wall: {runs})")
    print(f"goal: <= {AUTHOR_GOAL}x -> {verdict(ratio, AUTHOR_GOAL)}")
    if memcpy_path:
        tight = load(memcpy_path)
        print(f"for comparison, the floor with memcpy-filled Vt arrays (as our bridge fills them): "
              f"{med(tight, 'total_s'):.2f} s wall, {med(tight, 'cpu_s'):.2f} s cpu -> "
              f"{total / med(tight, 'total_s'):.2f}x wall, {cpu / med(tight, 'cpu_s'):.2f}x cpu")
    same = [r["same_data"] for r in peer_runs if "same_data" in r]
    if same:
        print(f"peer's samples vs our chest.usdc (first/middle/last compared bitwise): {same[-1]}")


def scale(paths):
    takes = sorted((load(p)[-1] for p in paths), key=lambda t: t["frames"])
    print(f"\nscale: author time and peak RSS per take ({takes[0]['vertices']} vertices, {takes[0]['fps']:g} fps)")
    flushed = all("flush_s" in t for t in takes)
    for t in takes:
        t["to_disk_ms"] = 1000.0 * (t["total_s"] + t.get("flush_s", 0.0)) / t["frames"]
    split = all("sys_s" in t for t in takes)
    print(f"{'take':>8}{'frames':>9}{'author s':>10}{'ms/frame':>10}{'cpu ms/frame':>14}"
          + (f"{'(user':>7}{'kernel)':>8}" if split else "")
          + (f"{'flush s':>9}{'to disk ms/frame':>18}" if flushed else "")
          + f"{'peak RSS MiB':>14}{'< 1 GB':>8}")
    for t in takes:
        print(f"{t['seconds'] / 60:6g} m{t['frames']:9}{t['total_s']:10.1f}{t['per_frame_ms']:10.2f}"
              f"{1000.0 * t['cpu_s'] / t['frames']:14.2f}"
              + (f"{1000.0 * (t['cpu_s'] - t['sys_s']) / t['frames']:7.2f}{1000.0 * t['sys_s'] / t['frames']:8.2f}" if split else "")
              + (f"{t['flush_s']:9.1f}{t['to_disk_ms']:18.2f}" if flushed else "")
              + f"{t['peak_rss_mib']:14.0f}{'yes' if t['peak_rss_mib'] < RSS_LIMIT_MIB else 'no':>8}")
    print("per layer, ms per frame (where growth comes from):")
    names = [row["layer"] for row in takes[-1]["layers"]]
    print(f"  {'layer':15}" + "".join(f"{t['seconds'] / 60:9g} m" for t in takes))
    for name in names:
        cells = []
        for t in takes:
            row = next((r for r in t["layers"] if r["layer"] == name), None)
            cells.append(f"{1000.0 * row['seconds'] / t['frames']:11.3f}" if row else f"{'-':>11}")
        print(f"  {name:15}" + "".join(cells))
    reset = all(t.get("peak_rss_reset") for t in takes)
    print("peak RSS (MiB) reached by the end of each layer (where the memory goes):")
    if reset:
        print(f"  {'(building inputs)':15}" + "".join(f"{t['peak_rss_building_inputs_mib']:11.0f}" for t in takes)
              + "   (the bench's synthetic capture and its truth curves; the peak is reset after this)")
    print(f"  {'before author':15}" + "".join(f"{t['peak_rss_before_author_mib']:11.0f}" for t in takes)
          + "   (live inputs held by the request: the process with usd-core loaded; the character and the capture are on disk)")
    for name in names:
        cells = []
        for t in takes:
            row = next((r for r in t["layers"] if r["layer"] == name), None)
            peak = row.get("peak_rss_mib_after") if row else None
            cells.append(f"{peak:11.0f}" if peak is not None else f"{'-':>11}")
        print(f"  {name:15}" + "".join(cells))
    if len(takes) < 2:
        return
    shortest, longest = takes[0], takes[-1]
    time_ratio = longest["per_frame_ms"] / shortest["per_frame_ms"]
    cpu_ratio = (longest["cpu_s"] / longest["frames"]) / (shortest["cpu_s"] / shortest["frames"])
    rss_ratio = longest["peak_rss_mib"] / shortest["peak_rss_mib"]
    frames_ratio = longest["frames"] / shortest["frames"]
    if flushed:
        # A short take returns with its files in the page cache, a long one has waited on
        # the disk for most of its files: only time to disk measures every take to the
        # same point, so it carries the verdict.
        print(f"{frames_ratio:.0f}x the frames: per-frame author time x{time_ratio:.2f} (cpu x{cpu_ratio:.2f}); "
              "not comparable alone: see time to disk")
    else:
        print(f"{frames_ratio:.0f}x the frames: per-frame time x{time_ratio:.2f} (cpu x{cpu_ratio:.2f}) "
              f"-> {'linear' if time_ratio <= LINEAR_TOLERANCE else 'NOT linear'} (tolerance x{LINEAR_TOLERANCE})")
    if split:
        user = lambda t: (t["cpu_s"] - t["sys_s"]) / t["frames"]
        print(f"{frames_ratio:.0f}x the frames: per-frame user CPU (our code and usd-core, no kernel) x{user(longest) / user(shortest):.2f}")
    if flushed:
        disk_ratio = longest["to_disk_ms"] / shortest["to_disk_ms"]
        print(f"{frames_ratio:.0f}x the frames: per-frame time to disk (author + write-back) x{disk_ratio:.2f} "
              f"-> {'linear' if disk_ratio <= LINEAR_TOLERANCE else 'NOT linear'} (tolerance x{LINEAR_TOLERANCE})")
    inputs = [t.get("peak_rss_before_author_mib") for t in takes]
    if all(i is not None for i in inputs):
        own = [t["peak_rss_mib"] - i for t, i in zip(takes, inputs)]
        print("peak RSS above the inputs the request holds (MiB): "
              + ", ".join(f"{t['seconds'] / 60:g} m {o:.0f}" for t, o in zip(takes, own))
              + f" -> x{own[-1] / max(own[0], 1.0):.2f}")
    # Fixed costs (reading the base, fitting the models) shrink per frame as takes grow, so
    # also show the marginal cost of the extra frames against the shortest take's average.
    marginal_ms = 1000.0 * (longest["total_s"] - shortest["total_s"]) / max(longest["frames"] - shortest["frames"], 1)
    print(f"marginal time per extra frame: {marginal_ms:.2f} ms (shortest take's average {shortest['per_frame_ms']:.2f} ms)")
    print(f"{frames_ratio:.0f}x the frames: peak RSS x{rss_ratio:.2f} "
          f"-> {'flat' if rss_ratio <= FLAT_TOLERANCE else 'NOT flat (grows with the take)'} (tolerance x{FLAT_TOLERANCE})")


def main():
    if len(sys.argv) >= 3 and sys.argv[1] == "bridge":
        bridge(sys.argv[2])
    elif len(sys.argv) in (4, 5) and sys.argv[1] == "author":
        author(*sys.argv[2:])
    elif len(sys.argv) >= 3 and sys.argv[1] == "scale":
        scale(sys.argv[2:])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
