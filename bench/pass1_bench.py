#!/usr/bin/env python3
"""Pass 1 (the shadow maps) before and after one sweep per brick for all its receivers.

Runs `dtvr orbit` of the default scene split --bricks 2,2,1 on 1, 2 and 4 MPI ranks with
two binaries, a baseline (one sweep per receiver) and the build (one sweep per brick),
interleaved rep by rep so that both see the same load, and records the medians of
per-frame wall_ms of each pass (shadow_ms, render_ms, composite_ms, frame_ms; the
first frame, which builds kernels, left out) and each run's CPU seconds, and one frame's
pass-1 work (launches, work-items, samples) in one process. The ranks share the machine's cores:
POCL_MAX_PTHREAD_COUNT = max(1, cores / ranks). Writes bench/results/pass1_sweeps.json
and pass1_sweeps.png (the shadow pass and the frame, before and after).

Usage: /usr/bin/python3 bench/pass1_bench.py --base /tmp/dtvr_base [--dtvr build/dtvr]
           [--ranks 1,2,4] [--bricks 2,2,1] [--frames 6] [--reps 2]
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PASSES = ("shadow_ms", "render_ms", "composite_ms", "frame_ms")


def environment(ranks):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    env["POCL_MAX_PTHREAD_COUNT"] = str(max(1, (os.cpu_count() or 2) // ranks))
    return env


def orbit(dtvr, ranks, bricks, frames):
    """Per-frame wall times of one `dtvr orbit` run (frame 0 left out), and the CPU
    seconds (user + system) of all its processes: on a loaded machine the CPU time says
    more than the wall time about the work done."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "orbit.json")
        cmd = [dtvr, "orbit", "--frames", str(frames), "--bricks", bricks, "--json", out]
        if ranks > 1:
            cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "-x", "POCL_MAX_PTHREAD_COUNT"] + cmd
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, check=True, env=environment(ranks), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        with open(out) as f:
            return json.load(f)["per_frame"][1:], cpu_s


def pass1_work(dtvr, bricks):
    """One frame's pass-1 work in one process (deterministic): slice launches, light
    work-items and light samples."""
    with tempfile.TemporaryDirectory() as tmp:
        stats = os.path.join(tmp, "s.json")
        subprocess.run([dtvr, "render", "--bricks", bricks, "--size", "256x256",
                        "--out", os.path.join(tmp, "x.exr"), "--stats", stats],
                       check=True, env=environment(1), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(stats) as f:
            p = json.load(f)["shadow_pass"]
        return {k: p.get(k) for k in ("slices", "sweeps", "light_launches", "light_work_items", "light_samples")}


def load():
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


def measure(a):
    binaries = {"before": a.base, "after": a.dtvr}
    cases = []
    for ranks in [int(x) for x in a.ranks.split(",")]:
        frames = {k: [] for k in binaries}
        cpu = {k: [] for k in binaries}
        for rep in range(a.reps):
            # Alternate which binary goes first, so that a drifting load favours neither.
            for name in (list(binaries) if rep % 2 == 0 else list(reversed(list(binaries)))):
                f, c = orbit(binaries[name], ranks, a.bricks, a.frames)
                frames[name] += f
                cpu[name].append(c)
        case = {"ranks": ranks, "bricks": a.bricks,
                "pocl_threads_per_rank": max(1, (os.cpu_count() or 2) // ranks)}
        for name in binaries:
            case[name] = {p: statistics.median(f[p] for f in frames[name]) for p in PASSES}
            case[name]["frames_measured"] = len(frames[name])
            case[name]["cpu_s_per_run_median"] = statistics.median(cpu[name])
        case["shadow_ratio_after_over_before"] = case["after"]["shadow_ms"] / case["before"]["shadow_ms"]
        case["frame_ratio_after_over_before"] = case["after"]["frame_ms"] / case["before"]["frame_ms"]
        case["cpu_ratio_after_over_before"] = (case["after"]["cpu_s_per_run_median"] /
                                               case["before"]["cpu_s_per_run_median"])
        cases.append(case)
        print(json.dumps(case))
    return cases


def chart(cases, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    labels = [f"{c['ranks']} rank{'s' if c['ranks'] > 1 else ''}" for c in cases]
    x = range(len(cases))
    w = 0.2
    for i, (name, p, colour) in enumerate([("before", "shadow_ms", "#d62728"), ("after", "shadow_ms", "#2ca02c"),
                                           ("before", "frame_ms", "#ff9896"), ("after", "frame_ms", "#98df8a")]):
        ax.bar([xi + (i - 1.5) * w for xi in x], [c[name][p] for c in cases], w,
               label=f"{p.replace('_ms', '')} pass, {name}" if p == "shadow_ms" else f"frame, {name}", color=colour)
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels)
    ax.set_ylabel("ms per frame (median)")
    ax.set_title(f"Pass 1: a sweep per receiver (before), per brick (after); bricks {cases[0]['bricks']}",
                 fontsize=10)
    ax.set_ylim(0, 1.3 * max(c[n]["frame_ms"] for c in cases for n in ("before", "after")))
    ax.legend(fontsize=8, loc="upper center", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", required=True, help="the baseline dtvr binary")
    ap.add_argument("--dtvr", default=os.path.join(ROOT, "build", "dtvr"))
    ap.add_argument("--ranks", default="1,2,4")
    ap.add_argument("--bricks", default="2,2,1")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    load_before = load()
    work = {"before": pass1_work(a.base, a.bricks), "after": pass1_work(a.dtvr, a.bricks)}
    print(json.dumps(work))
    cases = measure(a)
    result = {"scene": "(default scene)", "frames_per_run": a.frames, "reps": a.reps,
              "loadavg_before": load_before, "loadavg_after": load(), "cpus": os.cpu_count(),
              "pass1_work_one_frame_256x256": work, "cases": cases}
    with open(os.path.join(a.out, "pass1_sweeps.json"), "w") as f:
        json.dump(result, f, indent=1)
    chart(cases, os.path.join(a.out, "pass1_sweeps.png"))


if __name__ == "__main__":
    main()
