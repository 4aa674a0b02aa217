#!/usr/bin/env python3
"""What translucency (SPEC 2b, light.scattering) costs per frame: each scene with its
scattering block against the same scene without it (shadows only), timed in one
`dtvr-bench render` run (warm-up, then medians of --frames frames, the two variants
interleaved by scene order), plus one `dtvr render --stats` of each for the device time
per kernel (light slices, spread steps, eye slices).

With --old-build DIR (a build of an older commit, its kernels embedded), the two builds
run in turn, --rounds times, so both see the same load on a shared machine: each row then
gives both builds' medians (over every timed frame of every round), the medians of the
rounds' translucent / shadows ratios, and of the rounds' new / old ratios. The load
(`uptime`) is recorded before and after.

Usage: bench/translucency_bench.py [--build build] [--old-build DIR] [--rounds 1] [--frames 5]
           [--json OUT] SCENE.json ...
(default scenes: scenes/default_translucent.json scenes/headsq_translucent.json)
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def shadows_only(scene_path, folder):
    """The scene without light.scattering, written to `folder` (volume path made absolute)."""
    with open(scene_path) as f:
        scene = json.load(f)
    scene["light"].pop("scattering", None)
    vol = scene["volume"]
    if "file" in vol and not os.path.isabs(vol["file"]) and not vol["file"].startswith("$"):  # $DTVR_DATA stays
        vol["file"] = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(scene_path)), vol["file"]))
    out = os.path.join(folder, os.path.basename(scene_path).replace(".json", "_shadows.json"))
    with open(out, "w") as f:
        json.dump(scene, f, indent=2)
    return out


def stats_of(dtvr, scene, folder):
    out = os.path.join(folder, "stats.json")
    subprocess.run([dtvr, "render", "--scene", scene, "--out", os.path.join(folder, "img.exr"), "--stats", out],
                   check=True)
    with open(out) as f:
        return json.load(f)


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def timed_round(build, pairs, frames, tmp):
    """One dtvr-bench render run of every scene pair: {scene path: frame times}, machine, and
    one --stats render per scene: {scene path: {kernel: device ms}}."""
    timed = os.path.join(tmp, "timed.json")
    cmd = [os.path.join(build, "bench", "dtvr-bench"), "render", "--frames", str(frames), "--json", timed]
    for on, off in pairs:
        cmd += ["--scene", off, "--scene", on]
    subprocess.run(cmd, check=True, stdout=sys.stderr)
    with open(timed) as f:
        results = json.load(f)
    frames_of = {r["scene_path"]: r["frame_ms_all"] for r in results["results"]}
    slices = {r["scene_path"]: r["slices"] for r in results["results"]}
    device = {}
    for pair in pairs:
        for path in pair:
            passes = stats_of(os.path.join(build, "dtvr"), path, tmp)["render_pass"]
            device[path] = {k[len("device_ms_"):]: v for k, v in passes.items() if k.startswith("device_ms_")}
    return frames_of, slices, device, results["machine"]


def summarize(pairs, runs):
    """Rows of one build's rounds: medians over all frames, per-round ratios' median."""
    rows = []
    for on, off in pairs:
        row = {"scene": os.path.relpath(on, ROOT)}
        for label, path in (("shadows", off), ("translucent", on)):
            row[label + "_ms"] = statistics.median([t for r in runs for t in r[0][path]])
            row[label + "_slices"] = runs[0][1][path]
            row[label + "_device_ms"] = {k: statistics.median([r[2][path][k] for r in runs]) for k in runs[0][2][path]}
        row["ratio"] = statistics.median([statistics.median(r[0][on]) / statistics.median(r[0][off]) for r in runs])
        rows.append(row)
    return rows


def print_rows(rows, title):
    print(title)
    print("| scene | shadows only | translucent | ratio | slices | device ms: light / spread / eye (translucent) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        d = r["translucent_device_ms"]
        print(f"| {r['scene']} | {r['shadows_ms']:.0f} ms | {r['translucent_ms']:.0f} ms | {r['ratio']:.2f} | "
              f"{r['shadows_slices']} / {r['translucent_slices']} | {d.get('light', 0):.0f} / {d.get('spread', 0):.0f} / "
              f"{d.get('eye', 0):.0f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--old-build", help="a build of an older commit, run in turn with --build")
    ap.add_argument("--rounds", type=int, default=1)
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--json")
    ap.add_argument("scenes", nargs="*", default=[os.path.join(ROOT, "scenes", "default_translucent.json"),
                                                  os.path.join(ROOT, "scenes", "headsq_translucent.json")])
    args = ap.parse_args()
    builds = {"new": args.build}
    if args.old_build:
        builds["old"] = args.old_build
    runs = {name: [] for name in builds}
    load_before = load()
    with tempfile.TemporaryDirectory() as tmp:
        pairs = [(s, shadows_only(s, tmp)) for s in args.scenes]
        for _ in range(args.rounds):
            for name, build in builds.items():
                runs[name].append(timed_round(build, pairs, args.frames, tmp))
    out = {"what": __doc__.splitlines()[0], "machine": runs["new"][0][3], "frames": args.frames,
           "rounds": args.rounds, "load_before": load_before, "load_after": load(),
           "command": " ".join(["bench/translucency_bench.py"] + sys.argv[1:])}
    out["rows"] = summarize(pairs, runs["new"])
    print_rows(out["rows"], "new (--build)" if args.old_build else "")
    if args.old_build:
        out["old_rows"] = summarize(pairs, runs["old"])
        print_rows(out["old_rows"], "old (--old-build)")
        for row, (on, off) in zip(out["rows"], pairs):
            for label, path in (("shadows", off), ("translucent", on)):
                row[label + "_new_over_old"] = statistics.median(
                    [statistics.median(n[0][path]) / statistics.median(o[0][path]) for n, o in zip(runs["new"], runs["old"])])
            print(f"{row['scene']}: new / old, shadows only {row['shadows_new_over_old']:.2f}, "
                  f"translucent {row['translucent_new_over_old']:.2f}")
    print(f"load (1/5/15 min) before {out['load_before']}, after {out['load_after']}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
