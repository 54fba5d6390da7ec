#!/usr/bin/env python3
"""The floor usd-core sets: point3f[] time samples written by a plain Python Sdf script.

Two sources of arrays, both prebuilt as numpy float32 (N, 3) arrays before the clock starts:

  --frames N --points M      the synthetic arrays of crates/fatigue-bench/src/synthetic.rs
                             (base + f * step in float32: bit-identical to the Rust side)
  --from-layer L [L ...]     every time sample of every point3f[] in existing layers
                             (the author benchmark: the very chest samples our run wrote;
                             several layers, e.g. value-clip chunks, merge into one)

Timed: Sdf.Layer.CreateNew, the prim and attribute specs, one Vt array + layer.SetTimeSample
per sample ("author"), then layer.Save() ("save"); wall and CPU time. The Vt array is made
  --fill numpy    by Vt.Vec3fArray.FromNumpy (the default: the plain script, the issue's floor)
  --fill memcpy   by Vt.Vec3fArray(n) and one memmove into its storage, as our bridge does
                  (a tighter floor, printed for comparison)
Prints one JSON line.
"""
import argparse
import json
import resource
import sys
import time

import numpy as np
from pxr import Sdf, Vt

PRIM = "/Points"  # the prim crates/fatigue-bench/src/bridge.rs writes
HASH = 2654435761  # same constant as synthetic.rs


def synthetic_samples(frames, points):
    """{attr path: [(time, array)]} with the formula of synthetic.rs."""
    k = np.arange(points * 3, dtype=np.uint64)
    base = ((k * np.uint64(HASH)) % np.uint64(65536)).astype(np.float32) / np.float32(65536.0)
    step = ((k % np.uint64(7)).astype(np.float32) - np.float32(3.0)) / np.float32(1024.0)
    base, step = base.reshape(points, 3), step.reshape(points, 3)
    samples = [(float(f), base + np.float32(f) * step) for f in range(frames)]
    return {Sdf.Path(PRIM).AppendProperty("points"): samples}, {Sdf.Path(PRIM): "Points"}


def layer_samples(paths):
    """Every point3f[] time sample in the layers at `paths`, as numpy arrays, merged by
    attribute path and sorted by time."""
    samples = {}
    for path in paths:
        layer = Sdf.Layer.FindOrOpen(path)
        if layer is None:
            sys.exit(f"sdf_points.py: {path}: not a layer pxr can open")
        attrs = []

        def visit(p):
            if p.IsPropertyPath():
                spec = layer.GetAttributeAtPath(p)
                if spec and spec.typeName == Sdf.ValueTypeNames.Point3fArray and layer.GetNumTimeSamplesForPath(p):
                    attrs.append(p)

        layer.Traverse(Sdf.Path.absoluteRootPath, visit)
        for a in attrs:
            samples.setdefault(a, []).extend(
                (t, np.array(layer.QueryTimeSample(a, t), dtype=np.float32)) for t in layer.ListTimeSamplesForPath(a))
    if not samples:
        sys.exit(f"sdf_points.py: {' '.join(paths)}: no time-sampled point3f[] attributes")
    # Value-clip chunks repeat the sample just past their end: keep one sample per time.
    samples = {a: sorted(dict(reversed(samples[a])).items()) for a in sorted(samples)}
    types = {a.GetPrimPath(): None for a in samples}
    return samples, types


def cpu_seconds():
    """User + system CPU seconds of this process (the Rust side reports the same)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def from_numpy(array):
    return Vt.Vec3fArray.FromNumpy(array)


def by_memcpy(array):
    import ctypes

    vt_array = Vt.Vec3fArray(len(array))
    storage = np.asarray(vt_array)
    ctypes.memmove(storage.__array_interface__["data"][0], array.ctypes.data, array.nbytes)
    return vt_array


def write(out, samples, prim_types, make_array=from_numpy):
    cpu_before = cpu_seconds()
    started = time.perf_counter()
    layer = Sdf.Layer.CreateNew(out)
    if layer is None:
        sys.exit(f"sdf_points.py: {out}: cannot create the layer")
    for prim_path, type_name in prim_types.items():
        spec = Sdf.CreatePrimInLayer(layer, prim_path)
        spec.specifier = Sdf.SpecifierDef if type_name else Sdf.SpecifierOver
        if type_name:
            spec.typeName = type_name
    for attr_path, series in samples.items():
        prim = layer.GetPrimAtPath(attr_path.GetPrimPath())
        Sdf.AttributeSpec(prim, attr_path.name, Sdf.ValueTypeNames.Point3fArray)
        for t, array in series:
            layer.SetTimeSample(attr_path, t, make_array(array))
    authored = time.perf_counter()
    if not layer.Save():
        sys.exit(f"sdf_points.py: {out}: save failed")
    saved = time.perf_counter()
    return authored - started, saved - authored, cpu_seconds() - cpu_before


def compare(a_path, b_path, attr_paths):
    """First, middle and last sample of each attribute equal in both layers (bitwise)."""
    a, b = Sdf.Layer.FindOrOpen(a_path), Sdf.Layer.FindOrOpen(b_path)
    for attr in attr_paths:
        times = a.ListTimeSamplesForPath(attr)
        if list(times) != list(b.ListTimeSamplesForPath(attr)):
            return f"{attr}: different time codes"
        for t in {times[0], times[len(times) // 2], times[-1]}:
            if not np.array_equal(np.array(a.QueryTimeSample(attr, t)), np.array(b.QueryTimeSample(attr, t))):
                return f"{attr} at {t}: different values"
    return "identical"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help=".usdc to write (overwritten)")
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--points", type=int, default=10000)
    ap.add_argument("--from-layer", nargs="+", help="copy the point3f[] samples of these layers instead")
    ap.add_argument("--compare-with", help="after the timed part, check samples against this layer")
    ap.add_argument("--fill", choices=["numpy", "memcpy"], default="numpy", help="how each Vt array is made (see above)")
    args = ap.parse_args()

    prebuild = time.perf_counter()
    if args.from_layer:
        samples, prim_types = layer_samples(args.from_layer)
    else:
        if args.frames < 1 or args.points < 1:
            sys.exit("sdf_points.py: --frames and --points must be at least 1")
        samples, prim_types = synthetic_samples(args.frames, args.points)
    prebuild_s = time.perf_counter() - prebuild

    make_array = by_memcpy if args.fill == "memcpy" else from_numpy
    author_s, save_s, cpu_s = write(args.out, samples, prim_types, make_array)
    first = next(iter(samples.values()))
    report = {
        "side": "plain Python Sdf (usd-core)" + (", memcpy fill" if args.fill == "memcpy" else ""),
        "fill": args.fill,
        "frames": len(first),
        "points": int(first[0][1].shape[0]),
        "attributes": len(samples),
        "prebuild_s": prebuild_s,
        "author_s": author_s,
        "save_s": save_s,
        "total_s": author_s + save_s,
        "cpu_s": cpu_s,
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / (1024.0 * 1024.0 if sys.platform == "darwin" else 1024.0),
    }
    if args.compare_with:
        report["same_data"] = compare(args.out, args.compare_with, list(samples))
    print(json.dumps(report))


if __name__ == "__main__":
    main()
