#!/usr/bin/env python3
"""Chart of `dtvr-bench accuracy --sweep defaults` results (one JSON per scene): RMS error
against the reference and frame time of the default quality's settings as used (light
512, early termination on), post-classified and pre-integrated, slice spacing 1 to 1/8
voxel (the numbers beside the points); crosses: early termination off at the default
spacing; squares: a 2048 light buffer. The dotted line is the target 1e-3.

Usage: /usr/bin/python3 bench/accuracy_defaults_chart.py [--out CHART.png] bench/results/accuracy_defaults_*.json
       (writes bench/results/accuracy_defaults.png unless --out names another file)
"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def scene_name(d):
    return os.path.basename(d["scene"]) if d["scene"] != "(default scene)" else "head phantom (default)"


def plot_scene(ax, d):
    rows = d["rows"]
    for pre, style in ((False, "o-"), (True, "^--")):
        rs = sorted([r for r in rows if r["preintegrated"] == pre and r["early_termination"]
                     and r["light_resolution"] == 512], key=lambda r: -r["slice_spacing_voxels"])
        ax.loglog([r["time_ms"] for r in rs], [r["rmse"] for r in rs], style,
                  label="pre-integrated" if pre else "post-classified")
        for r in rs:
            ax.annotate(f'{r["slice_spacing_voxels"]:g}', (r["time_ms"], r["rmse"]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    for r in rows:
        if not r["early_termination"]:
            ax.loglog(r["time_ms"], r["rmse"], "x", color="C1" if r["preintegrated"] else "C0", ms=8)
        elif r["light_resolution"] == 2048:
            ax.loglog(r["time_ms"], r["rmse"], "s", color="C0", mfc="none", ms=8)
    ax.axhline(1e-3, color="k", ls=":", lw=1)
    ax.set_title(f'{scene_name(d)}, {d["image"][0]}x{d["image"][1]}', fontsize=10)
    ax.set_xlabel("frame time (ms, median; loaded 2-core machine)")
    ax.set_ylabel("RMS error against the reference")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main(paths, out=None):
    fig, axes = plt.subplots(1, len(paths), figsize=(5.5 * len(paths), 4.5), squeeze=False)
    for ax, path in zip(axes[0], paths):
        plot_scene(ax, json.load(open(path)))
    fig.tight_layout()
    out = out or os.path.join(os.path.dirname(os.path.abspath(paths[0])), "accuracy_defaults.png")
    fig.savefig(out, dpi=100)
    print("wrote", out)


if __name__ == "__main__":
    args = sys.argv[1:]
    chart = None
    if len(args) >= 2 and args[0] == "--out":
        chart, args = args[1], args[2:]
    main(args, chart)
