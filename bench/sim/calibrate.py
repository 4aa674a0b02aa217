#!/usr/bin/env python3
"""The device model of bench/platforms/this_machine.xml, from measured kernel times.

    python3 bench/sim/calibrate.py [--dtvr build/dtvr] [--runs 5] [--out bench/results/sim/calibration.json]

Renders the default scene on PoCL with one thread (POCL_MAX_PTHREAD_COUNT=1, what each
of N ranks gets in the validation) split into 2 bricks, so that both passes run, with
empty-space skipping off (the simulator has no skip grid), in two processes at once (both
cores busy, as under a run of two or more ranks: one process alone runs its kernels about
1.5x faster here than each of two together, which a 2-core model does not predict on this
VM), --runs times with --stats, and takes the medians of:
  eye work-items per device-ms of the eye kernel (pass 2);
  light work-items per device-ms of the light kernel (passes 1 and 2);
  the rest of the passes' wall time (launches, read-backs, map decoding: the host side of a
  sweep) per launch, counting one light launch per pass-1 slice and two per pass-2 slice.
Also runs dtvr-pingpong under mpirun for the loopback's latency (one way, 16 bytes) and
bandwidth (16 MiB), and writes the lot as JSON; docs/simulation.md gives the values used.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile

ENV = dict(os.environ, POCL_MAX_PTHREAD_COUNT="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


CONCURRENT = 2


def render_stats(dtvr, tmp):
    """The --stats of CONCURRENT renders run at once."""
    procs, paths = [], []
    for i in range(CONCURRENT):
        paths.append(os.path.join(tmp, "stats%d.json" % i))
        procs.append(subprocess.Popen([dtvr, "render", "--bricks", "2,1,1", "--skip-empty", "off", "--calibrate",
                                       "off", "--out", os.path.join(tmp, "x%d.exr" % i), "--stats", paths[-1]],
                                      env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    for p in procs:
        if p.wait() != 0:
            raise SystemExit("calibrate: dtvr render failed")
    return [json.load(open(path)) for path in paths]


def rates(s):
    sh, rp, wall = s["shadow_pass"], s["render_pass"], s["wall_ms"]
    eye = rp["eye_work_items"] / (rp["device_ms_eye"] * 1e-3)
    light_items = sh["light_work_items"] + rp["light_work_items"]
    light = light_items / ((sh["device_ms_light"] + rp["device_ms_light"]) * 1e-3)
    device_ms = sum(p["device_ms_eye"] + p["device_ms_light"] + p["device_ms_other"] for p in (sh, rp))
    launches = sh["slices"] + 2 * rp["slices"]
    launch_us = 1e3 * (wall["shadow_pass"] + wall["render_pass"] - device_ms) / launches
    return {"eye_items_per_s": eye, "light_items_per_s": light, "launch_us": launch_us,
            "eye_work_items": rp["eye_work_items"], "light_work_items": light_items, "launches": launches}


def pingpong(exe):
    out = subprocess.run(["mpirun", "--oversubscribe", "-np", "2", exe], check=True, env=ENV,
                         capture_output=True, text=True).stdout
    rows = [line.split() for line in out.splitlines() if line.endswith("one way")]
    times = {int(r[0]): float(r[2]) for r in rows}
    big = max(times)
    return {"latency_us": times[min(times)], "bandwidth_GBps": big / (times[big] * 1e-6) / 1e9,
            "one_way_us": times}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dtvr", default="build/dtvr")
    ap.add_argument("--pingpong", default="build/bench/dtvr-pingpong")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--out", default="bench/results/sim/calibration.json")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        runs = [rates(s) for _ in range(a.runs) for s in render_stats(a.dtvr, tmp)]
    model = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
    result = {"device": model, "runs": runs, "loopback": pingpong(a.pingpong),
              "uptime": subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=2)
    print(json.dumps({"device": model, "loopback": {k: v for k, v in result["loopback"].items() if k != "one_way_us"},
                      "uptime": result["uptime"]}, indent=2))


if __name__ == "__main__":
    main()
