#!/usr/bin/env python3
"""What "model no more than a scene needs" buys: the same frames before and after.

  before: --skip-empty off --wire dense   (every brick sweeps its whole box; shadow maps
                                           and framelet pieces travel whole)
  after:  the defaults                    (8^3-cell empty-space skipping, bricks the TF
                                           hides skipped, sparse wire format)

Both render the same image: skipping leaves out only samples of opacity 0 and the
sparse format is lossless. The script checks that (the two .exr files must be byte
for byte the same) rather than assuming it. Beside them, the wire encodings at the
default skipping: dense, sparse (= after) and sparse16, whose error against sparse is
measured with `dtvr-bench compare`. Per scene and variant, under mpirun with
--ranks ranks (one brick each, 2x2x1 for 4): median frame time of an orbit, bytes sent
per rank per frame, and, from one frame rendered with --stats, samples taken, bricks
skipped and the bytes of shadow maps and compositing. Writes bench/results/sparse.json,
sparse.csv and sparse.png.

Usage: /usr/bin/python3 bench/sparse_bench.py [--ranks 4] [--frames 6] [--size 512]
           [--scenes scenes/frog.json,scenes/bonsai.json,scenes/engine.json,scenes/tooth.json]
"""
import argparse
import csv
import filecmp
import json
import os
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VARIANTS = {"before": ["--skip-empty", "off", "--wire", "dense"], "after": [],
            # The encodings compared at the same (default) skipping:
            "dense": ["--wire", "dense"], "sparse16": ["--wire", "sparse16"]}


def mpirun(ranks, args, dtvr):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    # Ranks share the cores: one PoCL thread a rank (../shared/POCL.md).
    env["POCL_MAX_PTHREAD_COUNT"] = str(max(1, (os.cpu_count() or 2) // ranks))
    cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "-x", "POCL_MAX_PTHREAD_COUNT", dtvr] + args
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)


def compare(a_exr, b_exr, bench):
    out = subprocess.run([bench, "compare", a_exr, b_exr], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def measure(scene, variant, a, tmp):
    bricks = {1: "1,1,1", 2: "2,1,1", 3: "3,1,1", 4: "2,2,1", 8: "2,2,2"}.get(a.ranks, f"{a.ranks},1,1")
    # --calibrate off: one brick a rank in every run (a noisy speed measurement could give
    # one rank two bricks and change the bytes per rank between variants).
    common = ["--scene", scene, "--size", f"{a.size}x{a.size}", "--bricks", bricks, "--calibrate", "off"] + VARIANTS[variant]
    orbit = os.path.join(tmp, f"{variant}_orbit.json")
    mpirun(a.ranks, ["orbit", "--frames", str(a.frames), "--json", orbit] + common, a.dtvr)
    image = os.path.join(tmp, f"{variant}.exr")
    stats = os.path.join(tmp, f"{variant}_stats.json")
    mpirun(a.ranks, ["render", "--out", image, "--stats", stats] + common, a.dtvr)
    with open(orbit) as f:
        o = json.load(f)
    with open(stats) as f:
        s = json.load(f)
    per_rank = s["bytes_sent_per_rank"]
    return {
        "scene": os.path.basename(scene), "variant": variant, "ranks": a.ranks, "bricks": bricks,
        "size": a.size, "frames": a.frames,
        "frame_ms_median": 1000.0 / o["average_fps"] if o["average_fps"] else None,
        "bytes_sent_per_rank_per_frame": o["bytes_sent_per_rank_per_frame"],
        "samples": s["samples_all_ranks"], "bricks_skipped": s["bricks_skipped"],
        "shadow_bytes_max_rank": max(r["shadow_bytes_sent"] for r in per_rank),
        "bytes_max_rank": max(r["bytes_sent"] for r in per_rank),
        "image": image,
    }


def chart(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = sorted({r["scene"] for r in rows}, key=[r["scene"] for r in rows].index)
    rows = [r for r in rows if r["variant"] in ("before", "after")]
    get = lambda s, v, k: next(r[k] for r in rows if r["scene"] == s and r["variant"] == v)
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for ax, key, label in zip(axes, ["frame_ms_median", "samples", "bytes_sent_per_rank_per_frame"],
                              ["frame time (ms, median of the orbit)", "samples per frame",
                               "bytes sent per rank per frame"]):
        x = range(len(scenes))
        for i, v in enumerate(["before", "after"]):
            ax.bar([p + 0.4 * i for p in x], [get(s, v, key) for s in scenes], 0.4, label=v)
        ax.set_xticks([p + 0.2 for p in x])
        ax.set_xticklabels(scenes, fontsize=8)
        ax.set_title(label, fontsize=9)
        ax.set_yscale("log" if key != "frame_ms_median" else "linear")
    axes[0].legend()
    fig.suptitle("before: no skipping, dense wire; after: defaults (same images)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", type=int, default=4)
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--scenes", default="scenes/frog.json,scenes/bonsai.json,scenes/engine.json,scenes/tooth.json")
    ap.add_argument("--dtvr", default=os.path.join(ROOT, "build", "dtvr"))
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "bench", "dtvr-bench"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    a = ap.parse_args()
    rows = []
    for scene in a.scenes.split(","):
        path = scene if os.path.isabs(scene) else os.path.join(ROOT, scene)
        with tempfile.TemporaryDirectory() as tmp:
            pair = [measure(path, v, a, tmp) for v in ("before", "after")]
            same = filecmp.cmp(pair[0]["image"], pair[1]["image"], shallow=False)
            wires = [measure(path, v, a, tmp) for v in ("dense", "sparse16")]
            wires[0]["error_against_after"] = compare(wires[0]["image"], pair[1]["image"], a.bench)
            wires[1]["error_against_after"] = compare(wires[1]["image"], pair[1]["image"], a.bench)
        for r in pair + wires:
            r["same_image_as_before"] = same
            del r["image"]
            rows.append(r)
        for w in wires:
            e = w["error_against_after"]
            print(f"  wire {w['variant']}: bytes/rank/frame {w['bytes_sent_per_rank_per_frame'] / 1e6:.2f} MB, "
                  f"frame {w['frame_ms_median']:.0f} ms, against sparse: rms {e['rms']:.2g} max {e['max_abs']:.2g}")
        b, f = pair
        print(f"{b['scene']}: frame {b['frame_ms_median']:.0f} -> {f['frame_ms_median']:.0f} ms, "
              f"samples {b['samples'] / 1e6:.1f} -> {f['samples'] / 1e6:.1f} M, bytes/rank/frame "
              f"{b['bytes_sent_per_rank_per_frame'] / 1e6:.2f} -> {f['bytes_sent_per_rank_per_frame'] / 1e6:.2f} MB, "
              f"bricks skipped {f['bricks_skipped']}, same image: {same}")
        if not same:
            raise SystemExit(f"{b['scene']}: the images differ; skipping or the sparse wire is not exact")
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "sparse.json"), "w") as f:
        json.dump(rows, f, indent=2)
    with open(os.path.join(a.out, "sparse.csv"), "w", newline="") as f:
        keys = list(dict.fromkeys(k for r in rows for k in r))
        w = csv.DictWriter(f, fieldnames=keys, restval="")
        w.writeheader()
        w.writerows(rows)
    chart(rows, os.path.join(a.out, "sparse.png"))


if __name__ == "__main__":
    main()
