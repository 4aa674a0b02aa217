#!/usr/bin/env python3
"""MPI-IO subarray file views against pread (issue #13): each rank reads the boxes of
its bricks (one ghost voxel on each side) of a generated 1 GiB uint8 volume, by pread of
row runs (what dtvr does, RawFileSource), by MPI-IO with a subarray view per box read
independently (MPI_File_read), and collectively (MPI_File_read_all), on 1, 2 and 4
ranks. Each configuration runs --reps times cold (the page cache dropped before the run,
`echo 3 > /proc/sys/vm/drop_caches`, where allowed) and warm (right after a cold run).

    python3 bench/mpiio_bench.py --build build --work /tmp/dtvr_mpiio \\
        --json bench/results/mpiio.json --chart bench/results/mpiio.png

The volume is deleted at the end unless --keep (or given by --volume).
"""
import argparse
import json
import os
import statistics
import subprocess

DIMS = (1024, 1024, 1024)
MODES = ("pread", "independent", "collective")


def drop_caches():
    try:
        with open("/proc/sys/vm/drop_caches", "w") as f:
            f.write("3\n")
        return True
    except OSError:
        return False


def run(build, path, ranks, bricks, mode):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), os.path.join(build, "bench", "dtvr-mpiio-bench"), path,
           *map(str, DIMS), "--bricks", *map(str, bricks), "--mode", mode]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out.strip().splitlines()[-1])


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build")
    p.add_argument("--work", default="/tmp/dtvr_mpiio")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--ranks", default="1,2,4")
    p.add_argument("--bricks", default="2,2,2;4,4,4")
    p.add_argument("--json", default="bench/results/mpiio.json")
    p.add_argument("--chart", default="bench/results/mpiio.png")
    p.add_argument("--keep", action="store_true")
    p.add_argument("--volume", help="a 1024^3 uint8 NRRD already made (kept)")
    p.add_argument("--modes", default=",".join(MODES))
    p.add_argument("--tag", default="", help="appended to the modes' names in the results")
    p.add_argument("--merge", action="store_true", help="add the rows to those already in --json")
    return p.parse_args()


def measure(a, path, ranks, bricks, mode):
    """One row: cold (page cache dropped) and warm reads, a.reps times each."""
    cold, warm, sums = [], [], set()
    for _ in range(a.reps):
        drop_caches()
        c = run(a.build, path, ranks, bricks, mode)
        w = run(a.build, path, ranks, bricks, mode)
        cold.append(c["seconds"])
        warm.append(w["seconds"])
        sums |= {c["checksum"], w["checksum"]}
    return {"bricks": list(bricks), "ranks": ranks, "mode": mode + a.tag, "bytes": c["bytes"],
            "cold_s": cold, "warm_s": warm, "cold_median_s": statistics.median(cold),
            "warm_median_s": statistics.median(warm), "checksums": sorted(sums)}


def measure_all(a, path):
    rows = []
    for bricks in [tuple(int(x) for x in b.split(",")) for b in a.bricks.split(";")]:
        for ranks in [int(r) for r in a.ranks.split(",")]:
            for mode in a.modes.split(","):
                row = measure(a, path, ranks, bricks, mode)
                print(json.dumps(row), flush=True)
                rows.append(row)
    return rows


def check_same_bytes(rows):
    for key in {(tuple(r["bricks"]), r["ranks"]) for r in rows}:
        sums = {s for r in rows if (tuple(r["bricks"]), r["ranks"]) == key for s in r["checksums"]}
        assert len(sums) == 1, f"the three ways read different bytes for {key}: {sums}"


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main():
    a = parse_args()
    os.makedirs(a.work, exist_ok=True)
    path = a.volume or os.path.join(a.work, "mpiio_1GiB.nrrd")
    a.keep = a.keep or bool(a.volume)
    if not os.path.exists(path):
        subprocess.run([os.path.join(a.build, "bench", "dtvr-make-volume"), "--dims", *map(str, DIMS), "--out", path],
                       check=True)
    before, can_drop = uptime(), drop_caches()
    try:
        rows = measure_all(a, path)
    finally:
        if not a.keep:
            os.remove(path)
    earlier = {}
    if a.merge:
        with open(a.json) as f:
            earlier = json.load(f)
        rows = earlier["rows"] + rows
    check_same_bytes(rows)
    result = {"volume": list(DIMS), "type": "uint8", "reps": a.reps, "page_cache_dropped": can_drop,
              "uptime_before": before, "uptime_after": uptime(), "rows": rows}
    if earlier:
        result["earlier_runs"] = [{k: v for k, v in earlier.items() if k != "rows"}] + earlier.get("earlier_runs", [])
    with open(a.json, "w") as f:
        json.dump(result, f, indent=1)
    chart(result, a.chart)


def chart(result, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    splits = sorted({tuple(r["bricks"]) for r in result["rows"]})
    fig, axes = plt.subplots(len(splits), 2, figsize=(11, 3.6 * len(splits)), squeeze=False)
    for i, split in enumerate(splits):
        rows = [r for r in result["rows"] if tuple(r["bricks"]) == split]
        ranks = sorted({r["ranks"] for r in rows})
        for j, kind in enumerate(("cold", "warm")):
            ax = axes[i][j]
            modes = list(dict.fromkeys(r["mode"] for r in rows))
            width = 0.8 / len(modes)
            for k, mode in enumerate(modes):
                ys = [next((r[f"{kind}_median_s"] for r in rows if r["ranks"] == n and r["mode"] == mode), 0) for n in ranks]
                ax.bar([x + (k - (len(modes) - 1) / 2) * width for x in range(len(ranks))], ys, width, label=mode)
            ax.set_xticks(range(len(ranks)), [f"{n} rank{'s' if n > 1 else ''}" for n in ranks])
            ax.set_ylabel("seconds (slowest rank, median)")
            ax.set_title(f"{kind} page cache, bricks {'x'.join(map(str, split))}")
            ax.legend(fontsize=8)
    fig.suptitle(f"Reading each rank's brick boxes of a 1 GiB uint8 volume ({result['reps']} runs each)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
