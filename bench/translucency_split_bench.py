#!/usr/bin/env python3
"""Translucency across bricks: the exact scheme (each shadow map carries the light its
brick scatters, composed in light order) against the paper's cheaper one
(--scattering-split local: each brick's scattered light alone) and against shadows
only (the same scene without light.scattering: what translucency costs), on 1-4 MPI
ranks with one brick per rank: seam error against the single-brick image, and frame
time from `dtvr orbit` (average over --frames frames of a turning volume), all in one run.

The scene is the translucent default (scenes/default_translucent.json) with the
spread of --spread (0 by default: the maps compose; above 0 the exact scheme has each
brick sweep the light from the volume's start) and early termination off (SPEC 6's
condition for the 1e-4 bound). Writes JSON (--json) and a chart (--chart: seam error
against frame time).

With --old-build DIR (a build of an older commit), every measurement runs with both
builds in turn (new, then old), so both see the same load; the table then has both
builds' times, and the chart draws only the new build's.

Usage: /usr/bin/python3 bench/translucency_split_bench.py [--build build] [--old-build DIR]
       [--frames 8] [--size 256] [--spread 0] [--rounds 1] [--ranks 1,2,3,4] [--json OUT.json]
       [--chart OUT.png]
       /usr/bin/python3 bench/translucency_split_bench.py --chart-from OUT.json --chart OUT.png
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPLITS = {1: "1,1,1", 2: "2,1,1", 3: "3,1,1", 4: "2,2,1"}
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1", "POCL_MAX_PTHREAD_COUNT": "1"}


MODES = ("exact", "local", "shadows")


def scene_file(folder, size, translucent, spread):
    with open(os.path.join(ROOT, "scenes", "default_translucent.json")) as f:
        scene = json.load(f)
    if translucent:
        scene["light"]["scattering"]["spread"] = spread
    else:
        del scene["light"]["scattering"]
    scene["quality"]["early_termination"] = False
    scene["image"]["width"] = scene["image"]["height"] = size
    path = os.path.join(folder, "scene.json" if translucent else "shadows.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def mpirun(ranks, args):
    env = dict(os.environ, **MPI_ENV)
    cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + args
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)


def compare(bench, a, b):
    out = subprocess.run([bench, "compare", a, b], check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def chart(rows, path, spread=0):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for mode, marker in (("exact", "o"), ("local", "s"), ("shadows", "^")):
        pts = [r for r in rows if r["mode"] == mode and r.get("build", "new") == "new"]
        ax.plot([r["frame_ms"] for r in pts], [max(r["seam_max"], 1e-8) for r in pts], marker=marker, linestyle="", markersize=7, label=mode)
        for r in pts:
            ax.annotate(f"{r['ranks']} rank{'s' if r['ranks'] > 1 else ''}", (r["frame_ms"], max(r["seam_max"], 1e-8)),
                        textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.axhline(1e-4, color="grey", linestyle=":", label="SPEC 6 bound (1e-4)")
    ax.set_yscale("log")
    ax.set_xlabel("frame time (ms, orbit average)")
    ax.set_ylabel("max difference from the single-brick image")
    ax.set_title(f"translucency across bricks (spread {spread:g}): exact against local", fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def measure(dtvr, bench, tmp, ranks, split, mode, scenes, singles, frames):
    translucent = mode != "shadows"
    image = os.path.join(tmp, f"{mode}_{ranks}.exr")
    common = ["--scene", scenes[translucent], "--bricks", split, "--calibrate", "off"]
    if translucent:
        common += ["--scattering-split", mode]
    mpirun(ranks, [dtvr, "render", "--out", image] + common)
    orbit = os.path.join(tmp, f"orbit_{mode}_{ranks}.json")
    mpirun(ranks, [dtvr, "orbit", "--frames", str(frames), "--json", orbit] + common)
    with open(orbit) as f:
        summary = json.load(f)
    diff = compare(bench, image, singles[translucent])
    fps = summary["average_fps"]
    print(f"{mode:7s} {ranks} ranks ({split}): {1000.0 / fps:8.1f} ms/frame, "
          f"max difference {diff['max_abs']:.2e}, RMS {diff['rms']:.2e}", file=sys.stderr)
    return {"mode": mode, "ranks": ranks, "bricks": split, "seam_max": diff["max_abs"],
            "seam_rms": diff["rms"], "frame_ms": 1000.0 / fps,
            "shadow_overhead": summary["shadow_overhead"],
            "bytes_sent_per_rank_per_frame": summary["bytes_sent_per_rank_per_frame"]}


def median_rows(rows):
    """One row per (ranks, mode, build): the median frame time of its rounds (all kept)."""
    out = {}
    for r in rows:
        key = (r["ranks"], r["mode"], r["build"])
        if key not in out:
            out[key] = dict(r, frame_ms_rounds=[])
        out[key]["frame_ms_rounds"].append(r["frame_ms"])
    for r in out.values():
        r["frame_ms"] = statistics.median(r["frame_ms_rounds"])
    return list(out.values())


def print_table(rows, build="new", splits=None):
    print(f"{build}:" if any(r.get("build") == "old" for r in rows) else "")
    print("| ranks | bricks | shadows only: ms/frame | exact: ms/frame | exact: max diff | local: ms/frame | "
          "local: max diff | exact / shadows | exact / local |")
    print("|---|---|---|---|---|---|---|---|---|")
    for ranks, split in (splits or SPLITS).items():
        e, l, s = (next(r for r in rows if r["ranks"] == ranks and r["mode"] == m and r.get("build", "new") == build)
                   for m in MODES)
        print(f"| {ranks} | {split} | {s['frame_ms']:.0f} | {e['frame_ms']:.0f} | {e['seam_max']:.1e} | "
              f"{l['frame_ms']:.0f} | {l['seam_max']:.1e} | {e['frame_ms'] / s['frame_ms']:.2f} | "
              f"{e['frame_ms'] / l['frame_ms']:.2f} |")


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--old-build", help="a build of an older commit, run in turn with --build")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=1, help="measure everything this many times; the medians count")
    ap.add_argument("--ranks", help="comma-separated rank counts (default 1,2,3,4)")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spread", type=float, default=0.0, help="light.scattering.spread of the scene")
    ap.add_argument("--json")
    ap.add_argument("--chart")
    ap.add_argument("--chart-from", help="only draw the chart of an earlier --json")
    args = ap.parse_args()
    if args.chart_from:
        with open(args.chart_from) as f:
            run = json.load(f)
        chart(run["rows"], args.chart, run.get("spread", 0))
        return
    builds = {"new": args.build}
    if args.old_build:
        builds["old"] = args.old_build
    splits = {r: SPLITS[r] for r in (map(int, args.ranks.split(",")) if args.ranks else SPLITS)}
    bench = os.path.join(args.build, "bench", "dtvr-bench")
    rows = []
    load_before = load()
    with tempfile.TemporaryDirectory() as tmp:
        scenes = {t: scene_file(tmp, args.size, t, args.spread) for t in (True, False)}
        singles = {}
        for name, build in builds.items():
            for translucent, scene in scenes.items():
                singles[name, translucent] = os.path.join(tmp, f"single_{name}_{translucent}.exr")
                subprocess.run([os.path.join(build, "dtvr"), "render", "--scene", scene, "--out",
                                singles[name, translucent]], check=True)
        for _ in range(args.rounds):
            for ranks, split in splits.items():
                for mode in MODES:
                    for name, build in builds.items():
                        one = {t: singles[name, t] for t in (True, False)}
                        row = measure(os.path.join(build, "dtvr"), bench, tmp, ranks, split, mode, scenes, one,
                                      args.frames)
                        row["build"] = name
                        rows.append(row)
    rows = median_rows(rows)
    for name in builds:
        print_table(rows, name, splits)
    print(f"load (1/5/15 min) before {load_before}, after {load()}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"what": __doc__.splitlines()[0], "frames": args.frames, "size": args.size, "spread": args.spread,
                       "load_before": load_before, "load_after": load(),
                       "command": " ".join(["bench/translucency_split_bench.py"] + sys.argv[1:]), "rows": rows}, f,
                      indent=1)
    if args.chart:
        chart(rows, args.chart, args.spread)


if __name__ == "__main__":
    main()
