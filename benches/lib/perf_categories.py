#!/usr/bin/env python3
"""Groups `perf report --sort dso,sym --stdio` output (on stdin) into the places an author
run spends its CPU time: ours (Rust), the bridge's Python, Vt's numpy conversion, usdc
packing, the kernel, libc copies and allocation. The optional argument is the take's
fatigue-bench JSON report, for a header line."""
import json
import re
import sys


def category(dso, sym):
    if "Vt_ArrayFromBuffer" in sym or "Vt_Convert" in sym:
        return "Vt arrays from numpy buffers (Vt.*Array.FromNumpy)"
    if "CrateFile" in sym or "IntegerCompression" in sym:
        return "usdc packing (Sdf.Layer.Save)"
    if "libusd" in dso or "libtbb" in dso or dso.startswith("_"):
        return "other USD (Sdf specs, time-sample maps, ...)"
    if "kernel" in dso:
        return "kernel (page-cache writes, page faults, scheduling)"
    if "libc.so" in dso and ("memmove" in sym or "memcpy" in sym):
        return "libc memmove/memcpy (array copies)"
    if "libc.so" in dso or "libstdc++" in dso:
        return "libc/libstdc++ (malloc, free, strings)"
    if "fatigue-bench" in dso:
        return "our Rust (signals, physiology, rig, layer logic)"
    if "python" in dso:
        return "Python interpreter (the bridge's calls into pxr)"
    if "ld-linux" in dso:
        return "dynamic loader (start-up)"
    if "libm" in dso:
        return "libm"
    return "other"


def main():
    if len(sys.argv) > 1:
        with open(sys.argv[1]) as f:
            take = json.load(f)
        print(f"{take['frames']} frames: {take['total_s']:.2f} s wall, {take['cpu_s']:.2f} s cpu in the author run; "
              "the profile covers the whole process (inputs built before the run included)")
    totals, ours = {}, {}
    for line in sys.stdin:
        m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.*)", line)
        if not m:
            continue
        share, dso, sym = float(m[1]), m[2], m[3]
        c = category(dso, sym)
        totals[c] = totals.get(c, 0.0) + share
        if "fatigue-bench" in dso:
            key = "::".join(sym.split("::")[:3])[:80]
            ours[key] = ours.get(key, 0.0) + share
    for c, share in sorted(totals.items(), key=lambda x: -x[1]):
        print(f"{share:6.1f} %  {c}")
    print("our Rust, by function:")
    for key, share in sorted(ours.items(), key=lambda x: -x[1])[:8]:
        print(f"{share:6.1f} %    {key}")


if __name__ == "__main__":
    main()
