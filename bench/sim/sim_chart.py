#!/usr/bin/env python3
"""Charts of the dtvr-sim predictions (docs/simulation.md#predictions).

    python3 bench/sim/sim_chart.py [--in bench/results/sim/predictions.json] [--out docs/images/simulation.png]
        [--before bench/results/sim/predictions_sweep_per_receiver.json]

Left: frames per second against nodes, for each compositing strategy and network, at one
volume (--volume), beside the published anchors. Middle: the winning strategy's frame time
split into its passes against nodes, for each volume, on InfiniBand. Right (with --before):
pass 1's time and share of the frame at --volume on InfiniBand, before (one pass-1 sweep
per receiver) and now (one sweep per group of up to 8 receivers).
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"pipeline": "o-", "direct": "s--", "binary-swap": "^:"}
NET = {"gpu_ib100": "IB 100G", "gpu_25gbe": "25GbE"}
COLOR = {"gpu_ib100": "tab:blue", "gpu_25gbe": "tab:red"}
# Published whole-frame rates (docs/simulation.md#anchors): (nodes, fps, label).
ANCHORS = [(32768, 12.5, "Kendall 2010 radix-k\n64 MP compositing only"),
           (64, 5.0, "Usher 2019 OSPRay DFB"),
           (5, 7.67, "the paper, 5 nodes (frog, 2007 GPUs)")]


def runs(path, size=None):
    out = [r for r in json.load(open(path))["runs"] if "report" in r]
    return [r for r in out if size is None or r["size"] == size]


def frame_lines(ax, data, volume):
    """Each network's and strategy's frames per second."""
    for net in NET:
        for strategy, style in STYLE.items():
            pts = sorted((r["nodes"], res["frame_ms"]) for r in data if r["network"] == net and r["volume"] == volume
                         for res in r["report"]["results"] if res["strategy"] == strategy)
            if pts:
                ax.plot([p[0] for p in pts], [1000 / p[1] for p in pts], style, color=COLOR[net],
                        label="%s, %s" % (NET[net], strategy))


def compositing_lines(ax, data, volume):
    """Compositing alone, the best strategy's pass 3 (what Kendall's figure times)."""
    for net in NET:
        pts = sorted((r["nodes"], min(x["pass3_ms"] for x in r["report"]["results"])) for r in data
                     if r["network"] == net and r["volume"] == volume)
        if pts:
            ax.plot([p[0] for p in pts], [1000 / p[1] for p in pts], "x-", color=COLOR[net], alpha=0.5,
                    label="%s, pass 3 alone (best)" % NET[net])


def fps_panel(ax, data, volume):
    frame_lines(ax, data, volume)
    compositing_lines(ax, data, volume)
    for nodes, fps, label in ANCHORS:
        ax.plot([nodes], [fps], "k*", markersize=11)
        ax.annotate(label, (nodes, fps), textcoords="offset points", xytext=(6, 6), fontsize=7,
                    ha="left" if nodes < 1000 else "right")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("nodes (one GPU each)")
    ax.set_ylabel("frames per second")
    ax.set_title("simulated dtvr, %d$^3$ volume, %s image; * published" % (volume, data[0]["size"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")


def passes_panel(ax, data, net):
    for volume, color in zip(sorted({r["volume"] for r in data}), ["tab:green", "tab:orange", "tab:purple", "tab:brown"]):
        rows = sorted((r for r in data if r["network"] == net and r["volume"] == volume), key=lambda r: r["nodes"])
        if not rows:
            continue
        best = [min(r["report"]["results"], key=lambda x: x["frame_ms"]) for r in rows]
        nodes = [r["nodes"] for r in rows]
        for key, style in (("pass1_ms", ":"), ("pass2_ms", "--"), ("pass3_ms", "-.")):
            ax.plot(nodes, [b[key] for b in best], style, color=color)
        ax.plot(nodes, [b["frame_ms"] for b in best], "o-", color=color, label="%d$^3$ frame" % volume)
    ax.plot([], [], "k:", label="pass 1 (shadow maps)")
    ax.plot([], [], "k--", label="pass 2 (render)")
    ax.plot([], [], "k-.", label="pass 3 (compositing + gather)")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("nodes")
    ax.set_ylabel("ms (best strategy per point)")
    ax.set_title("passes, %s" % NET[net])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def best_by_nodes(data, net, volume):
    rows = sorted((r for r in data if r["network"] == net and r["volume"] == volume), key=lambda r: r["nodes"])
    return [(r["nodes"], min(r["report"]["results"], key=lambda x: x["frame_ms"])) for r in rows]


def before_after_panel(ax, before, now, volume, net):
    for data, label, color in ((before, "one sweep per receiver", "tab:gray"), (now, "one sweep per 8 receivers", "tab:blue")):
        pts = best_by_nodes(data, net, volume)
        nodes = [p[0] for p in pts]
        ax.plot(nodes, [p[1]["pass1_ms"] for p in pts], "o-", color=color, label="pass 1 ms, " + label)
        ax.plot(nodes, [p[1]["frame_ms"] for p in pts], "s--", color=color, alpha=0.6, label="frame ms, " + label)
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("nodes")
    ax.set_ylabel("ms (best strategy per point)")
    ax.set_title("pass 1 before and after the shared sweep, %d$^3$, %s" % (volume, NET[net]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="inp", default="bench/results/sim/predictions.json")
    ap.add_argument("--out", default="docs/images/simulation.png")
    ap.add_argument("--volume", type=int, default=2048)
    ap.add_argument("--size", default=None)
    ap.add_argument("--before", default=None, help="predictions of the per-receiver pass 1, for the third panel")
    a = ap.parse_args()
    data = runs(a.inp, a.size)
    panels = 3 if a.before else 2
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 5.2))
    fps_panel(axes[0], data, a.volume)
    passes_panel(axes[1], data, "gpu_ib100")
    if a.before:
        before_after_panel(axes[2], runs(a.before, a.size), data, a.volume, "gpu_ib100")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
