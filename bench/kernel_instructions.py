#!/usr/bin/env python3
"""Instructions per sample of the slice kernels, a count no load on the machine changes:
dtvr-micro runs under `valgrind --tool=callgrind` (one PoCL thread) once per kernel folder
(DTVR_KERNEL_DIR), and the instructions executed in each kernel's PoCL binary
(eye_slice.so, light_slice.so, with the builtins compiled into it) are divided by the
launches and the samples each launch takes. A gather instruction counts as one: compare
variants that differ in arithmetic, not in how they gather. Default case: the 64^3 uint8
volume of --full (the same slice as the 128^3 case; a smaller phantom keeps valgrind's
run short).

With --run MODE (post or preintegrated) the case is dtvr-micro's slice_run row of that
classification (16 consecutive planes, eye then light, as a frame runs them): instructions
per eye-plus-light sample in both kernels' timed binaries (the run's untimed first plane
counted as a plane of the same work).

Usage: /usr/bin/python3 bench/kernel_instructions.py DTVR_MICRO KERNEL_DIR [KERNEL_DIR ...]
           [--type uint8] [--volume 64] [--width 16] [--run post|preintegrated] [--json OUT]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor


def run_once(binary, kernel_dir, vtype, volume, width, run=None):
    env = dict(os.environ, DTVR_KERNEL_DIR=kernel_dir, POCL_MAX_PTHREAD_COUNT="1")
    with tempfile.TemporaryDirectory() as tmp:
        cg, js = os.path.join(tmp, "cg.out"), os.path.join(tmp, "m.json")
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", binary] +
                       (["--full"] if volume != 128 else []) +
                       ["--vector-width", str(width), "--overhead-frames", "0", "--json", js,
                        f"--benchmark_filter=^slice_run/img512/vol{volume}/{vtype}/{run}/" if run else
                        f"--benchmark_filter=^(eye|light)_slice/img512/vol{volume}/{vtype}/"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        rows = {r["name"].split("/")[0]: r for r in json.load(open(js))["rows"]}
        ann = subprocess.run(["callgrind_annotate", "--threshold=100", cg], check=True, capture_output=True,
                             text=True).stdout
    per_object = {}
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+)\s+\([^)]*\)\s+\S+ \[(.*)\]", line)
        if m:
            per_object[m.group(2)] = per_object.get(m.group(2), 0) + int(m.group(1).replace(",", ""))
    out = {}
    for kernel in ("eye_slice", "light_slice"):
        # The timed program's binary has the most instructions (the counting build runs once).
        ir = max((n for o, n in per_object.items() if o.endswith("/" + kernel + ".so")), default=0)
        if run:  # eye + light per sample of the run: the timed runs and the warm-up, 17 planes each
            row = rows["slice_run"]
            out["eye_plus_light"] = out.get("eye_plus_light", 0) + ir / ((row["runs"] + 1) * row["items"] * 17 / 16)
        else:
            out[kernel] = ir / ((rows[kernel]["runs"] + 1) * rows[kernel]["items"])
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("binary")
    p.add_argument("dirs", nargs="+")
    p.add_argument("--type", default="uint8")
    p.add_argument("--volume", type=int, default=64)
    p.add_argument("--width", type=int, default=16)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--run", choices=["post", "preintegrated"], default=None)
    p.add_argument("--json", default=None)
    a = p.parse_args()
    with ThreadPoolExecutor(a.jobs) as pool:
        res = list(pool.map(lambda d: run_once(a.binary, d, a.type, a.volume, a.width, a.run), a.dirs))
    if a.run:
        print(f"{'folder':30} {'eye+light instr/sample (' + a.run + ')':>36}")
        for d, r in zip(a.dirs, res):
            print(f"{d:30} {r['eye_plus_light']:36.1f}")
    else:
        print(f"{'folder':30} {'eye instr/sample':>17} {'light instr/sample':>19}")
        for d, r in zip(a.dirs, res):
            print(f"{d:30} {r['eye_slice']:17.1f} {r['light_slice']:19.1f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"command": " ".join(sys.argv), "type": a.type, "volume": a.volume, "width": a.width, "run": a.run,
                       "instructions_per_sample": dict(zip(a.dirs, res))}, f, indent=1)


if __name__ == "__main__":
    main()
