#!/usr/bin/env python3
"""Two dtvr-micro binaries (before and after a kernel change) run alternately, so that
both see the same load on a shared, noisy machine: per round and vector width, one run
of each (the order flips every round), each run filtered to the uint8 eye_slice and
light_slice cases (the middle slice of the default scene, 512^2, 128^3) and reporting
their medians over its 21 launches (--types adds uint16 and float32 cases; --old-kernels /
--new-kernels run one binary with two kernel folders through DTVR_KERNEL_DIR). Per width and kernel: the median over the rounds of
the old and the new medians and of the new/old ratio of each round's pair (a ratio of
runs made seconds apart cancels most of the load's drift).

Usage: /usr/bin/python3 bench/interleaved_micro.py OLD_DTVR_MICRO NEW_DTVR_MICRO
           [--rounds 7] [--widths 1,4,8,16] [--types uint8] [--old-kernels DIR] [--new-kernels DIR]
           [--json bench/results/kernel_unification.json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

def case_filter(types):
    return "--benchmark_filter=^(eye|light)_slice/img512/vol128/(" + "|".join(types) + ")/"


def run_once(binary, width, types, kernel_dir=None):
    """The median ms of eye_slice and light_slice per voxel type of one dtvr-micro run."""
    env = dict(os.environ)
    if kernel_dir:
        env["DTVR_KERNEL_DIR"] = kernel_dir
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        subprocess.run([binary, "--vector-width", str(width), "--overhead-frames", "0", "--json", out.name,
                        case_filter(types)], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       env=env)
        rows = json.load(open(out.name))["rows"]
    return {r["name"].split("/")[0] + "/" + r["name"].split("/")[3]: r["median_ms"] for r in rows}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--rounds", type=int, default=7)
    p.add_argument("--widths", default="1,4,8,16")
    p.add_argument("--types", default="uint8")
    p.add_argument("--old-kernels", default=None)
    p.add_argument("--new-kernels", default=None)
    p.add_argument("--json", default=None)
    a = p.parse_args()
    widths = [int(w) for w in a.widths.split(",")]
    types = a.types.split(",")
    kernels = [f"{k}/{t}" for t in types for k in ("eye_slice", "light_slice")]
    runs = {w: {"old": [], "new": []} for w in widths}
    load_before = os.getloadavg()
    for r in range(a.rounds):
        for w in widths:
            order = ["old", "new"] if r % 2 == 0 else ["new", "old"]
            for which in order:
                runs[w][which].append(run_once(getattr(a, which), w, types, getattr(a, which + "_kernels")))
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    result = {"command": " ".join(["/usr/bin/python3", "bench/interleaved_micro.py"] + sys.argv[1:]),
              "filter": case_filter(types), "environment": {"POCL_MAX_PTHREAD_COUNT": os.environ.get("POCL_MAX_PTHREAD_COUNT")},
              "load_average_before": load_before,
              "load_average_after": os.getloadavg(), "widths": {}}
    print(f"{'kernel':20} {'vw':>3} {'old ms':>8} {'new ms':>8} {'new/old':>8} {'ratio range':>15}")
    for w in widths:
        per_kernel = {}
        for kernel in kernels:
            old = [x[kernel] for x in runs[w]["old"]]
            new = [x[kernel] for x in runs[w]["new"]]
            ratios = [n / o for n, o in zip(new, old)]
            per_kernel[kernel] = {"old_median_ms": statistics.median(old), "new_median_ms": statistics.median(new),
                                  "ratio_median": statistics.median(ratios), "ratios": ratios,
                                  "old_ms": old, "new_ms": new}
            k = per_kernel[kernel]
            print(f"{kernel:20} {w:3d} {k['old_median_ms']:8.3f} {k['new_median_ms']:8.3f} {k['ratio_median']:8.3f}"
                  f"   {min(ratios):.3f}-{max(ratios):.3f}")
        result["widths"][str(w)] = per_kernel
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
