#!/usr/bin/python3
"""Roofline chart of a dtvr-micro run: each kernel at its arithmetic intensity (flops per
byte requested) and achieved GFLOP/s, under the measured bandwidth and FMA roofs.

    /usr/bin/python3 bench/roofline_chart.py [bench/results/micro.json] [bench/results/roofline.png]

Cases without flops (half conversions, transfers) have no place on the chart and are
listed in the legend's title instead. The peak probes themselves are not plotted.
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

src = sys.argv[1] if len(sys.argv) > 1 else "bench/results/micro.json"
out = sys.argv[2] if len(sys.argv) > 2 else "bench/results/roofline.png"
with open(src) as f:
    run = json.load(f)

bw, fl = run["peak"]["gb_per_s"], run["peak"]["gflop_per_s"]
rows = [r for r in run["rows"] if r["group"] not in ("peak", "transfer", "gather") and not r["name"].startswith("native1_")]
# The roof of the largest arrays probed (beyond the caches): the DRAM bandwidth.
probes = [r for r in run["rows"] if r["group"] == "peak" and r["unit"] == "bytes"]
largest = max((int(r["name"].split("MiB")[1]) for r in probes), default=0)
dram = max((r["gb_per_s"] for r in probes if r["name"].endswith(f"MiB{largest}")), default=0)
plotted = [r for r in rows if r["flops"] > 0 and r["bytes"] > 0]
skipped = [r["name"] for r in rows if not (r["flops"] > 0 and r["bytes"] > 0)]

fig, ax = plt.subplots(figsize=(10, 6.5))
ais = [r["arithmetic_intensity"] for r in plotted] or [1.0]
lo, hi = min(min(ais) / 4, 0.05), max(max(ais) * 4, 2 * fl / bw)
xs = [lo * (hi / lo) ** (i / 200) for i in range(201)]
ax.plot(xs, [min(fl, x * bw) for x in xs], "k-", lw=2,
        label=f"roof: {bw:.1f} GB/s (copy/triad), {fl:.1f} GFLOP/s (FMA chains)")
ax.axvline(fl / bw, color="0.7", ls=":", lw=1)
if dram > 0 and dram < bw:
    ax.plot(xs, [min(fl, x * dram) for x in xs], "k--", lw=1,
            label=f"{dram:.1f} GB/s: the same probes on {largest} MiB arrays (DRAM)")

colors = {"slice": "tab:red", "native": "tab:blue", "composite": "tab:green", "shadow": "tab:olive",
          "convert": "tab:purple"}
markers = {"slice": "o", "native": "s", "composite": "^", "shadow": "v", "convert": "D"}
for g in colors:
    pts = [r for r in plotted if r["group"] == g]
    if not pts:
        continue
    ax.scatter([r["arithmetic_intensity"] for r in pts], [r["gflop_per_s"] for r in pts], c=colors[g],
               marker=markers[g], s=45, label=g if g != "native" else "native C++ baseline", zorder=3)
    for r in pts:
        if g in ("slice", "native") and "/uint8" not in r["name"]:
            continue  # one label per kernel: the uint8 case (the others sit beside it)
        ax.annotate(r["name"].replace("/vol128", "").replace("/img512", ""), (r["arithmetic_intensity"], r["gflop_per_s"]),
                    fontsize=6.5, xytext=(4, 2), textcoords="offset points")

ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlim(lo, hi)
ax.set_ylim(min([r["gflop_per_s"] for r in plotted] + [fl]) / 4, fl * 2)
ax.set_xlabel("arithmetic intensity (flops per byte requested by the kernel)")
ax.set_ylabel("achieved GFLOP/s (median)")
m = run["machine"]
ax.set_title(f"dtvr-micro roofline: {m['device']}\n{m['driver']}, {m['compute_units']} compute units, "
             f"load {m.get('load_average_1min', 0):.1f}, {m['date']}; all uint8/uint16/float32 slice cases shown, uint8 labelled", fontsize=9)
ax.grid(True, which="both", alpha=0.3)
title = ("not plotted (no flops): " + ", ".join(skipped)) if skipped else None
leg = ax.legend(fontsize=7.5, loc="lower right", title=title, title_fontsize=6.5)
fig.tight_layout()
fig.savefig(out, dpi=130)
print("wrote", out)
