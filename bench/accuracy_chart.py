#!/usr/bin/env python3
"""Charts of `dtvr-bench accuracy` results (one or more JSON files):
error against time with the Pareto front marked, error against slice spacing (the
convergence order) and error against light resolution.

Usage: /usr/bin/python3 bench/accuracy_chart.py bench/results/accuracy_*.json
       (writes bench/results/accuracy.png)
"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def pareto(rows):
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: r["time_ms"]):
        if r["rmse"] < best:
            front.append(r)
            best = r["rmse"]
    return front


def main(paths):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for path in paths:
        d = json.load(open(path))
        name = os.path.basename(d["scene"]) if d["scene"] != "(default scene)" else "head phantom"
        rows = [r for r in d["rows"] if r["bricks"] == [1, 1, 1] and not r["early_termination"]
                and r["tf_table_size"] == 4096]
        ref = d["reference"]["estimated_rms_error"]
        line = axes[0].loglog([r["time_ms"] for r in rows], [r["rmse"] for r in rows], "o", alpha=0.5,
                              label=f"{name} (all points)")[0]
        front = pareto(rows)
        axes[0].loglog([r["time_ms"] for r in front], [r["rmse"] for r in front], "-", color=line.get_color(),
                       label=f"{name} Pareto front")
        axes[0].axhline(ref, color=line.get_color(), ls=":", lw=1)
        for res in sorted({r["light_resolution"] for r in rows}):
            rs = sorted([r for r in rows if r["light_resolution"] == res], key=lambda r: r["slice_spacing_voxels"])
            if res == max(r["light_resolution"] for r in rows):
                axes[1].loglog([r["slice_spacing_voxels"] for r in rs], [r["rmse"] for r in rs], "o-",
                               color=line.get_color(), label=f"{name}, light {res}")
        finest = min(r["slice_spacing_voxels"] for r in rows)
        rs = sorted([r for r in rows if r["slice_spacing_voxels"] == finest], key=lambda r: r["light_resolution"])
        axes[2].semilogx([r["light_resolution"] for r in rs], [r["rmse"] for r in rs], "o-", color=line.get_color(),
                         label=f"{name}, spacing {finest} voxel")
        axes[1].axhline(ref, color=line.get_color(), ls=":", lw=1)
    axes[0].set_xlabel("frame time (ms, median)")
    axes[0].set_ylabel("RMS error against the reference")
    axes[0].set_title("error against time (dotted: reference's own error)")
    axes[1].set_xlabel("slice spacing (voxels)")
    axes[1].set_ylabel("RMS error")
    axes[1].set_title("convergence with slice spacing")
    axes[2].set_xlabel("light buffer resolution")
    axes[2].set_ylabel("RMS error")
    axes[2].set_title("error against light resolution")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(os.path.dirname(os.path.abspath(paths[0])), "accuracy.png")
    fig.savefig(out, dpi=100)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1:])
