#!/usr/bin/env python3
"""CPU time per sample of the slice kernels, a measure that a loaded machine distorts far
less than wall time: dtvr-micro runs under `perf record` (the cpu-clock event samples only
while a thread is on a core, so time spent waiting for one is not counted), and the
samples that fall in each kernel's PoCL binary (eye_slice.so, light_slice.so, with the
builtins they call) are divided by the launches and the samples each launch takes. One
run per kernel folder (DTVR_KERNEL_DIR), alternating, --rounds times; the report gives
per folder and kernel the median CPU ns per sample and, for two folders, the median of
the rounds' new/old ratios. Needs `perf` (no hardware counters: cpu-clock works in a VM).

With --run the case is dtvr-micro's slice_run rows instead (16 consecutive planes, eye then
light, as a frame runs them; post-classified and pre-integrated): CPU ns per eye-plus-light
sample over both kernels' binaries (the run's untimed first plane and the sample-counting
sweep are counted as planes of the same work).

Usage: /usr/bin/python3 bench/kernel_cpu_time.py DTVR_MICRO KERNEL_DIR [KERNEL_DIR2]
           [--rounds 3] [--types uint8,uint16] [--repetitions 3] [--width 16] [--volume 128] [--run] [--json OUT]
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

FREQ = 4000  # perf samples per second of CPU time


def run_ns(row, per_dso, repetitions):
    """CPU ns per eye+light sample of one slice_run row's perf record (that row alone)."""
    seconds = (per_dso.get("eye_slice.so", 0) + per_dso.get("light_slice.so", 0)) / FREQ
    runs = 15 * repetitions + 2  # the timed runs, the warm-up and the counting sweep
    return seconds / (row["items"] * runs * 17 / 16) * 1e9  # 17 planes a run, 16 timed


def run_once(binary, kernel_dir, types, repetitions, width, volume, run=False):
    """{kernel/type: CPU ns per sample} for one dtvr-micro run under perf."""
    env = dict(os.environ, DTVR_KERNEL_DIR=kernel_dir)
    out = {}
    cases = [(t, m) for t in types for m in ("post", "preintegrated")] if run else [(t, None) for t in types]
    for t, mode in cases:
        with tempfile.TemporaryDirectory() as tmp:
            data, js = os.path.join(tmp, "perf.data"), os.path.join(tmp, "m.json")
            filt = f"--benchmark_filter=^(eye|light)_slice/img512/vol{volume}/{t}/"
            if run:
                filt = f"--benchmark_filter=^slice_run/img512/vol{volume}/{t}/{mode}/"
            subprocess.run(["perf", "record", "-q", "-F", str(FREQ), "-o", data, binary] + (["--full"] if volume != 128 else []) + ["--vector-width",
                            str(width), "--overhead-frames", "0", "--json", js,
                            f"--benchmark_repetitions={repetitions}", filt],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
            rows = {r["name"].split("/")[0]: r for r in json.load(open(js))["rows"]}
            rep = subprocess.run(["perf", "report", "-i", data, "--sort", "dso", "--stdio", "-F", "sample,dso"],
                                 check=True, capture_output=True, text=True).stdout
            per_dso = {}
            for line in rep.splitlines():
                m = re.match(r"\s*(\d+)\s+(\S+)", line)
                if m:
                    per_dso[m.group(2)] = int(m.group(1))
            if run:
                out[f"run/{t}/{mode}"] = run_ns(rows["slice_run"], per_dso, repetitions)
                continue
            for kernel in ("eye_slice", "light_slice"):
                launches = 21 * repetitions + 1  # the timed launches and prepare's warm-up
                items = rows[kernel]["items"]  # samples per launch
                seconds = per_dso.get(kernel + ".so", 0) / FREQ
                out[f"{kernel}/{t}"] = seconds / (launches * items) * 1e9
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("binary")
    p.add_argument("dirs", nargs="+")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--types", default="uint8,uint16")
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--width", type=int, default=16)
    p.add_argument("--volume", type=int, default=128, help="64, 128, 256 or 512 (not 128: from --full)")
    p.add_argument("--run", action="store_true", help="the slice_run rows (post-classified and pre-integrated)")
    p.add_argument("--json", default=None)
    a = p.parse_args()
    types = a.types.split(",")
    load_before = os.getloadavg()
    runs = {d: [] for d in a.dirs}
    for r in range(a.rounds):
        for d in (a.dirs if r % 2 == 0 else a.dirs[::-1]):
            runs[d].append(run_once(a.binary, d, types, a.repetitions, a.width, a.volume, a.run))
        print(f"round {r + 1}/{a.rounds} done", file=sys.stderr)
    keys = list(runs[a.dirs[0]][0].keys())
    result = {"command": " ".join(["/usr/bin/python3", "bench/kernel_cpu_time.py"] + sys.argv[1:]),
              "load_average_before": load_before, "load_average_after": os.getloadavg(), "cases": {}}
    print(f"{'kernel':20} " + " ".join(f"{os.path.basename(d.rstrip('/')):>12}" for d in a.dirs) +
          ("   new/old (range)" if len(a.dirs) == 2 else "") + "   [CPU ns per sample]")
    for k in keys:
        med = [statistics.median(x[k] for x in runs[d]) for d in a.dirs]
        case = {d: {"ns_per_sample": [x[k] for x in runs[d]], "median": m} for d, m in zip(a.dirs, med)}
        line = f"{k:20} " + " ".join(f"{m:12.2f}" for m in med)
        if len(a.dirs) == 2:
            ratios = [n[k] / o[k] for o, n in zip(runs[a.dirs[0]], runs[a.dirs[1]])]
            case["ratio_median"] = statistics.median(ratios)
            case["ratios"] = ratios
            line += f"   {statistics.median(ratios):.3f} ({min(ratios):.3f}-{max(ratios):.3f})"
        result["cases"][k] = case
        print(line)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
