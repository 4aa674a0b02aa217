#!/usr/bin/python3
"""Charts of `dtvr-bench stability --json stability.json`: one panel per failure case of
half-angle slicing. Usage: /usr/bin/python3 bench/stability_chart.py [IN.json] [OUT.png]
(defaults: bench/results/stability.json -> bench/results/stability.png). Where
IN's folder also holds stability_expm1.json (the same bench run with DTVR_KERNEL_DIR
pointing at kernels whose eye alpha is -expm1(-sigma h)), the near-transparent panel
shows it beside the embedded kernels."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows_of(data, case):
    return [r for r in data["rows"] if r["case"] == case]


def by(rows, key):
    groups = {}
    for r in rows:
        groups.setdefault(r[key] if not isinstance(r[key], list) else tuple(r[key]), []).append(r)
    return groups


def angle_panel(ax, rows):
    whole = [r for r in rows if r["angle_deg"] == int(r["angle_deg"])]
    ax.semilogy([r["angle_deg"] for r in whole], [r["rmse"] for r in whole], label="RMS error vs reference")
    ch = [r for r in whole if "change_per_degree" in r]
    ax.semilogy([r["angle_deg"] - 0.5 for r in ch], [r["change_per_degree"] for r in ch],
                label="image change per degree")
    ax.axvline(90, color="gray", ls=":", lw=1)
    ax.set_xlabel("angle between view and light.direction (deg)")
    ax.set_title("light angle sweep (spacing 1 voxel): no pop at 90°")
    ax.legend(fontsize=7)


def parallel_panel(ax, rows):
    near0 = sorted([r for r in rows if r["angle_deg"] <= 10], key=lambda r: r["angle_deg"])
    near180 = sorted([r for r in rows if r["angle_deg"] >= 170], key=lambda r: -r["angle_deg"])
    ax.plot([r["angle_deg"] for r in near0], [r["rmse"] for r in near0], "o-", ms=3,
            label="antiparallel: light faces the eye (x = angle)")
    ax.plot([180 - r["angle_deg"] for r in near180], [r["rmse"] for r in near180], "s-", ms=3,
            label="parallel: light behind the viewer (x = 180 - angle)")
    for deg, ls in ((45, "--"), (135, ":")):
        ref = [r["rmse"] for r in rows if r["angle_deg"] == deg]
        if ref:
            ax.axhline(ref[0], color="gray", ls=ls, lw=1, label=f"{deg}° (well conditioned)")
    ax.set_xlabel("degrees from exactly (anti)parallel")
    ax.set_ylabel("RMS error")
    ax.set_ylim(bottom=0)
    ax.set_title("light almost (anti)parallel to the view")
    ax.legend(fontsize=6)


def grazing_panels(ax_err, ax_hf, rows):
    for spacing, rs in sorted(by(rows, "slice_spacing").items(), reverse=True):
        rs = sorted(rs, key=lambda r: r["angle_deg"])
        ax_err.semilogy([r["angle_deg"] for r in rs], [r["rmse"] for r in rs], "o-", ms=3, label=f"spacing {spacing}")
        ax_hf.plot([r["angle_deg"] for r in rs], [r["hf_ratio"] for r in rs], "o-", ms=3, label=f"spacing {spacing}")
    ax_err.set_xlabel("view angle from the slab normal (deg)")
    ax_err.set_ylabel("RMS error")
    ax_err.set_title("thin slab (3 voxels), grazing views: error")
    ax_err.legend(fontsize=7)
    ax_hf.axhline(1, color="gray", ls=":", lw=1)
    ax_hf.set_xlabel("view angle from the slab normal (deg)")
    ax_hf.set_ylabel("Laplacian energy / reference's")
    ax_hf.set_title("thin slab: high-frequency energy (stripes)")
    ax_hf.legend(fontsize=7)


def opaque_panel(ax, rows):
    for rd, rs in sorted(by(rows, "reference_distance").items(), reverse=True):
        rs = sorted(rs, key=lambda r: r["slice_spacing"])
        ax.loglog([r["slice_spacing"] for r in rs], [r["rmse"] for r in rs], "o-", ms=3,
                  label=f"ref. distance {rd:g}: error")
        ax.loglog([r["slice_spacing"] for r in rs], [max(r["et_max_abs_change"], 1e-7) for r in rs], "x:", ms=4,
                  label=f"ref. distance {rd:g}: max change by ET")
    ax.set_xlabel("slice spacing (voxels)")
    ax.set_title("near-opaque TF (a = 1)")
    ax.legend(fontsize=6)


def transparent_panel(ax, rows, expm1_rows):
    rs = sorted(rows, key=lambda r: r["slice_spacing"])
    x = [r["slice_spacing"] for r in rs]
    ax.loglog(x, [r["rel_rmse_front_to_back"] for r in rs], "o-", ms=3, label="front to back vs reference")
    if expm1_rows:
        es = sorted(expm1_rows, key=lambda r: r["slice_spacing"])
        ax.loglog([r["slice_spacing"] for r in es], [r["rel_rmse_front_to_back"] for r in es], "^-", ms=3,
                  label="front to back, alpha = -expm1(-sigma h)")
    ax.loglog(x, [r["rel_rmse_back_to_front"] for r in rs], "s--", ms=3, label="back to front vs reference")
    ax.loglog(x, [max(r["rel_rms_between_orders"], 1e-9) for r in rs], "x:", ms=4, label="between the two orders")
    ax.set_xlabel("slice spacing (voxels)")
    ax.set_ylabel("relative RMS error")
    ax.set_title("near-transparent TF (a <= 0.002): float32")
    ax.legend(fontsize=7)


def spike_panels(ax_sp, ax_t, rows):
    for width, rs in sorted(by(rows, "spike_width").items(), reverse=True):
        rs = sorted(rs, key=lambda r: r["slice_spacing"])
        shell = rs[0]["shell_voxels"]
        x = [r["slice_spacing"] for r in rs]
        line, = ax_sp.loglog(x, [r["rel_rmse"] for r in rs], "o-", ms=3, label=f"shell {shell:g} vox: post-classified, lit")
        c = line.get_color()
        ax_sp.loglog(x, [r["rel_rmse_unlit"] for r in rs], "s--", ms=3, color=c,
                     label=f"shell {shell:g} vox: post-classified, unlit")
        if "rel_rmse_preintegrated" in rs[0]:  # the slicer with quality.preintegrated
            ax_sp.loglog(x, [r["rel_rmse_preintegrated"] for r in rs], "D-", ms=3, color=c, alpha=0.6,
                         label=f"shell {shell:g} vox: pre-integrated, lit")
            ax_sp.loglog(x, [r["rel_rmse_unlit_preintegrated"] for r in rs], "^:", ms=4, color=c,
                         label=f"shell {shell:g} vox: pre-integrated, unlit")
            ax_sp.loglog(x, [r["rel_rmse_unlit_preintegrated_emulated"] for r in rs], "x", ms=5, color=c,
                         label=f"shell {shell:g} vox: host emulation, unlit")
        else:  # results from before the slicer had it: the host emulation only
            ax_sp.loglog(x, [r["rel_rmse_unlit_preintegrated"] for r in rs], "^:", ms=4, color=c,
                         label=f"shell {shell:g} vox: pre-integrated (emulated), unlit")
        ax_sp.axvline(shell, color=c, ls=":", lw=0.8)
        ax_t.loglog([r["time_ms"] for r in rs], [r["rel_rmse"] for r in rs], "o-", ms=3, color=c,
                    label=f"shell {shell:g} vox: post-classified")
        if "time_ms_preintegrated" in rs[0]:
            ax_t.loglog([r["time_ms_preintegrated"] for r in rs], [r["rel_rmse_preintegrated"] for r in rs], "D--",
                        ms=3, color=c, label=f"shell {shell:g} vox: pre-integrated")
    ax_sp.set_xlabel("slice spacing (voxels)")
    ax_sp.set_ylabel("relative RMS error")
    ax_sp.set_title("narrow TF spike: aliasing")
    ax_sp.legend(fontsize=5)
    ax_t.set_xlabel("frame time (ms, median of 3)")
    ax_t.set_ylabel("relative RMS error (lit)")
    ax_t.set_title("spike: error against time")
    ax_t.legend(fontsize=6)


def bricks_panel(ax, rows):
    for empty, rs in by(rows, "empty_middle").items():
        worst = {}
        for r in rs:
            worst[r["brick_count"]] = max(worst.get(r["brick_count"], 0), r["max_abs_vs_single"])
        n = sorted(worst)
        ax.semilogy(n, [max(worst[k], 1e-9) for k in n], "o-", ms=3,
                    label="empty middle bricks" if empty else "full volume")
    ax.axhline(1e-4, color="red", ls=":", lw=1, label="SPEC §6 bound 1e-4")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("bricks (2,4,8,16 x1x1; 16x2x2); 1e-9 = identical")
    ax.set_ylabel("max |image - single brick|")
    ax.set_title("thin and empty bricks")
    ax.legend(fontsize=7)


def close_panel(ax, rows):
    for gap, rs in sorted(by(rows, "gap_diagonals").items(), reverse=True):
        rs = sorted(rs, key=lambda r: r["slice_spacing"])
        ax.loglog([r["slice_spacing"] for r in rs], [r["rmse"] for r in rs], "o-", ms=3,
                  label="eye inside" if gap < 0 else f"eye {gap:g} diagonals out")
    ax.set_xlabel("slice spacing (voxels)")
    ax.set_ylabel("RMS error")
    ax.set_title("perspective eye close (fov 90°)")
    ax.legend(fontsize=6)


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "bench/results/stability.json"
    dst = sys.argv[2] if len(sys.argv) > 2 else "bench/results/stability.png"
    with open(src) as f:
        data = json.load(f)
    fig, axes = plt.subplots(3, 4, figsize=(20, 13))
    a = axes.flat
    angle_panel(next(a), rows_of(data, "angle"))
    parallel_panel(next(a), rows_of(data, "angle"))
    grazing_panels(next(a), next(a), rows_of(data, "grazing"))
    opaque_panel(next(a), rows_of(data, "opaque"))
    expm1_path = os.path.join(os.path.dirname(src) or ".", "stability_expm1.json")
    expm1_rows = []
    if os.path.exists(expm1_path):
        with open(expm1_path) as f:
            expm1_rows = rows_of(json.load(f), "transparent")
    transparent_panel(next(a), rows_of(data, "transparent"), expm1_rows)
    spike_panels(next(a), next(a), rows_of(data, "spike"))
    bricks_panel(next(a), rows_of(data, "bricks"))
    close_panel(next(a), rows_of(data, "close"))
    for ax in a:
        ax.axis("off")
    size = data["image"]
    fig.suptitle(f"dtvr: where half-angle slicing fails ({size[0]}x{size[1]} images, "
                 f"errors against the double-precision reference)")
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(dst, dpi=90)
    print("wrote", dst)


if __name__ == "__main__":
    main()
