#!/usr/bin/env python3
"""Ranks that help (issue #15 item 4): on one node, N ranks x (cores/N) PoCL threads
against one rank with all cores, in one run.

For each scene, runs `dtvr orbit --json` as 1 rank x C threads, 2 ranks x C/2 threads
and 4 ranks x 1 thread (oversubscribed on 2 cores), C = --cores, the configurations
interleaved rep by rep so that the machine's load drifts over all of them alike. From
each orbit it keeps every frame but the first (kernels build, buffers fill) and reports
medians of the frame and of each pass (wall_ms), and per rank how long it worked in
passes 1 and 2 before it waited at their barrier (busy_ms), which says where the ranks
lose: the pass-1 wait (pass 1's wall time, which every receiver waits out), the render
pass's imbalance (the slowest rank's busy time against the mean), compositing. Ratios
are frame-time medians over the 1-rank median of the same run; CPU seconds per frame
from the children's rusage; the load average before and after from `uptime`.

The scenes: the embedded default scene ("default") and the peer benchmark's volume
(bench/peer_scene.py: a 256^3 uint8 volume of soft blobs plus noise at 512^2, "blobs").
`--orbit-args` passes options to every orbit (e.g. "--pipeline off").

    /usr/bin/python3 bench/ranks_bench.py --frames 6 --reps 3 \\
        --out bench/results/ranks   # ranks.json, ranks.csv, ranks.png
"""
import argparse
import csv
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import peer_scene  # noqa: E402


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_orbit(dtvr, scene, ranks, threads, frames, extra, out):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               POCL_MAX_PTHREAD_COUNT=str(threads))
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), "-x", "POCL_MAX_PTHREAD_COUNT",
           dtvr, "orbit", "--frames", str(frames), "--json", out] + (["--scene", scene] if scene else []) + extra
    cpu0 = children_cpu_s()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    cpu = children_cpu_s() - cpu0
    with open(out) as f:
        return json.load(f), cpu


def frame_numbers(row):
    """One frame's wall times and the per-rank busy times that explain them."""
    busy = row.get("busy_ms", [])
    render_busy = [b["render_pass"] for b in busy] or [row["render_ms"]]
    return {"frame_ms": row["frame_ms"], "shadow_ms": row["shadow_ms"], "render_ms": row["render_ms"],
            "composite_ms": row["composite_ms"],
            # The render pass's wall time less the mean rank's work: the idle wait that
            # the slowest rank costs the others.
            "render_imbalance_ms": max(render_busy) - statistics.mean(render_busy),
            "render_busy_mean_ms": statistics.mean(render_busy)}


def cpu_model(orbit):
    """From each rank's CPU ms per pass (load-independent work), frames 1.. of one orbit:
    the frame as the passes' barriers make it (the slowest rank's pass 1, then the
    slowest's pass 2, then pass 3), with frame pipelining (a rank starts the next frame's
    pass 1 as soon as its pass 2 is done: the slowest rank's pass 2 + pass 3 + next pass 1)
    and perfectly balanced (the mean rank's work). Sums in ms over the frames."""
    frames = orbit["per_frame"][1:]
    cpu = [[b["cpu_ms"] for b in f["busy_ms"]] for f in frames]
    synced = sum(max(c["shadow_pass"] for c in f) + max(c["render_pass"] for c in f) +
                 max(c["composite_pass"] for c in f) for f in cpu)
    piped = max(c["shadow_pass"] for c in cpu[0]) + sum(
        max(r["render_pass"] + r["composite_pass"] + (cpu[i + 1][k]["shadow_pass"] if i + 1 < len(cpu) else 0)
            for k, r in enumerate(f)) for i, f in enumerate(cpu))
    balanced = sum(statistics.mean(c["shadow_pass"] + c["render_pass"] + c["composite_pass"] for c in f) for f in cpu)
    total = sum(sum(c["shadow_pass"] + c["render_pass"] + c["composite_pass"] for c in f) for f in cpu)
    pass1 = sum(sum(c["shadow_pass"] for c in f) for f in cpu)
    return {"synced": synced, "pipelined": piped, "balanced": balanced, "total": total, "pass1": pass1,
            "frames": len(cpu)}


def summarize(runs):
    """Medians over every kept frame of every rep of one configuration."""
    frames = [frame_numbers(r) for run in runs for r in run["orbit"]["per_frame"][1:]]
    out = {k: statistics.median(f[k] for f in frames) for k in frames[0]}
    out["frames_kept"] = len(frames)
    out["cpu_s_per_frame"] = statistics.median(run["cpu_s"] / len(run["orbit"]["per_frame"]) for run in runs)
    out["rep_frame_ms"] = [statistics.median(r["frame_ms"] for r in run["orbit"]["per_frame"][1:]) for run in runs]
    out["bricks"] = runs[0]["orbit"]["bricks"]
    models = [cpu_model(run["orbit"]) for run in runs]
    # Per frame: the critical path the CPU work allows, and what pipelining or a perfect
    # balance would leave of it (medians over the reps).
    out["cpu_critical_ms"] = statistics.median(m["synced"] / m["frames"] for m in models)
    out["cpu_total_ms"] = statistics.median(m["total"] / m["frames"] for m in models)
    out["cpu_pass1_share"] = statistics.median(m["pass1"] / m["total"] for m in models)
    out["model_pipelined_over_synced"] = statistics.median(m["pipelined"] / m["synced"] for m in models)
    out["model_balanced_over_synced"] = statistics.median(m["balanced"] / m["synced"] for m in models)
    return out


def configurations(cores):
    return [(1, cores), (2, max(1, cores // 2)), (4, max(1, cores // 4))]


def measure(a, scenes):
    results = {name: {f"{n}x{t}": [] for n, t in configurations(a.cores)} for name in scenes}
    extra = a.orbit_args.split() if a.orbit_args else []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "orbit.json")
        for rep in range(a.reps):
            for name, scene in scenes.items():
                for n, t in configurations(a.cores):
                    orbit, cpu = run_orbit(a.dtvr, scene, n, t, a.frames, extra, out)
                    results[name][f"{n}x{t}"].append({"orbit": orbit, "cpu_s": cpu})
                    print(f"rep {rep} {name} {n}x{t}: {1000 / orbit['average_fps']:.0f} ms/frame mean", flush=True)
    return results


def table(results):
    rows = []
    for name, configs in results.items():
        base = None
        for key, runs in configs.items():
            s = summarize(runs)
            base = base or s["frame_ms"]
            ranks, threads = (int(x) for x in key.split("x"))
            rows.append({"scene": name, "ranks": ranks, "threads_per_rank": threads, "bricks": s["bricks"],
                         "frames_kept": s["frames_kept"], "frame_ms": s["frame_ms"],
                         "ratio_to_1_rank": s["frame_ms"] / base, "shadow_ms": s["shadow_ms"],
                         "render_ms": s["render_ms"], "render_busy_mean_ms": s["render_busy_mean_ms"],
                         "render_imbalance_ms": s["render_imbalance_ms"], "composite_ms": s["composite_ms"],
                         "cpu_s_per_frame": s["cpu_s_per_frame"], "cpu_total_ms": s["cpu_total_ms"],
                         "cpu_critical_ms": s["cpu_critical_ms"], "cpu_pass1_share": s["cpu_pass1_share"],
                         "model_pipelined_over_synced": s["model_pipelined_over_synced"],
                         "model_balanced_over_synced": s["model_balanced_over_synced"],
                         "rep_frame_ms": " ".join(f"{x:.0f}" for x in s["rep_frame_ms"])})
    return rows


def chart(rows, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = sorted({r["scene"] for r in rows})
    fig, axes = plt.subplots(2, len(scenes), figsize=(5.5 * len(scenes), 8), squeeze=False)
    for col, scene in enumerate(scenes):
        rs = [r for r in rows if r["scene"] == scene]
        labels = [f"{r['ranks']} x {r['threads_per_rank']}" for r in rs]
        wall_panel(axes[0][col], rs, labels, scene)
        cpu_panel(axes[1][col], rs, labels, scene)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def wall_panel(ax, rs, labels, scene):
    parts = [("shadow_ms", "pass 1 (shadow maps)"), ("render_busy_mean_ms", "pass 2, mean rank's work"),
             ("render_imbalance_ms", "pass 2, wait for the slowest rank"), ("composite_ms", "pass 3 + gather")]
    bottom = [0.0] * len(rs)
    for key, label in parts:
        vals = [r[key] for r in rs]
        ax.bar(labels, vals, bottom=bottom, label=label, width=0.6)
        bottom = [b + v for b, v in zip(bottom, vals)]
    for i, r in enumerate(rs):
        ax.plot([i - 0.35, i + 0.35], [r["frame_ms"]] * 2, "k-")
        ax.annotate(f"{r['frame_ms']:.0f} ms, {r['ratio_to_1_rank']:.2f}x", (i, max(r["frame_ms"], bottom[i])),
                    ha="center", va="bottom", fontsize=8)
    ax.set_title(f"{scene}: wall time (medians; line: frame)", fontsize=9)
    ax.set_ylabel("ms per frame")
    ax.set_ylim(0, 1.35 * max(max(r["frame_ms"], b) for r, b in zip(rs, bottom)))
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    ax.grid(True, axis="y", alpha=0.3)


def cpu_panel(ax, rs, labels, scene):
    """The CPU work per frame (all ranks) and the slowest rank's per pass, summed over the
    passes: the frame time the work allows with every rank on a core of its own."""
    x = range(len(rs))
    ax.bar([i - 0.18 for i in x], [r["cpu_total_ms"] for r in rs], width=0.36, label="CPU, all ranks")
    # One rank's critical path is its CPU over its threads at best: the dashed line.
    ax.bar([i + 0.18 for i in x], [r["cpu_critical_ms"] if r["ranks"] > 1 else 0 for r in rs], width=0.36,
           label="critical path: slowest rank per pass (a core each)")
    one = next((r for r in rs if r["ranks"] == 1), None)
    if one:
        ax.axhline(one["cpu_total_ms"] / one["threads_per_rank"], color="k", ls="--", lw=1,
                   label="1 rank's CPU / its threads (perfect threading)")
    for i, r in enumerate(rs):
        if r["ranks"] > 1:
            ax.annotate(f"pass 1 {100 * r['cpu_pass1_share']:.0f}% of CPU\npipelined {r['model_pipelined_over_synced']:.3f}"
                        f"\nbalanced {r['model_balanced_over_synced']:.3f}", (i, r["cpu_total_ms"]),
                        ha="center", va="bottom", fontsize=7)
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels)
    ax.set_xlabel("ranks x PoCL threads per rank")
    ax.set_ylabel("CPU ms per frame (medians)")
    ax.set_title(f"{scene}: CPU work (load-independent); model: critical path x", fontsize=9)
    ax.set_ylim(0, 1.45 * max(r["cpu_total_ms"] for r in rs))
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, axis="y", alpha=0.3)


def chart_title(saved):
    load = [saved[k].split("average:")[-1].strip() for k in ("uptime_before", "uptime_after")]
    return (f"dtvr orbit, {saved['frames']} frames x {saved['reps']} reps (first frame of each left out), "
            f"{saved['cores']} cores; load {load[0]} -> {load[1]}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--cores", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--scenes", default="default,blobs")
    ap.add_argument("--orbit-args", default="")
    ap.add_argument("--dtvr", default=os.path.join(ROOT, "build", "dtvr"))
    ap.add_argument("--work", default=tempfile.gettempdir())
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "ranks"))
    ap.add_argument("--chart-only", action="store_true", help="redraw OUT.png from OUT.json")
    a = ap.parse_args()
    if a.chart_only:
        with open(a.out + ".json") as f:
            saved = json.load(f)
        chart(saved["rows"], a.out + ".png", chart_title(saved))
        return
    scenes = {}
    for name in a.scenes.split(","):
        if name == "default":
            scenes[name] = None
        elif name == "blobs":
            nrrd, path = os.path.join(a.work, "ranks_blobs.nrrd"), os.path.join(a.work, "ranks_blobs.json")
            if not os.path.exists(nrrd):
                peer_scene.write_nrrd(nrrd, peer_scene.blobs_and_noise())
            peer_scene.write_scene(path, peer_scene.scene_json(nrrd, 0.0))
            scenes[name] = path
        else:
            scenes[os.path.basename(name)] = name
    load_before = uptime()
    results = measure(a, scenes)
    load_after = uptime()
    rows = table(results)
    for r in rows:
        print(json.dumps(r), flush=True)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(a.out + ".json", "w") as f:
        json.dump({"uptime_before": load_before, "uptime_after": load_after, "frames": a.frames, "reps": a.reps,
                   "cores": a.cores, "orbit_args": a.orbit_args, "rows": rows}, f, indent=2)
    with open(a.out + ".json") as f:
        chart(rows, a.out + ".png", chart_title(json.load(f)))


if __name__ == "__main__":
    main()
