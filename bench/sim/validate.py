#!/usr/bin/env python3
"""dtvr-sim against dtvr orbit on this machine (docs/simulation.md#validation).

    python3 bench/sim/validate.py [--ranks 2,4] [--frames 8] [--repeat R] [--out bench/results/sim/validation.json]

First fits the device model's split between work-items and samples over the orbit's views
(calibrate.py fit_views, once). Then for each rank count N: calibrates the model's level
and the loopback (calibrate.py) into a copy of bench/platforms/this_machine.xml just
before and just after the measurement (the machine's load drifts within minutes;
--write-platform keeps the last in the file itself),
measures `mpirun -np N dtvr orbit` on the default scene (N bricks
N,1,1, empty-space skipping off, one PoCL thread a rank, no calibration frame) and
simulates the same frames with each calibration with `smpirun -np N -platform bench/platforms/this_machine.xml
dtvr-sim`; writes both, per pass, with the ratios and the machine's load (uptime).
--repeat R goes through the rank counts R times in turn (2, 4, 2, 4, ...), one row each,
so that the load's drift shows in the spread of the ratios.
--one-core: also the host as one core at the speed of one process alone (the level from
renders of one process at a time, at the same moments), beside two cores at the speed of
each of two processes at once: this VM runs one process's kernels about 2x faster alone than each of two together
(alone_pair.py), so the two agree where every core is busy and differ where fewer ranks
compute than there are cores (docs/simulation.md#validation).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calibrate  # noqa: E402

ENV = dict(os.environ, POCL_MAX_PTHREAD_COUNT="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
PASSES = [("frame_ms", "frame_ms"), ("pass1_ms", "shadow_ms"), ("pass2_ms", "render_ms"), ("pass3_ms", "composite_ms")]


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def measured(n, frames, strategy, tmp):
    out = os.path.join(tmp, "orbit.json")
    subprocess.run(["mpirun", "--oversubscribe", "-np", str(n), "-x", "POCL_MAX_PTHREAD_COUNT",
                    "build/dtvr", "orbit", "--frames", str(frames), "--bricks", "%d,1,1" % n, "--skip-empty", "off",
                    "--calibrate", "off", "--compositing", strategy, "--json", out],
                   check=True, env=ENV, capture_output=True)
    o = json.load(open(out))
    rows = o["per_frame"]
    got = {key: sum(r[src] for r in rows) / len(rows) for key, src in PASSES}
    got["bytes_per_rank"] = o.get("bytes_sent_per_rank_per_frame", o.get("bytes_per_rank_per_frame"))
    for key, src in PASSES:
        got[key + "_per_frame"] = [r[src] for r in rows]
    return got, o


def simulated(n, frames, strategy, tmp, platform):
    out = os.path.join(tmp, "sim.json")
    subprocess.run(["smpirun", "-np", str(n), "-platform", platform, "build/bench/dtvr-sim", "--frames", str(frames),
                    "--bricks", "%d,1,1" % n, "--compositing", strategy, "--json", out],
                   check=True, capture_output=True)
    r = json.load(open(out))["results"][0]
    got = {key: r[key] for key, _ in PASSES}
    got["gather_ms"] = r["gather_ms"]
    got["bytes_per_rank"] = r["bytes_per_rank"]
    got["device_ms_per_rank"] = r["device_ms_per_rank"]
    for key, _ in PASSES:
        got[key + "_per_frame"] = r[key + "_per_frame"]
    return got


def calibrated_platform(template, runs, path, views, one_core=False):
    """Writes to `path` this_machine.xml with the device model (the split of `views`, the
    level measured now: two processes at once, or with `one_core` one alone, on a host of
    one core) and the loopback measured now."""
    scenes = (None,) if one_core else (None, None)
    with tempfile.TemporaryDirectory() as work:
        renders = [calibrate.kernel_times(s) for _ in range(runs)
                   for s in calibrate.render_stats("build/dtvr", work, scenes)]
    model = calibrate.rates(renders, views["item_per_sample_cost"], views["counts"][0])
    loop = calibrate.pingpong("build/bench/dtvr-pingpong")
    four_mib = loop["one_way_us"][4194304] - loop["latency_us"]
    cal = {"device": model, "loopback_latency_us": loop["latency_us"], "loopback_GBps": 4194304 / (four_mib * 1e-6) / 1e9,
           "uptime": uptime()}
    write_platform(template, cal, one_core, path)
    return cal


def write_platform(template, cal, one_core, path):
    """`template` (this_machine.xml) with the calibration `cal`, on one core or two."""
    text = open(template).read()
    for prop in ("eye-items-per-s", "light-items-per-s", "eye-samples-per-s", "light-samples-per-s", "launch-us"):
        text = re.sub(r'(id="dtvr/%s" value=")[^"]*' % prop, r"\g<1>%.4g" % cal["device"][prop.replace("-", "_")], text)
    text = re.sub(r'(<link id="loopback" bandwidth=")[^"]*(" latency=")[^"]*',
                  r"\g<1>%.3gGBps\g<2>%.4gus" % (cal["loopback_GBps"], cal["loopback_latency_us"]), text)
    text = re.sub(r'core="\d+"', 'core="%d"' % (1 if one_core else 2), text)
    with open(path, "w") as f:
        f.write(text)


def frame_ratios(m, s):
    """Per pass, simulated / measured for each frame."""
    return {k: [b / a if a > 0 else None for a, b in zip(m[k + "_per_frame"], s[k + "_per_frame"])] for k, _ in PASSES}


def compared(n, frames, strategy, tmp, m, paths):
    """Simulations of the measurement `m` with the platforms `paths` (before, after) and
    their ratios to it."""
    sims = [simulated(n, frames, strategy, tmp, p) for p in paths]
    s = {k: (sims[0][k] + sims[1][k]) / 2 for k in ("frame_ms", "pass1_ms", "pass2_ms", "pass3_ms", "gather_ms")}
    for k, _ in PASSES:
        s[k + "_per_frame"] = [(x + y) / 2 for x, y in zip(sims[0][k + "_per_frame"], sims[1][k + "_per_frame"])]
    return {"simulated_mean": s, "simulated": sims, "ratio": {k: s[k] / m[k] for k, _ in PASSES if m[k] > 0},
            "ratio_range": {k: [sims[0][k] / m[k], sims[1][k] / m[k]] for k, _ in PASSES if m[k] > 0},
            "ratio_per_frame": frame_ratios(m, s)}


def measure_row(n, a, tmp, views):
    """One row: calibrations before and after the measurement of n ranks, both simulated
    (with --one-core also the one-core model, calibrated alone at the same moments)."""
    paths = [os.path.join(tmp, "before.xml"), os.path.join(tmp, "after.xml")]
    ones = [os.path.join(tmp, "one_before.xml"), os.path.join(tmp, "one_after.xml")]
    cal = [calibrated_platform(a.platform, a.calibration_runs, paths[0], views)]
    one = [calibrated_platform(a.platform, a.calibration_runs, ones[0], views, True)] if a.one_core else []
    m, raw = measured(n, a.frames, a.compositing, tmp)
    cal.append(calibrated_platform(a.platform, a.calibration_runs, paths[1], views))
    if a.one_core:
        one.append(calibrated_platform(a.platform, a.calibration_runs, ones[1], views, True))
    row = dict({"ranks": n, "measured": m, "calibration": cal,
                "orbit_summary": {k: v for k, v in raw.items() if k != "per_frame"}},
               **compared(n, a.frames, a.compositing, tmp, m, paths))
    if a.one_core:
        row["one_core"] = dict(compared(n, a.frames, a.compositing, tmp, m, ones), calibration=one)
    if a.write_platform:
        open(a.platform, "w").write(open(paths[1]).read())
        if a.one_core:
            open(one_core_platform(a.platform), "w").write(open(ones[1]).read())
    return row


def one_core_platform(platform):
    """Where --write-platform keeps the one-core model: this_machine_one_core.xml beside it."""
    return platform[:-len(".xml")] + "_one_core.xml"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", default="2,4")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--compositing", default="pipeline")
    ap.add_argument("--platform", default="bench/platforms/this_machine.xml")
    ap.add_argument("--out", default="bench/results/sim/validation.json")
    ap.add_argument("--calibration-runs", type=int, default=3)
    ap.add_argument("--repeat", type=int, default=1, help="measure every rank count this many times, in turn")
    ap.add_argument("--write-platform", action="store_true", help="write the calibration into --platform")
    ap.add_argument("--one-core", action="store_true",
                    help="also simulate with one core at the speed of one process alone (calibrated alone)")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        views = calibrate.fit_views("build/dtvr", "build/bench/dtvr-sim", a.frames, tmp)
        views["uptime"] = uptime()
        print(json.dumps({"item_per_sample_cost": views["item_per_sample_cost"], "uptime": views["uptime"]}), flush=True)
        for n in [int(x) for x in a.ranks.split(",")] * a.repeat:
            # The load of this shared machine drifts within minutes: calibrate just before
            # and just after the measurement and simulate with both.
            row = measure_row(n, a, tmp, views)
            rows.append(row)
            print(json.dumps({"ranks": n, "ratio": row["ratio"], "ratio_range": row["ratio_range"],
                              "one_core_ratio": row.get("one_core", {}).get("ratio"),
                              "frame_ratio_per_frame": row["ratio_per_frame"]["frame_ms"],
                              "uptime": [c["uptime"] for c in row["calibration"]]}), flush=True)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump({"compositing": a.compositing, "frames": a.frames, "one_core": a.one_core, "views": views,
                   "rows": rows}, f, indent=1)


if __name__ == "__main__":
    main()
