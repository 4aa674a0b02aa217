#!/usr/bin/env python3
"""Runs dtvr-composite-bench under mpirun for every rank count and image size, and
optionally a second build of it (--before, e.g. one built from main) in the same
session, case by case in turn so that both see the same machine; writes
bench/results/composite.json and .csv and the chart (composite_chart.py).

  /usr/bin/python3 bench/composite_bench.py [--ranks 2,3,4] [--sizes 512,1024] [--reps 30]
      [--bench build/bench/dtvr-composite-bench] [--before PATH] [--out bench/results/composite]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def uptime():
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


def run_case(binary, label, np_, size, reps, extra):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               POCL_MAX_PTHREAD_COUNT="1")
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        path = tmp.name
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(np_), binary, "--size", str(size),
           "--reps", str(reps), "--label", label, "--json", path] + extra
    load_before = uptime()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=1800)
    sys.stdout.write(proc.stdout)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr)
        raise SystemExit(f"{' '.join(cmd)}: exit {proc.returncode}")
    with open(path) as f:
        result = json.load(f)
    os.unlink(path)
    result["load_before"], result["load_after"] = load_before, uptime()
    return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", default="2,3,4")
    ap.add_argument("--sizes", default="512,1024")
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--bench", default="build/bench/dtvr-composite-bench")
    ap.add_argument("--before", help="another build of the bench, run beside it as label 'before'")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "composite"))
    a = ap.parse_args()
    runs = []
    for size in [int(s) for s in a.sizes.split(",")]:
        for np_ in [int(n) for n in a.ranks.split(",")]:
            if a.before:
                runs.append(run_case(a.before, "before", np_, size, a.reps, ["--only", "dtvr/"]))
            runs.append(run_case(a.bench, "after", np_, size, a.reps, []))
    with open(a.out + ".json", "w") as f:
        json.dump({"nproc": os.cpu_count(), "runs": runs}, f, indent=1)
    with open(a.out + ".csv", "w") as f:
        f.write("label,ranks,size,method,median_ms,p25_ms,p75_ms,min_ms,max_abs,load1\n")
        for r in runs:
            for row in r["rows"]:
                f.write(f"{r['label']},{r['ranks']},{r['width']},{row['method']},{row['median_ms']:.4f},"
                        f"{row['p25_ms']:.4f},{row['p75_ms']:.4f},{row['min_ms']:.4f},{row['max_abs']:.3g},"
                        f"{r['load_before'][0]}\n")
    subprocess.run([sys.executable, os.path.join(HERE, "composite_chart.py"), a.out + ".json", a.out + ".png"],
                   check=True)


if __name__ == "__main__":
    main()
