#!/usr/bin/env python3
"""One read per brick at set-up (issue #13): the set-up and first frame of a generated
1 GiB uint8 volume (8 bricks, 512², the scene of bench/scale_bench.py) on one rank,
with two dtvr binaries run alternately --reps times (--before, --after; the committed
results: 5796c7e, each local brick read for its value range, again for its skip grid,
again for its upload, against one read held for all three, which docs/data.md says
why was then given up). Records `dtvr orbit --frames 1`'s load, set-up and first-frame
times, their medians and the after/before ratio, and checks that both render the same
first frame (dtvr-bench compare).

    python3 bench/setup_bench.py --before /tmp/dtvr_base --after build/dtvr \\
        --json bench/results/setup.json --chart bench/results/setup.png

The volume is deleted at the end unless --keep.
"""
import argparse
import json
import os
import statistics
import subprocess
import time

import scale_bench


def orbit(binary, scene, work, tag, rep):
    out = os.path.join(work, f"setup_{tag}_{rep}.json")
    env = dict(os.environ, POCL_MAX_PTHREAD_COUNT="2")
    t0 = time.time()
    subprocess.run([binary, "orbit", "--scene", scene, "--frames", "1", "--json", out], check=True, env=env,
                   stdout=subprocess.DEVNULL)
    wall = time.time() - t0
    with open(out) as f:
        s = json.load(f)
    return {"load_ms": s["load_ms"], "setup_ms": s["setup_ms"], "first_frame_ms": s["first_frame_ms"],
            "setup_and_first_ms": s["setup_ms"] + s["first_frame_ms"], "wall_s": wall}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--before", required=True)
    p.add_argument("--after", required=True)
    p.add_argument("--build", default="build", help="for dtvr-make-volume and dtvr-bench")
    p.add_argument("--work", default="/tmp/dtvr_setup")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--json", default="bench/results/setup.json")
    p.add_argument("--chart", default="bench/results/setup.png")
    p.add_argument("--keep", action="store_true")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    path, dims = scale_bench.make_volume(a.build, a.work, "1GiB")
    scene = scale_bench.write_scene(a.work, "1GiB", path, dims, 512, [2, 2, 2])
    uptime = [subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()]
    runs = {"before": [], "after": []}
    try:
        for rep in range(a.reps):
            for tag in ("before", "after"):
                r = orbit(getattr(a, tag), scene, a.work, tag, rep)
                print(tag, json.dumps(r), flush=True)
                runs[tag].append(r)
        images = {}
        for tag in ("before", "after"):
            images[tag] = os.path.join(a.work, f"setup_{tag}.exr")
            subprocess.run([getattr(a, tag), "render", "--scene", scene, "--out", images[tag]], check=True,
                           stdout=subprocess.DEVNULL)
        same = subprocess.run(["cmp", images["before"], images["after"]]).returncode == 0
    finally:
        if not a.keep:
            os.remove(path)
    uptime.append(subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    keys = ("load_ms", "setup_ms", "first_frame_ms", "setup_and_first_ms")
    medians = {tag: {k: statistics.median(r[k] for r in runs[tag]) for k in keys} for tag in runs}
    result = {"volume": list(dims), "bricks": [2, 2, 2], "size": 512, "ranks": 1, "reps": a.reps,
              "uptime": uptime, "runs": runs, "medians": medians,
              "after_over_before": {k: medians["after"][k] / medians["before"][k] for k in keys},
              "first_frame_images_identical": same}
    print(json.dumps(result["after_over_before"]), "images identical:", same)
    with open(a.json, "w") as f:
        json.dump(result, f, indent=1)
    chart(result, a.chart)
    assert same, "the two binaries rendered different first frames"


def chart(result, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    parts = (("load_ms", "load"), ("setup_ms", "set-up"), ("first_frame_ms", "first frame"))
    for i, tag in enumerate(("before", "after")):
        bottom = 0.0
        for k, (key, label) in enumerate(parts):
            v = result["medians"][tag][key] / 1000
            ax.bar(i, v, 0.5, bottom=bottom, color=f"C{k}", label=label if i == 0 else None)
            bottom += v
        ax.text(i, bottom, f"{bottom:.1f} s", ha="center", va="bottom")
    ax.set_xticks([0, 1], ["before: 3 reads a brick", "after: 1 read a brick"])
    ax.set_ylabel("seconds (median of %d)" % result["reps"])
    ax.set_title("1 GiB uint8, 8 bricks, 512², one rank (PoCL, 2-core VM)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
