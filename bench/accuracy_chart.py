#!/usr/bin/env python3
"""Charts of `dtvr-bench accuracy` results (one or more JSON files):
error against time with the Pareto front over all methods marked, error against slice
spacing / ray step (the convergence order) and error against light resolution (the
slicer's light buffer, or the light volume's texels per side). Colours are scenes,
markers are methods (o: half-angle slicing, s: the same with 16-bit buffers, ^: ray casting
with a 3D light volume).

Usage: /usr/bin/python3 bench/accuracy_chart.py bench/results/accuracy_*.json
       (writes bench/results/accuracy.png)
"""
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

MARKERS = {"slicing": "o", "lightvolume": "^", "slicing-float16": "s"}
STYLES = {"slicing": "-", "lightvolume": "--", "slicing-float16": ":"}


def pareto(rows):
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: r["time_ms"]):
        if r["rmse"] < best:
            front.append(r)
            best = r["rmse"]
    return front


def chart_rows(d):
    """The rows every panel compares: one brick, no early termination, the full TF table."""
    return [r for r in d["rows"] if r["bricks"] == [1, 1, 1] and not r["early_termination"]
            and r["tf_table_size"] == 4096]


def plot_convergence(axes, name, method, mrows, color):
    """Error against spacing at the finest light resolution measured at every spacing
    (extra points at fine spacings only would give a one-point line), and error against
    light resolution at the finest spacing."""
    style = MARKERS.get(method, "s") + STYLES.get(method, ":")
    spacings = {r["slice_spacing_voxels"] for r in mrows}
    res = max(q for q in {r["light_resolution"] for r in mrows}
              if {r["slice_spacing_voxels"] for r in mrows if r["light_resolution"] == q} == spacings)
    rs = sorted([r for r in mrows if r["light_resolution"] == res], key=lambda r: r["slice_spacing_voxels"])
    axes[1].loglog([r["slice_spacing_voxels"] for r in rs], [r["rmse"] for r in rs], style, color=color,
                   label=f"{name}, {method}, light {res}")
    finest = min(r["slice_spacing_voxels"] for r in mrows)
    rs = sorted([r for r in mrows if r["slice_spacing_voxels"] == finest], key=lambda r: r["light_resolution"])
    axes[2].loglog([r["light_resolution"] for r in rs], [r["rmse"] for r in rs], style, color=color,
                   label=f"{name}, {method}, spacing {finest} voxel")


def plot_methods(axes, name, rows):
    """Every method's points of one scene, in one colour; returns the colour."""
    color = None
    methods = sorted({r.get("method", "slicing") for r in rows}, key=lambda m: m != "slicing")
    for method in methods:
        mrows = [r for r in rows if r.get("method", "slicing") == method]
        pts = axes[0].loglog([r["time_ms"] for r in mrows], [r["rmse"] for r in mrows], MARKERS.get(method, "s"),
                             alpha=0.5, color=color, label=f"{name}, {method}")[0]
        color = pts.get_color()
        plot_convergence(axes, name, method, mrows, color)
    return color


def plot_front(ax, name, rows, color):
    """The Pareto front over all methods of this scene, its points ringed."""
    front = pareto(rows)
    ax.loglog([r["time_ms"] for r in front], [r["rmse"] for r in front], "-", color=color, lw=1.5,
              label=f"{name} Pareto front (all methods)")
    for r in front:
        ax.plot(r["time_ms"], r["rmse"], MARKERS.get(r.get("method", "slicing"), "s"), color=color,
                mfc="none", ms=10)


def label_axes(axes):
    axes[0].set_xlabel("frame time (ms, median)")
    axes[0].set_ylabel("RMS error against the reference")
    axes[0].set_title("error against time (ringed: Pareto front; dotted: reference's error)", fontsize=10)
    axes[1].set_xlabel("slice spacing = ray step (voxels)")
    axes[1].set_ylabel("RMS error")
    axes[1].set_title("convergence with slice spacing / ray step")
    axes[2].set_xlabel("light buffer / light volume texels per side")
    axes[2].set_ylabel("RMS error")
    axes[2].set_title("error against light resolution")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)


def main(paths):
    fig, axes = plt.subplots(1, 3, figsize=(16, 5))
    for path in paths:
        d = json.load(open(path))
        name = os.path.basename(d["scene"]) if d["scene"] != "(default scene)" else "head phantom"
        rows = chart_rows(d)
        ref = d["reference"]["estimated_rms_error"]
        color = plot_methods(axes, name, rows)
        plot_front(axes[0], name, rows, color)
        axes[0].axhline(ref, color=color, ls=":", lw=1)
        axes[1].axhline(ref, color=color, ls=":", lw=1)
    label_axes(axes)
    fig.tight_layout()
    out = os.path.join(os.path.dirname(os.path.abspath(paths[0])), "accuracy.png")
    fig.savefig(out, dpi=100)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1:])
