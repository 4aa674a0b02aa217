"""The scene that bench/peer_bench.py renders with dtvr and with ParaView's pvbatch.

Shared by the driver (/usr/bin/python3) and the pvbatch script (the same Debian Python
3.11, so numpy is there too): the generated volume, the transfer function, camera and
light, and the orbit, computed exactly as `dtvr orbit` does (host/cli/orbit.cpp), so that
both renderers see the same views frame by frame.
"""
import json
import math
import os

import numpy as np

SIZE = 256          # voxels per side of the generated volume
IMAGE = 512         # pixels per side of the image
# TF points [x, r, g, b, a] (SPEC §2): `a` is the opacity of one voxel (reference
# distance = the spacing, 1), x = value / 255. Below 0.06 (value 15) the noise floor is
# transparent; the noise inside the blobs and the specks above 15 outside them keep the
# empty-space skippers busy.
TF_POINTS = [[0.0, 0.0, 0.0, 0.0, 0.0],
             [0.06, 0.2, 0.3, 0.8, 0.0],
             [0.15, 0.3, 0.5, 0.9, 0.01],
             [0.4, 0.9, 0.55, 0.3, 0.05],
             [0.7, 1.0, 0.9, 0.7, 0.2],
             [1.0, 1.0, 1.0, 1.0, 0.5]]
CAMERA = {"projection": "perspective", "eye": [0.0, -530.0, 175.0], "target": [0.0, 0.0, 0.0],
          "up": [0.0, 0.0, 1.0], "fov_y_deg": 30.0}
LIGHT_DIRECTION = [0.3, -0.5, 0.8]


def blobs_and_noise(n=SIZE, seed=15):
    """uint8 n^3 volume (x fastest, as SPEC §1 stores it), returned as array[z, y, x].

    Gaussian blobs (centres at least 0.19 n from the faces) plus uniform noise 0..24; the
    noise fades out over the 6 voxels next to each face, so both renderers see empty
    space at the box's faces, where their boxes differ (ParaView's ends at the outer
    voxel centres, dtvr's half a voxel further, SPEC §1)."""
    rng = np.random.default_rng(seed)
    field = np.zeros((n, n, n), np.float32)
    axis = np.arange(n, dtype=np.float32)
    for _ in range(14):
        c = rng.uniform(0.19 * n, 0.81 * n, 3)
        sigma = rng.uniform(0.035 * n, 0.09 * n)
        peak = rng.uniform(120, 235)
        g = [np.exp(-0.5 * ((axis - c[i]) / sigma) ** 2) for i in range(3)]
        field += peak * g[2][:, None, None] * g[1][None, :, None] * g[0][None, None, :]
    edge = np.minimum(np.minimum(axis, n - 1 - axis) / 6.0, 1.0)
    window = edge[:, None, None] * edge[None, :, None] * edge[None, None, :]
    field += rng.uniform(0, 24, (n, n, n)).astype(np.float32) * window
    return np.clip(np.rint(field), 0, 255).astype(np.uint8)


def write_nrrd(path, vol):
    """Attached-header raw NRRD, spacing 1 (dtvr reads it brick by brick)."""
    nz, ny, nx = vol.shape
    header = (f"NRRD0004\ntype: uint8\ndimension: 3\nsizes: {nx} {ny} {nz}\n"
              "spacings: 1 1 1\nencoding: raw\n\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(vol).tobytes())


def write_vti(path, vol, spacing=(1.0, 1.0, 1.0)):
    """VTK XML image data, raw appended: ParaView's reader splits it among ranks. The
    origin puts voxel (0,0,0)'s centre where SPEC §1 puts it, (0.5 - n/2) * spacing."""
    nz, ny, nx = vol.shape
    origin = [(0.5 - n / 2) * s for n, s in zip((nx, ny, nz), spacing)]
    data = np.ascontiguousarray(vol).tobytes()
    head = (f'<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" '
            f'header_type="UInt64">\n<ImageData WholeExtent="0 {nx-1} 0 {ny-1} 0 {nz-1}" '
            f'Origin="{origin[0]} {origin[1]} {origin[2]}" Spacing="{spacing[0]} {spacing[1]} {spacing[2]}">\n'
            f'<Piece Extent="0 {nx-1} 0 {ny-1} 0 {nz-1}">\n<PointData Scalars="density">\n'
            f'<DataArray type="{vti_type(vol.dtype)}" Name="density" format="appended" offset="0"/>\n'
            '</PointData>\n</Piece>\n</ImageData>\n<AppendedData encoding="raw">\n_')
    with open(path, "wb") as f:
        f.write(head.encode())
        f.write(np.uint64(len(data)).tobytes())
        f.write(data)
        f.write(b"\n</AppendedData>\n</VTKFile>\n")


def vti_type(dtype):
    return {np.dtype(np.uint8): "UInt8", np.dtype(np.uint16): "UInt16", np.dtype(np.int16): "Int16",
            np.dtype(np.float32): "Float32"}[np.dtype(dtype)]


def scene_json(volume_file, ambient, tf_points=TF_POINTS, camera=CAMERA, light=LIGHT_DIRECTION):
    """A dtvr scene (SPEC §4) for this benchmark; quality and distribution at defaults."""
    return {"volume": {"file": volume_file},
            "transfer_function": {"points": tf_points},
            "camera": camera,
            "light": {"direction": light, "color": [1, 1, 1], "ambient": ambient},
            "image": {"width": IMAGE, "height": IMAGE, "background": [0, 0, 0, 1]}}


def write_scene(path, scene):
    with open(path, "w") as f:
        json.dump(scene, f, indent=2)


def _normalize(v):
    return v / np.linalg.norm(v)


def _rotation(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues), as glm::rotate builds it."""
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return c * np.eye(3) + s * k + (1 - c) * np.outer(axis, axis)


def orbit_frame(camera, light, i, frames):
    """Eye, target, up and light direction of frame i of `dtvr orbit --frames frames`:
    the volume turns by R, so eye, target, up and light turn by R^-1 about the origin,
    R^-1 = rot(up, -2 pi t) rot(right, -pi t) with up, right the camera basis (SPEC §3)."""
    eye, target = np.array(camera["eye"], float), np.array(camera["target"], float)
    f = _normalize(target - eye)
    r = _normalize(np.cross(f, np.array(camera["up"], float)))
    u = np.cross(r, f)
    t = i / frames if frames > 0 else 0.0
    m = _rotation(u, -2 * math.pi * t) @ _rotation(r, -math.pi * t)
    return {"eye": m @ eye, "target": m @ target, "up": m @ u,
            "light": _normalize(m @ _normalize(np.array(light, float)))}


def load_json(path):
    with open(path) as f:
        return json.load(f)


def here(*parts):
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), *parts)
