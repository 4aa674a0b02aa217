#!/usr/bin/env python3
"""dtvr-sim against dtvr orbit on this machine (docs/simulation.md#validation).

    python3 bench/sim/validate.py [--ranks 2,4] [--frames 8] [--repeat R] [--out bench/results/sim/validation.json]

For each rank count N: calibrates the device model and the loopback (calibrate.py) into a
copy of bench/platforms/this_machine.xml just before and just after the measurement (the
machine's load drifts within minutes; --write-platform keeps the last in the file itself),
measures `mpirun -np N dtvr orbit` on the default scene (N bricks
N,1,1, empty-space skipping off, one PoCL thread a rank, no calibration frame) and
simulates the same frames with each calibration with `smpirun -np N -platform bench/platforms/this_machine.xml
dtvr-sim`; writes both, per pass, with the ratios and the machine's load (uptime).
--repeat R goes through the rank counts R times in turn (2, 4, 2, 4, ...), one row each,
so that the load's drift shows in the spread of the ratios.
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
    got["frame_ms_per_frame"] = [r["frame_ms"] for r in rows]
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
    got["frame_ms_per_frame"] = r["frame_ms_per_frame"]
    return got


def calibrated_platform(template, runs, path):
    """Writes to `path` this_machine.xml with the device model and loopback measured now."""
    with tempfile.TemporaryDirectory() as work:
        models = [calibrate.rates(s) for _ in range(runs) for s in calibrate.render_stats("build/dtvr", work)]
    model = {k: sorted(m[k] for m in models)[len(models) // 2] for k in models[0]}
    loop = calibrate.pingpong("build/bench/dtvr-pingpong")
    four_mib = loop["one_way_us"][4194304] - loop["latency_us"]
    bw = 4194304 / (four_mib * 1e-6) / 1e9
    text = open(template).read()
    for prop, value in (("eye-items-per-s", model["eye_items_per_s"]), ("light-items-per-s", model["light_items_per_s"]),
                        ("launch-us", model["launch_us"])):
        text = re.sub(r'(id="dtvr/%s" value=")[^"]*' % prop, r"\g<1>%.4g" % value, text)
    text = re.sub(r'(<link id="loopback" bandwidth=")[^"]*(" latency=")[^"]*',
                  r"\g<1>%.3gGBps\g<2>%.4gus" % (bw, loop["latency_us"]), text)
    with open(path, "w") as f:
        f.write(text)
    return {"device": model, "loopback_latency_us": loop["latency_us"], "loopback_GBps": bw,
                  "one_way_us": loop["one_way_us"], "uptime": uptime()}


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
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in [int(x) for x in a.ranks.split(",")] * a.repeat:
            # The load of this shared machine drifts within minutes: calibrate just before
            # and just after the measurement and simulate with both.
            paths = [os.path.join(tmp, "before.xml"), os.path.join(tmp, "after.xml")]
            before = calibrated_platform(a.platform, a.calibration_runs, paths[0])
            m, raw = measured(n, a.frames, a.compositing, tmp)
            after = calibrated_platform(a.platform, a.calibration_runs, paths[1])
            sims = [simulated(n, a.frames, a.compositing, tmp, p) for p in paths]
            s = {k: (sims[0][k] + sims[1][k]) / 2 for k in ("frame_ms", "pass1_ms", "pass2_ms", "pass3_ms", "gather_ms")}
            row = {"ranks": n, "measured": m, "simulated_mean": s, "simulated": sims, "calibration": [before, after],
                   "ratio": {k: s[k] / m[k] for k, _ in PASSES if m[k] > 0},
                   "ratio_range": {k: [sims[0][k] / m[k], sims[1][k] / m[k]] for k, _ in PASSES if m[k] > 0},
                   "orbit_summary": {k: v for k, v in raw.items() if k != "per_frame"}}
            rows.append(row)
            print(json.dumps({"ranks": n, "ratio": row["ratio"], "ratio_range": row["ratio_range"], "measured": m,
                              "simulated_mean": s, "uptime": [before["uptime"], after["uptime"]]}, indent=1))
            if a.write_platform:
                open(a.platform, "w").write(open(paths[1]).read())
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump({"compositing": a.compositing, "frames": a.frames, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
