#!/usr/bin/env python3
"""The device model of bench/platforms/this_machine.xml, from measured kernel times.

    /usr/bin/python3 bench/sim/calibrate.py [--dtvr build/dtvr] [--runs 5] [--views 6] [--pool EARLIER.json ...]
        [--out bench/results/sim/calibration.json]

The model (bench/sim/kernel_model.h) charges each kernel per work-item, per sample on
top, and per launch. Its figures come from `dtvr render --bricks 2,1,1 --skip-empty off
--stats` of the default scene on PoCL with one thread (POCL_MAX_PTHREAD_COUNT=1, what
each of N ranks gets in the validation), both passes run, empty-space skipping off (the
simulator has no skip grid), two processes at once (both cores busy, as under a run of
two or more ranks: one process alone runs its kernels about 1.5x faster here than each
of two together, which a 2-core model does not predict on this VM):

1. The split between work-items and samples (fit_views), from the views of the orbit,
   whose work-items change 1.8x (eye) and 2.5x (light) while their samples change far
   less: the two processes render view 0 and view i at once (i = 0 .. views - 1), so
   each pair's ratio of device times t_i / t_0 is measured under one load; the counts
   of view i are dtvr-sim's for frame i of the orbit (bench/sim/slice_samples.h; its
   work-items must equal the render's), and the fit is the ratio r = cost of a
   work-item / cost of a sample for which (r I_i + S_i) / (r I_0 + S_0) is nearest the
   measured ratios (least squares, per kernel).
2. The level (rates): --runs pairs of view 0, medians of each kernel's device time, which
   set the cost of a sample at view 0's counts given r; and the launch cost, the rest of
   the two passes' wall time per launch (one light launch per pass-1 slice, two per
   pass-2 slice: the host side of a sweep).
Also runs dtvr-pingpong under mpirun for the loopback's latency (one way, 16 bytes) and
bandwidth (16 MiB), and writes the lot as JSON; docs/simulation.md gives the values used.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from orbit_views import write_views  # noqa: E402

ENV = dict(os.environ, POCL_MAX_PTHREAD_COUNT="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
KERNELS = ("eye", "light")


def render_stats(dtvr, tmp, scenes=(None, None)):
    """The --stats of renders of `scenes` (None: the default scene) run at once."""
    procs, paths = [], []
    for i, scene in enumerate(scenes):
        paths.append(os.path.join(tmp, "stats%d.json" % i))
        procs.append(subprocess.Popen([dtvr, "render", "--bricks", "2,1,1", "--skip-empty", "off", "--calibrate",
                                       "off", "--out", os.path.join(tmp, "x%d.exr" % i), "--stats", paths[-1]] +
                                      (["--scene", scene] if scene else []),
                                      env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    for p in procs:
        if p.wait() != 0:
            raise SystemExit("calibrate: dtvr render failed")
    return [json.load(open(path)) for path in paths]


def kernel_times(s):
    """Per kernel, work-items and device seconds of one render (both passes); launches and
    the host side of the sweeps (wall time not on the device)."""
    sh, rp, wall = s["shadow_pass"], s["render_pass"], s["wall_ms"]
    out = {"eye_items": rp["eye_work_items"], "eye_s": rp["device_ms_eye"] * 1e-3,
           "light_items": sh["light_work_items"] + rp["light_work_items"],
           "light_s": (sh["device_ms_light"] + rp["device_ms_light"]) * 1e-3,
           "eye_counted_samples": rp["eye_samples"], "light_counted_samples": sh["light_samples"] + rp["light_samples"]}
    device_ms = sum(p["device_ms_eye"] + p["device_ms_light"] + p["device_ms_other"] for p in (sh, rp))
    out["launches"] = sh["slices"] + 2 * rp["slices"]
    out["host_s"] = (wall["shadow_pass"] + wall["render_pass"] - device_ms) * 1e-3
    return out


def sim_counts(sim, frames, tmp):
    """dtvr-sim's work-items and samples of each kernel for the orbit's frames, 2 bricks."""
    out = os.path.join(tmp, "counts.json")
    subprocess.run(["smpirun", "-np", "2", "-platform", os.path.join(os.path.dirname(__file__), "..", "platforms",
                                                                      "this_machine.xml"),
                    sim, "--bricks", "2,1,1", "--frames", str(frames), "--json", out],
                   check=True, capture_output=True)
    r = json.load(open(out))["results"][0]
    return [{"%s_%s" % (k, what): r["%s_%s_per_frame" % (k, what)][i] for k in KERNELS for what in ("items", "samples")}
            for i in range(frames)]


def fit_ratio(pairs, counts, kernel):
    """r = cost of a work-item / cost of a sample whose model ratios (r I_i + S_i) /
    (r I_0 + S_0) are nearest the measured t_i / t_0 (least squares over a log grid)."""
    def model(r, i):
        c, c0 = counts[i], counts[0]
        return (r * c[kernel + "_items"] + c[kernel + "_samples"]) / (r * c0[kernel + "_items"] + c0[kernel + "_samples"])

    def error(r):
        return sum((p["t%s" % kernel] - model(r, p["view"])) ** 2 for p in pairs)
    grid = [10 ** (k / 100.0) for k in range(-300, 301)]  # 1e-3: work-items all but free
    return min(grid, key=error)


def fit_views(dtvr, sim, views, tmp, pool=()):
    """Step 1 of the module's docstring: per kernel, r, and the pairs it came from (with
    those of the earlier calibrations or validations `pool`, of the same views)."""
    counts = sim_counts(sim, views, tmp)
    pairs = []
    for path in pool:
        earlier = json.load(open(path))["views"]
        if earlier["counts"] != counts:
            raise SystemExit("calibrate: %s has other views than --views %d" % (path, views))
        pairs += [dict(p, pooled_from=path) for p in earlier["pairs"] if "pooled_from" not in p]
    for i, path in enumerate(write_views(tmp, views)):
        first, other = (kernel_times(s) for s in render_stats(dtvr, tmp, (os.path.join(tmp, "view0.json"), path)))
        for k in KERNELS:
            if other[k + "_items"] != counts[i][k + "_items"]:
                raise SystemExit("calibrate: view %d: the render has %d %s work-items, dtvr-sim %d" % (
                    i, other[k + "_items"], k, counts[i][k + "_items"]))
        pairs.append(dict({"view": i, "view0": first, "other": other},
                          **{"t" + k: other[k + "_s"] / first[k + "_s"] for k in KERNELS}))
    fit = {k: fit_ratio(pairs, counts, k) for k in KERNELS}
    return {"item_per_sample_cost": fit, "counts": counts, "pairs": pairs}


def rates(runs, split, counts0):
    """Step 2: the device model from renders of view 0 (kernel_times of each) and the split."""
    model = {}
    for k in KERNELS:
        t = statistics.median(r[k + "_s"] for r in runs)
        r = split[k]
        per_sample = t / (r * counts0[k + "_items"] + counts0[k + "_samples"])
        model[k + "_samples_per_s"] = 1 / per_sample
        model[k + "_items_per_s"] = 1 / (r * per_sample)
        model[k + "_s"] = t
    model["launch_us"] = statistics.median(1e6 * r["host_s"] / r["launches"] for r in runs)
    return model


def pingpong(exe):
    out = subprocess.run(["mpirun", "--oversubscribe", "-np", "2", exe], check=True, env=ENV,
                         capture_output=True, text=True).stdout
    rows = [line.split() for line in out.splitlines() if line.endswith("one way")]
    times = {int(r[0]): float(r[2]) for r in rows}
    big = max(times)
    return {"latency_us": times[min(times)], "bandwidth_GBps": big / (times[big] * 1e-6) / 1e9,
            "one_way_us": times}


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dtvr", default="build/dtvr")
    ap.add_argument("--sim", default="build/bench/dtvr-sim")
    ap.add_argument("--pingpong", default="build/bench/dtvr-pingpong")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--views", type=int, default=6)
    ap.add_argument("--out", default="bench/results/sim/calibration.json")
    ap.add_argument("--pool", nargs="*", default=[], help="earlier calibration or validation JSONs whose view "
                                                          "pairs join the fit of the split")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        load = [uptime()]
        views = fit_views(a.dtvr, a.sim, a.views, tmp, a.pool)
        runs = [kernel_times(s) for _ in range(a.runs) for s in render_stats(a.dtvr, tmp)]
    model = rates(runs, views["item_per_sample_cost"], views["counts"][0])
    load.append(uptime())
    result = {"device": model, "views": views, "runs": runs, "loopback": pingpong(a.pingpong), "uptime": load}
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps({"device": model, "item_per_sample_cost": views["item_per_sample_cost"],
                      "loopback": {k: v for k, v in result["loopback"].items() if k != "one_way_us"},
                      "uptime": load}, indent=2))


if __name__ == "__main__":
    main()
