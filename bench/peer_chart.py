#!/usr/bin/env python3
"""Chart of bench/peer_bench.py's JSON: seconds per frame against ranks for each renderer
and mode (log scale), and the RMS error against the reference integrator of the images
whose model agrees with it (ambient 1, unshaded). Writes the PNG beside the JSON.

Usage: /usr/bin/python3 bench/peer_chart.py bench/results/peer.json
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {("paraview", "unshaded"): ("ParaView, no shading", "C0", "o--"),
         ("paraview", "shaded"): ("ParaView, gradient shading", "C1", "s--"),
         ("paraview", "shadows"): ("ParaView, volumetric shadows", "C3", "^--"),
         ("dtvr", "shadows"): ("dtvr orbit, shadows (defaults)", "C2", "D-")}


def time_panel(ax, rows):
    for key, (label, color, fmt) in STYLE.items():
        rs = [r for r in rows if (r["renderer"], r["mode"]) == key and "s_per_frame" in r]
        if rs:
            ax.plot([r["ranks"] for r in rs], [r["s_per_frame"] for r in rs], fmt, color=color, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("MPI ranks (one node, 2 cores)")
    ax.set_ylabel("s / frame (median over the orbit)")
    ax.set_xticks(sorted({r["ranks"] for r in rows}))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)


def error_panel(ax, err):
    labels, values, colors = [], [], []
    for k in sorted(k for k in err if k.startswith("paraview_unshaded_")):
        labels.append(f"ParaView\n{k.rsplit('_', 1)[1]} rank(s)")
        values.append(err[k])
        colors.append("C0")
    for k, label in (("dtvr_float", "dtvr\nfloat EXR"), ("dtvr_8bit", "dtvr\nrounded to 8 bit"),
                     ("dtvr_no_early_termination", "dtvr, early\ntermination off"),
                     ("reference_8bit_floor", "reference\nrounded to 8 bit")):
        if k in err:
            labels.append(label)
            values.append(err[k])
            colors.append("C2" if k.startswith("dtvr") else "0.5")
    ax.bar(range(len(values)), values, color=colors)
    ax.set_xticks(range(len(values)))
    ax.set_xticklabels(labels, fontsize=6.5, rotation=25, ha="right")
    ax.set_ylabel("RMS over linear RGB vs reference")
    ax.set_title("ambient 1, no shading (emission-absorption)", fontsize=9)
    for i, v in enumerate(values):
        ax.text(i, v, f"{v:.1e}", ha="center", va="bottom", fontsize=7)


def montage(path):
    """Frame 0 of each renderer and mode (1 rank) side by side, half size, labelled."""
    from PIL import Image, ImageDraw
    stem = os.path.splitext(path)[0]
    tiles = [(f"{stem}_paraview_{m}_1.png", f"ParaView {m}") for m in ("unshaded", "shaded", "shadows")]
    tiles.append((f"{stem}_dtvr_shadows.png", "dtvr shadows"))
    tiles = [(p, label) for p, label in tiles if os.path.exists(p)]
    if not tiles:
        return
    sheet = Image.new("RGB", (256 * len(tiles), 256))
    for i, (p, label) in enumerate(tiles):
        sheet.paste(Image.open(p).convert("RGB").resize((256, 256)), (256 * i, 0))
        ImageDraw.Draw(sheet).text((256 * i + 6, 6), label, fill=(255, 255, 255))
    sheet.save(f"{stem}_images.png")


def main():
    path = sys.argv[1]
    with open(path) as f:
        d = json.load(f)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.6))
    time_panel(ax1, d["rows"])
    ax1.set_title(f"{d['volume']}, {d['image']}², {d['date']}", fontsize=9)
    if d.get("error_rms_rgb"):
        error_panel(ax2, d["error_rms_rgb"])
    fig.tight_layout()
    out = os.path.splitext(path)[0] + ".png"
    fig.savefig(out, dpi=110)
    montage(path)
    print(out)


if __name__ == "__main__":
    main()
