#!/usr/bin/env python3
"""The paper's Tables 1-4 on this machine: `dtvr orbit` under mpirun for 1..N ranks.

For each scene and rank count, renders --frames frames while the volume turns about
two axes and records average fps, average shadow-pass fps, shadow overhead (shadow-pass
time over frame time, the paper's definition) and bytes sent per rank per frame. Writes
bench/results/orbit.csv, orbit.json and orbit.png (fps and shadow overhead against
ranks). Every rank count runs in the same session, so the ratios between them are
comparable even on a shared, noisy machine; absolute numbers are not.

Usage: /usr/bin/python3 bench/orbit_bench.py [--frames 12] [--ranks 1,2,3,4]
           [--scenes scenes/frog.json,scenes/engine.json] [--size 512]
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(scene, ranks, frames, size, bricks, dtvr):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    # Ranks share 2 cores: one PoCL thread a rank, as ../shared/POCL.md recommends.
    env["POCL_MAX_PTHREAD_COUNT"] = str(max(1, (os.cpu_count() or 2) // ranks))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "orbit.json")
        cmd = ["mpirun", "-np", str(ranks), "--oversubscribe", "-x", "POCL_MAX_PTHREAD_COUNT",
               dtvr, "orbit", "--scene", scene, "--frames", str(frames), "--size", f"{size}x{size}",
               "--bricks", bricks, "--json", out]
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        with open(out) as f:
            return json.load(f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=12)
    ap.add_argument("--ranks", default="1,2,3,4")
    ap.add_argument("--scenes", default="scenes/frog.json,scenes/engine.json")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--dtvr", default=os.path.join(ROOT, "build", "dtvr"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    for scene in a.scenes.split(","):
        path = scene if os.path.isabs(scene) else os.path.join(ROOT, scene)
        for n in [int(x) for x in a.ranks.split(",")]:
            # One brick per rank, split along the longest axes first (the paper's layout).
            bricks = {1: "1,1,1", 2: "2,1,1", 3: "3,1,1", 4: "2,2,1"}.get(n, f"{n},1,1")
            r = run(path, n, a.frames, a.size, bricks, a.dtvr)
            row = {"scene": os.path.basename(scene), "ranks": n, "bricks": bricks,
                   "frames": a.frames, "size": a.size, "average_fps": r["average_fps"],
                   "average_shadow_fps": r["average_shadow_fps"] if r["average_shadow_fps"] else "",
                   "shadow_overhead": r["shadow_overhead"],
                   "bytes_sent_per_rank_per_frame": r["bytes_sent_per_rank_per_frame"]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    with open(os.path.join(a.out, "orbit.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "orbit.json"), "w") as f:
        json.dump({"machine": {"nproc": os.cpu_count(), "uname": " ".join(os.uname())}, "rows": rows}, f,
                  indent=2)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no chart (apt-get install python3-matplotlib)", file=sys.stderr)
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for scene in sorted({r["scene"] for r in rows}):
        rs = [r for r in rows if r["scene"] == scene]
        ax1.plot([r["ranks"] for r in rs], [r["average_fps"] for r in rs], "o-", label=scene)
        ax2.plot([r["ranks"] for r in rs], [100 * r["shadow_overhead"] for r in rs], "o-", label=scene)
    ax1.set_xlabel("MPI ranks (one brick each)")
    ax1.set_ylabel("average fps")
    ax2.set_xlabel("MPI ranks (one brick each)")
    ax2.set_ylabel("shadow overhead (%)")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle(f"dtvr orbit, {a.size}x{a.size}, {a.frames} frames, PoCL CPU ranks on {os.cpu_count()} cores")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "orbit.png"), dpi=100)


if __name__ == "__main__":
    main()
