#!/usr/bin/env python3
"""Chart of `dtvr-bench error-target` results: per scene, the spacing x light grid
(error against time, Pareto front marked) and the settings quality.error_target chose
for each target (stars), with the targets as dashed lines. A star below its line met
the target; a star near the front is a good buy.

Usage: /usr/bin/python3 bench/error_target_chart.py bench/results/error_target_*.json
       (writes bench/results/error_target.png)
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from accuracy_chart import pareto  # noqa: E402  (the same front as the accuracy charts)


def main(paths):
    fig, axes = plt.subplots(1, len(paths), figsize=(5.5 * len(paths), 4.5), squeeze=False)
    for ax, path in zip(axes[0], paths):
        with open(path) as f:
            d = json.load(f)
        grid, chosen = d["grid"], d["chosen"]
        ax.loglog([r["time_ms"] for r in grid], [r["rmse"] for r in grid], "o", alpha=0.4, label="grid")
        for r in grid:
            ax.annotate(f'{r["slice_spacing_voxels"]:g}/{r["light_resolution"]}', (r["time_ms"], r["rmse"]),
                        fontsize=6, alpha=0.6)
        front = pareto(grid)
        ax.loglog([r["time_ms"] for r in front], [r["rmse"] for r in front], "-", color="gray",
                  label="Pareto front of the grid")
        for i, r in enumerate(chosen):
            color = f"C{i + 1}"
            ax.axhline(r["error_target"], ls="--", color=color, lw=0.8)
            ax.loglog(r["time_ms"], r["rmse"], "*", ms=14, color=color,
                      label=f'target {r["error_target"]:g}: {r["slice_spacing_voxels"]:.2g} voxel, '
                            f'light {r["light_resolution"]}')
        ax.set_xlabel("frame time (ms, %dx%d)" % tuple(d["image"]))
        ax.set_ylabel("RMS error against the reference")
        ax.set_title(os.path.basename(d["scene"]), fontsize=10)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out = os.path.join(os.path.dirname(paths[0]), "error_target.png")
    fig.savefig(out, dpi=100)
    print(out)


if __name__ == "__main__":
    main(sys.argv[1:] or sorted(
        os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f)
        for f in os.listdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), "results"))
        if f.startswith("error_target_") and f.endswith(".json")))
