"""The views of `dtvr orbit --frames N` as scene files, for renders of one view at a time
(calibrate.py, view_rates.py): orbit_frame's turn (host/cli/orbit_frame.cpp) of the
embedded default scene's camera and light (host/io/scene_file.cpp). calibrate.py checks
that each view's work-items equal dtvr-sim's for that frame of the orbit."""
import json
import math
import os

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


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


def write_views(directory, frames):
    """Scene files of the default scene at views 0 .. frames - 1; their paths."""
    scene = default_scene()
    paths = []
    for i in range(frames):
        paths.append(os.path.join(directory, "view%d.json" % i))
        json.dump(orbit_scene(scene, i, frames), open(paths[-1], "w"))
    return paths
