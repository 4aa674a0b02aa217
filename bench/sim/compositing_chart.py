#!/usr/bin/env python3
"""Chart of pass 3 against nodes for the four compositing strategies, one panel per
network, with the strategy `auto` picks marked (docs/simulation.md, "What the
predictions change", item 3).

    /usr/bin/python3 bench/sim/compositing_chart.py [--in bench/results/sim/predictions_compositing.json]
        [--out docs/images/simulation_compositing.png]
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"pipeline": "o-", "direct": "s--", "binary-swap": "^:", "root": "d-."}
NET = {"gpu_ib100": "InfiniBand 100 Gb/s", "gpu_25gbe": "25 GbE"}


def auto_pick(n):
    """comm/compositing.cpp resolve_strategy for Auto."""
    if n <= 6:
        return "root"
    return "binary-swap" if n & (n - 1) == 0 else "direct"


def pass3(path):
    """{network: {strategy: [(nodes, pass 3 ms)]}}"""
    out = {}
    for r in json.load(open(path))["runs"]:
        if "report" not in r:
            continue
        for res in r["report"]["results"]:
            out.setdefault(r["network"], {}).setdefault(res["strategy"], []).append((r["nodes"], res["pass3_ms"]))
    return out


def panel(ax, title, by_strategy):
    for strategy, style in STYLE.items():
        pts = sorted(by_strategy.get(strategy, []))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=strategy, markersize=4)
    auto = sorted((n, ms) for s, pts in by_strategy.items() for n, ms in pts if s == auto_pick(n))
    ax.plot([p[0] for p in auto], [p[1] for p in auto], "o", markersize=10, markerfacecolor="none",
            markeredgecolor="black", label="auto's pick")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("nodes (one brick each)")
    ax.set_ylabel("pass 3 ms (compositing and gather)")
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="path", default="bench/results/sim/predictions_compositing.json")
    ap.add_argument("--out", default="docs/images/simulation_compositing.png")
    a = ap.parse_args()
    data = pass3(a.path)
    fig, axes = plt.subplots(1, len(NET), figsize=(11, 4.2))
    for ax, (net, title) in zip(axes, NET.items()):
        panel(ax, title, data.get(net, {}))
    fig.suptitle("dtvr-sim: pass 3 of a 2048³ frame at 512², network only (--no-host-time)", fontsize=11)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
