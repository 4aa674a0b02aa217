#!/usr/bin/env python3
"""What translucency (SPEC 2b, light.scattering) costs per frame: each scene with its
scattering block against the same scene without it (shadows only), timed in one
`dtvr-bench render` run (warm-up, then medians of --frames frames, the two variants
interleaved by scene order), plus one `dtvr render --stats` of each for the device time
per kernel (light slices, spread steps, eye slices).

Usage: bench/translucency_bench.py [--build build] [--frames 5] [--json OUT] SCENE.json ...
(default scenes: scenes/default_translucent.json scenes/headsq_translucent.json)
"""
import argparse
import json
import os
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
    if "file" in vol and not os.path.isabs(vol["file"]):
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--json")
    ap.add_argument("scenes", nargs="*", default=[os.path.join(ROOT, "scenes", "default_translucent.json"),
                                                  os.path.join(ROOT, "scenes", "headsq_translucent.json")])
    args = ap.parse_args()
    dtvr = os.path.join(args.build, "dtvr")
    bench = os.path.join(args.build, "bench", "dtvr-bench")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        pairs = [(s, shadows_only(s, tmp)) for s in args.scenes]
        timed = os.path.join(tmp, "timed.json")
        cmd = [bench, "render", "--frames", str(args.frames), "--json", timed]
        for on, off in pairs:
            cmd += ["--scene", off, "--scene", on]
        subprocess.run(cmd, check=True, stdout=sys.stderr)
        with open(timed) as f:
            results = json.load(f)
        by_path = {r["scene_path"]: r for r in results["results"]}
        for on, off in pairs:
            row = {"scene": os.path.relpath(on, ROOT)}
            for label, path in (("shadows", off), ("translucent", on)):
                r = by_path[path]
                row[label + "_ms"] = r["frame_ms_median"]
                row[label + "_slices"] = r["slices"]
                passes = stats_of(dtvr, path, tmp)["render_pass"]
                row[label + "_device_ms"] = {k[len("device_ms_"):]: v for k, v in passes.items()
                                             if k.startswith("device_ms_")}
            row["ratio"] = row["translucent_ms"] / row["shadows_ms"]
            rows.append(row)
        machine = results["machine"]
    print("| scene | shadows only | translucent | ratio | slices | device ms: light / spread / eye (translucent) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        d = r["translucent_device_ms"]
        print(f"| {r['scene']} | {r['shadows_ms']:.0f} ms | {r['translucent_ms']:.0f} ms | {r['ratio']:.2f} | "
              f"{r['shadows_slices']} / {r['translucent_slices']} | {d.get('light', 0):.0f} / {d.get('spread', 0):.0f} / "
              f"{d.get('eye', 0):.0f} |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"what": __doc__.splitlines()[0], "machine": machine, "frames": args.frames,
                       "command": " ".join(["bench/translucency_bench.py"] + sys.argv[1:]), "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
