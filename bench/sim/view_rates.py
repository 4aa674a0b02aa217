#!/usr/bin/env python3
"""How the kernels' time follows the view (docs/simulation.md#validation): the default
scene at the views of `dtvr orbit --frames N` rendered by `dtvr render --bricks 2,1,1
--skip-empty off --stats` (two processes at once, one PoCL thread each, as calibrate.py),
and per view the eye and light kernels' work-items, counted samples, device time, and
both rates: work-items per second (what dtvr-sim's device model assumes constant) and
samples per second.

    python3 bench/sim/view_rates.py [--frames 6] [--out bench/results/sim/view_rates.json]

The views are written as scene files by orbit_views.py.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibrate import render_stats  # noqa: E402
from orbit_views import write_views  # noqa: E402

def kernel_row(s):
    sh, rp = s["shadow_pass"], s["render_pass"]
    light_items = sh["light_work_items"] + rp["light_work_items"]
    light_samples = sh["light_samples"] + rp["light_samples"]
    light_ms = sh["device_ms_light"] + rp["device_ms_light"]
    return {"eye_items": rp["eye_work_items"], "eye_samples": rp["eye_samples"], "eye_ms": rp["device_ms_eye"],
            "light_items": light_items, "light_samples": light_samples, "light_ms": light_ms,
            "eye_items_per_s": rp["eye_work_items"] / (rp["device_ms_eye"] * 1e-3),
            "eye_samples_per_s": rp["eye_samples"] / (rp["device_ms_eye"] * 1e-3),
            "light_items_per_s": light_items / (light_ms * 1e-3),
            "light_samples_per_s": light_samples / (light_ms * 1e-3), "frame_ms": s["wall_ms"]["frame"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dtvr", default="build/dtvr")
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--out", default="bench/results/sim/view_rates.json")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, path in enumerate(write_views(tmp, a.frames)):
            for s in render_stats(a.dtvr, tmp, (path, path)):
                rows.append(dict(kernel_row(s), view=i))
            r = rows[-1]
            print("view %d: eye %.1fM items %.1fM samples %.0f ms; light %.1fM items %.1fM samples %.0f ms" % (
                i, r["eye_items"] / 1e6, r["eye_samples"] / 1e6, r["eye_ms"], r["light_items"] / 1e6,
                r["light_samples"] / 1e6, r["light_ms"]), flush=True)
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    json.dump({"frames": a.frames, "uptime": uptime, "rows": rows}, open(a.out, "w"), indent=1)


if __name__ == "__main__":
    main()
