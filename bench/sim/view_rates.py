#!/usr/bin/env python3
"""How the kernels' time follows the view (docs/simulation.md#validation): the default
scene at the views of `dtvr orbit --frames N` rendered by `dtvr render --bricks 2,1,1
--skip-empty off --stats` (two processes at once, one PoCL thread each, as calibrate.py),
and per view the eye and light kernels' work-items, counted samples, device time, and
both rates: work-items per second (what dtvr-sim's device model assumes constant) and
samples per second.

    python3 bench/sim/view_rates.py [--frames 6] [--out bench/results/sim/view_rates.json]

The views are written as scene files: orbit_frame's turn (host/cli/orbit_frame.cpp) of the
embedded default scene's camera and light (host/io/scene_file.cpp).
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
ENV = dict(os.environ, POCL_MAX_PTHREAD_COUNT="1")


def default_scene():
    src = open(os.path.join(ROOT, "host/io/scene_file.cpp")).read()
    return json.loads(src[src.index('R"json(') + 7:src.index(')json"')])


def rotation(axis, angle):
    a = np.asarray(axis) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def orbit_scene(scene, i, frames):
    """orbit_frame(scene, i, frames): eye, target, up and light turned about the origin."""
    c = scene["camera"]
    eye, target, up = (np.array(c[k], float) for k in ("eye", "target", "up"))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    basis_up = np.cross(right, forward)
    t = i / frames
    r = rotation(basis_up, -2 * math.pi * t) @ rotation(right, -math.pi * t)
    s = json.loads(json.dumps(scene))
    s["camera"].update(eye=list(r @ eye), target=list(r @ target), up=list(r @ basis_up))
    light = r @ np.array(scene["light"]["direction"], float)
    s["light"]["direction"] = list(light / np.linalg.norm(light))
    return s


def render_pair(dtvr, scene_path, tmp):
    procs, paths = [], []
    for k in range(2):
        paths.append(os.path.join(tmp, "stats%d.json" % k))
        procs.append(subprocess.Popen([dtvr, "render", "--scene", scene_path, "--bricks", "2,1,1", "--skip-empty", "off",
                                       "--calibrate", "off", "--out", os.path.join(tmp, "x%d.exr" % k), "--stats",
                                       paths[-1]], env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    if any(p.wait() != 0 for p in procs):
        raise SystemExit("view_rates: dtvr render failed")
    return [json.load(open(p)) for p in paths]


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
    scene = default_scene()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.frames):
            path = os.path.join(tmp, "view%d.json" % i)
            json.dump(orbit_scene(scene, i, a.frames), open(path, "w"))
            for s in render_pair(a.dtvr, path, tmp):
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
