#!/usr/bin/env python3
"""dtvr-sim against dtvr orbit on this machine (docs/simulation.md#validation).

    python3 bench/sim/validate.py [--ranks 2,4] [--frames 8] [--out bench/results/sim/validation.json]

For each rank count N: measures `mpirun -np N dtvr orbit` on the default scene (N bricks
N,1,1, empty-space skipping off, one PoCL thread a rank, no calibration frame) and
simulates the same frames with `smpirun -np N -platform bench/platforms/this_machine.xml
dtvr-sim`; writes both, per pass, with the ratios and the machine's load (uptime).
"""
import argparse
import json
import os
import subprocess
import tempfile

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
    return got


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ranks", default="2,4")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--compositing", default="pipeline")
    ap.add_argument("--platform", default="bench/platforms/this_machine.xml")
    ap.add_argument("--out", default="bench/results/sim/validation.json")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in [int(x) for x in a.ranks.split(",")]:
            before = uptime()
            m, raw = measured(n, a.frames, a.compositing, tmp)
            s = simulated(n, a.frames, a.compositing, tmp, a.platform)
            row = {"ranks": n, "measured": m, "simulated": s, "uptime": [before, uptime()],
                   "ratio": {k: s[k] / m[k] for k, _ in PASSES if m[k] > 0}, "orbit_summary":
                   {k: v for k, v in raw.items() if k != "per_frame"}}
            rows.append(row)
            print(json.dumps({"ranks": n, "ratio": row["ratio"], "measured": m, "simulated": s,
                              "uptime": row["uptime"]}, indent=1))
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump({"compositing": a.compositing, "frames": a.frames, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
