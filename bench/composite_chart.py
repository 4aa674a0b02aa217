#!/usr/bin/env python3
"""Chart of bench/composite_bench.py's results: per image size and rank count, the
median time of each dtvr strategy (its best backend and wire format; before and after
when the run has both) beside IceT's ordered strategies (best single-image strategy).

  /usr/bin/python3 bench/composite_chart.py bench/results/composite.json bench/results/composite.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def best_by(rows, key):
    """{group: (median_ms, method)} of the fastest method of each group."""
    out = {}
    for row in rows:
        g = key(row["method"])
        if g and (g not in out or row["median_ms"] < out[g][0]):
            out[g] = (row["median_ms"], row["method"])
    return out


def bars_of(case_runs):
    bars = []  # (label, ms, colour)
    for run in case_runs:
        rows = run["rows"]
        dtvr = best_by(rows, lambda m: m.split("/")[1] if m.startswith("dtvr/") else None)
        for strat in ("pipeline", "direct", "binary-swap", "root"):
            if strat in dtvr:
                colour = "#bbbbbb" if run["label"] == "before" else "#1f77b4"
                bars.append((f"dtvr {strat} ({run['label']})", dtvr[strat][0], colour))
        icet = best_by(rows, lambda m: m.split("/")[1] if m.startswith("icet/") else None)
        for strat in sorted(icet):
            bars.append((f"IceT {strat} ({icet[strat][1].split('/')[-1]})", icet[strat][0], "#d62728"))
    return bars


def main():
    data = json.load(open(sys.argv[1]))
    cases = {}
    for run in data["runs"]:
        cases.setdefault((run["width"], run["ranks"]), []).append(run)
    sizes = sorted({k[0] for k in cases})
    ranks = sorted({k[1] for k in cases})
    fig, axes = plt.subplots(len(sizes), len(ranks), figsize=(4.6 * len(ranks), 3.4 * len(sizes)), squeeze=False)
    for i, size in enumerate(sizes):
        for j, n in enumerate(ranks):
            ax = axes[i][j]
            runs = cases.get((size, n), [])
            bars = bars_of(runs)
            ax.barh(range(len(bars)), [b[1] for b in bars], color=[b[2] for b in bars])
            ax.set_yticks(range(len(bars)))
            ax.set_yticklabels([b[0] for b in bars], fontsize=7)
            ax.invert_yaxis()
            for k, b in enumerate(bars):
                ax.text(b[1], k, f" {b[1]:.2f}", va="center", fontsize=6)
            load = runs[-1]["load_before"][0] if runs else 0
            ax.set_title(f"{size}² · {n} ranks (load {load:.1f})", fontsize=9)
            ax.set_xlabel("median ms per composite (slowest rank)", fontsize=8)
    fig.suptitle("Ordered compositing of float RGBA layers: dtvr vs IceT (dtvr-composite-bench)", fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
