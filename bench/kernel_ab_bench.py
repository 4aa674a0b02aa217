#!/usr/bin/env python3
"""Frame time of two versions of the OpenCL kernels, interleaved in one run.

For each scene, alternates `dtvr orbit` with the kernels of an older commit (through
DTVR_KERNEL_DIR) and with the working tree's, round after round, so both see the same
load on a shared machine; reports each run's median frame time (frame 0 left out: it
builds the programs), the per-round ratio new / old, and the median ratio. Writes
kernel_ab.json, kernel_ab.csv and kernel_ab.png in --out.

Usage: /usr/bin/python3 bench/kernel_ab_bench.py --old-commit C [--scenes a.json,default,...]
           [--rounds 5] [--frames 5] [--size 512] [--out bench/results] [--name kernel_ab]
           [--old-args "--preintegrated off"] [--new-args "--preintegrated on"]
(--old-args and --new-args: extra `dtvr orbit` options for one side, to time a change of
defaults together with the kernels that come with it.)
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old-commit", required=True, help="the commit whose kernels/ is the baseline")
    ap.add_argument("--scenes", default="scenes/ct_head.json,scenes/headsq.json,default",
                    help="scene files, or default for the embedded scene")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--name", default="kernel_ab")
    ap.add_argument("--old-args", default="", help="extra dtvr orbit options with the old kernels")
    ap.add_argument("--new-args", default="", help="extra dtvr orbit options with the new kernels")
    return ap.parse_args()


def extract_kernels(commit, into):
    """The kernels/ folder of `commit`, written under `into`."""
    archive = subprocess.run(["git", "-C", ROOT, "archive", commit, "kernels"], check=True,
                             stdout=subprocess.PIPE).stdout
    subprocess.run(["tar", "-x", "-C", into], input=archive, check=True)
    return os.path.join(into, "kernels")


def scene_args(scene):
    """dtvr's options for a scene file of the source tree, or none for "default"."""
    return [] if scene == "default" else ["--scene", os.path.join(ROOT, scene)]


def median_frame_ms(dtvr, scene, frames, size, kernel_dir=None, extra=()):
    """One `dtvr orbit` run (with the kernels of `kernel_dir` where given, and the options
    `extra`): the median of its frames after the first."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "orbit.json")
        env = dict(os.environ, DTVR_KERNEL_DIR=kernel_dir) if kernel_dir else None
        subprocess.run([dtvr, "orbit", *scene_args(scene), "--frames", str(frames),
                        "--size", f"{size}x{size}", "--json", out, *extra], check=True, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        rows = json.load(open(out))["per_frame"][1:]
        return statistics.median(r["frame_ms"] for r in rows)


def load_average():
    return float(open("/proc/loadavg").read().split()[0])


def measure(args, old_dir):
    new_dir = os.path.join(ROOT, "kernels")
    dtvr = os.path.join(args.build, "dtvr")
    results = []
    for scene in args.scenes.split(","):
        old, new, loads = [], [], []
        for r in range(args.rounds):
            loads.append(load_average())
            old.append(median_frame_ms(dtvr, scene, args.frames, args.size, old_dir, args.old_args.split()))
            new.append(median_frame_ms(dtvr, scene, args.frames, args.size, new_dir, args.new_args.split()))
            print(f"{scene} round {r + 1}: old {old[-1]:.0f} ms, new {new[-1]:.0f} ms", flush=True)
        ratios = [n / o for n, o in zip(new, old)]
        results.append({"scene": scene, "old_ms": old, "new_ms": new, "ratios": ratios,
                        "median_ratio": statistics.median(ratios), "load_average": loads})
    return results


def write(args, results):
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.join(args.out, args.name)
    meta = {"old_commit": args.old_commit, "frames": args.frames, "size": args.size, "rounds": args.rounds,
            "old_args": args.old_args, "new_args": args.new_args, "command": " ".join(sys.argv)}
    json.dump({"run": meta, "scenes": results}, open(stem + ".json", "w"), indent=1)
    with open(stem + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "round", "old_ms", "new_ms", "ratio", "load_average"])
        for s in results:
            for i, (o, n, q, l) in enumerate(zip(s["old_ms"], s["new_ms"], s["ratios"], s["load_average"])):
                w.writerow([s["scene"], i + 1, f"{o:.1f}", f"{n:.1f}", f"{q:.3f}", l])
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(results), 3.6))
    for i, s in enumerate(results):
        ax.plot([i] * len(s["ratios"]), s["ratios"], "o", color="C0", alpha=0.5)
        ax.plot([i - 0.25, i + 0.25], [s["median_ratio"]] * 2, "k-", lw=2)
    ax.axhline(1.0, color="grey", ls=":")
    ax.set_xticks(range(len(results)), [os.path.basename(s["scene"]) for s in results])
    ax.set_xlim(-0.6, len(results) - 0.4)
    ax.set_ylabel(f"frame time, new / old kernels ({args.old_commit[:7]})")
    ax.set_title(f"{args.size}x{args.size}, rounds (dots) and median (bar)", fontsize=9)
    fig.tight_layout()
    fig.savefig(stem + ".png", dpi=100)
    print("wrote", stem + ".json", stem + ".csv", stem + ".png")


def main():
    args = parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        results = measure(args, extract_kernels(args.old_commit, tmp))
    write(args, results)


if __name__ == "__main__":
    main()
