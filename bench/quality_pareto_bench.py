#!/usr/bin/env python3
"""Error against the integral and frame time of quality settings, per scene, in one run.

For each scene: the reference (`dtvr render --method reference`, step --reference-step
times the scene's own slice spacing) at --error-size pixels square, and every configuration's
RMS error against it at that size; then rounds of `dtvr orbit` at --size (frame 0 left
out: it builds the programs), the configurations interleaved round by round so that all
see the same load on a shared machine. Reports each configuration's median frame time,
its ratio to the first configuration's in the same round (median over rounds) and its
error. Writes NAME.json, NAME.csv and NAME.png (error against frame time ratio, one
panel per scene) in --out.

Usage: /usr/bin/python3 bench/quality_pareto_bench.py
           [--scenes scenes/ct_head.json,default] [--configs "label=dtvr options;..."]
           [--rounds 3] [--frames 4] [--size 512] [--error-size 64] [--out bench/results]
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

from kernel_ab_bench import load_average, median_frame_ms, scene_args

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_CONFIGS = ("default=;half spacing=--slice-spacing-factor 0.5;pre-integrated=--preintegrated on;"
                   "pre-integrated, 2 sub-samples=--preintegrated on --sub-samples 2;"
                   "pre-integrated, 4 sub-samples=--preintegrated on --sub-samples 4")


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="scenes/ct_head.json,scenes/ct_head_thin.json,scenes/headsq.json,default")
    ap.add_argument("--configs", default=DEFAULT_CONFIGS,
                    help="label=options pairs separated by ';' (the first is the baseline); the option "
                         "--slice-spacing-factor F stands for the scene's own spacing times F")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=4)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--error-size", type=int, default=64)
    ap.add_argument("--reference-step", type=float, default=0.25,
                    help="the reference's step in units of the scene's own slice spacing (its auto spacing is "
                         "half the smallest voxel: 0.25 is an eighth of a voxel)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--name", default="quality_pareto")
    return ap.parse_args()


def scene_spacing(dtvr, scene, tmp):
    """The scene's resolved slice spacing, from one tiny render's --stats."""
    stats = os.path.join(tmp, "facts.json")
    subprocess.run([dtvr, "render", *scene_args(scene), "--size", "8x8", "--out", os.path.join(tmp, "f.exr"),
                    "--stats", stats], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return json.load(open(stats))["slice_spacing"]


def expand(options, spacing):
    """A configuration's options, with --slice-spacing-factor F made --slice-spacing."""
    words = options.split()
    if "--slice-spacing-factor" in words:
        i = words.index("--slice-spacing-factor")
        words[i:i + 2] = ["--slice-spacing", repr(spacing * float(words[i + 1]))]
    return words


def rms_error(dtvr, scene, words, size, reference, tmp):
    out = os.path.join(tmp, "e.exr")
    subprocess.run([dtvr, "render", *scene_args(scene), *words, "--size", f"{size}x{size}", "--out", out],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    cmp = subprocess.run([os.path.join(os.path.dirname(dtvr), "bench", "dtvr-bench"), "compare", out, reference],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(cmp)["rms"]


def measure_scene(args, dtvr, scene, configs, tmp):
    spacing = scene_spacing(dtvr, scene, tmp)
    reference = os.path.join(tmp, "ref.exr")
    subprocess.run([dtvr, "render", *scene_args(scene), "--method", "reference", "--reference-step",
                    repr(args.reference_step * spacing), "--size", f"{args.error_size}x{args.error_size}",
                    "--out", reference], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rows = [{"label": label, "options": " ".join(expand(opts, spacing)), "ms": [], "ratios": [],
             "rms": rms_error(dtvr, scene, expand(opts, spacing), args.error_size, reference, tmp)}
            for label, opts in configs]
    loads = []
    for r in range(args.rounds):
        loads.append(load_average())
        for row in rows:
            row["ms"].append(median_frame_ms(dtvr, scene, args.frames, args.size, extra=row["options"].split()))
            row["ratios"].append(row["ms"][-1] / rows[0]["ms"][-1])
        print(f"{scene} round {r + 1}: " + ", ".join(f"{row['label']} {row['ms'][-1]:.0f} ms" for row in rows),
              flush=True)
    for row in rows:
        row["median_ms"] = statistics.median(row["ms"])
        row["median_ratio"] = statistics.median(row["ratios"])
    return {"scene": scene, "slice_spacing": spacing, "reference_step": args.reference_step * spacing, "rows": rows,
            "load_average": loads}


def write(args, results):
    os.makedirs(args.out, exist_ok=True)
    stem = os.path.join(args.out, args.name)
    meta = {k: getattr(args, k) for k in ("rounds", "frames", "size", "error_size", "reference_step")}
    meta["command"] = " ".join(sys.argv)
    json.dump({"run": meta, "scenes": results}, open(stem + ".json", "w"), indent=1)
    with open(stem + ".csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "config", "options", "rms", "median_ms", "median_ratio"])
        for s in results:
            for row in s["rows"]:
                w.writerow([s["scene"], row["label"], row["options"], f"{row['rms']:.3e}", f"{row['median_ms']:.0f}",
                            f"{row['median_ratio']:.3f}"])
    fig, axes = plt.subplots(1, len(results), figsize=(3.6 * len(results), 3.6), squeeze=False)
    for ax, s in zip(axes[0], results):
        for i, row in enumerate(s["rows"]):
            ax.plot(row["median_ratio"], row["rms"], "o", color=f"C{i}", label=row["label"])
        ax.axhline(1e-3, color="grey", ls=":")
        ax.axvline(1.5, color="grey", ls=":")
        ax.set_yscale("log")
        ax.set_xlabel("frame time / default (median of rounds)")
        ax.set_title(os.path.basename(s["scene"]), fontsize=9)
    axes[0][0].set_ylabel(f"RMS error at {args.error_size}x{args.error_size}")
    axes[0][-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(stem + ".png", dpi=100)
    print("wrote", stem + ".json", stem + ".csv", stem + ".png")


def main():
    args = parse_args()
    dtvr = os.path.join(args.build, "dtvr")
    configs = [tuple(c.split("=", 1)) for c in args.configs.split(";")]
    with tempfile.TemporaryDirectory() as tmp:
        results = [measure_scene(args, dtvr, scene, configs, tmp) for scene in args.scenes.split(",")]
    write(args, results)


if __name__ == "__main__":
    main()
