"""pvbatch half of bench/peer_bench.py: renders a dtvr scene's orbit with ParaView.

    mpirun -np N pvbatch bench/peer_pvbatch.py --vti V.vti --scene S.json
        --mode unshaded|shaded|shadows --frames F [--timed-frames K] --json OUT.json
        [--image FRAME0.png]

Runs on rank 0 (pvbatch's default); the other ranks serve their pieces of the volume
and IceT composites. The scene's TF, camera, light and image size are set as dtvr reads
them: TF coordinate x maps to the value lo + x (hi - lo); `a` is the opacity of one
`reference_distance` (ParaView's ScalarOpacityUnitDistance); colours are interpolated
in RGB. Frame i's view is dtvr orbit's (peer_scene.orbit_frame). Each frame's time is
Render() plus glFinish, on rank 0.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peer_scene  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import (AddLight, ColorBy, CreateView, GetColorTransferFunction,  # noqa: E402
                             GetOpacityTransferFunction, Render, SaveScreenshot, Show,
                             XMLImageDataReader)


def parse_args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vti", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--mode", choices=["unshaded", "shaded", "shadows"], required=True)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--timed-frames", type=int, help="render only frames 0..K-1 of the orbit (slow modes)")
    ap.add_argument("--range", type=float, nargs=2, default=[0.0, 255.0], metavar=("LO", "HI"))
    ap.add_argument("--reference-distance", type=float, default=1.0)
    ap.add_argument("--json", required=True)
    ap.add_argument("--image")
    return ap.parse_args()


def make_view(size):
    view = CreateView("RenderView")
    view.ViewSize = [size[0], size[1]]
    view.OrientationAxesVisibility = 0
    view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    view.UseFXAA = 0
    view.UseToneMapping = 0
    view.UseLight = 0  # no light kit: the scene's one directional light only
    view.CameraParallelProjection = 0
    light = AddLight(view=view)
    light.Coords = "Scene"
    light.Type = "Directional"
    light.Intensity = 1.0
    return view, light


def apply_tf(display, points, lo, hi, reference_distance):
    """SPEC §2's TF on ParaView's colour and opacity functions, without any rescaling."""
    ColorBy(display, ("POINTS", "density"))
    lut = GetColorTransferFunction("density")
    lut.AutomaticRescaleRangeMode = "Never"
    lut.ColorSpace = "RGB"
    lut.RGBPoints = [v for p in points for v in (lo + p[0] * (hi - lo), p[1], p[2], p[3])]
    lut.ScalarRangeInitialized = 1
    pwf = GetOpacityTransferFunction("density")
    pwf.AllowDuplicateScalars = 1
    pwf.Points = [v for p in points for v in (lo + p[0] * (hi - lo), p[4], 0.5, 0.0)]
    pwf.ScalarRangeInitialized = 1
    display.LookupTable = lut
    display.ScalarOpacityFunction = pwf
    display.ScalarOpacityUnitDistance = reference_distance


def apply_mode(display, mode):
    """unshaded: emission-absorption only; shaded: gradient (Phong diffuse) shading;
    shadows: VTK's volumetric shadow rays over the whole volume (reach 1) and no
    gradient term (scattering blending 2), the closest to dtvr's model."""
    display.Shade = 0 if mode == "unshaded" else 1
    display.Ambient, display.Diffuse, display.Specular = 0.0, 1.0, 0.0
    display.GlobalIlluminationReach = 1.0 if mode == "shadows" else 0.0
    display.VolumetricScatteringBlending = 2.0 if mode == "shadows" else 0.0


def set_frame(view, light, scene, i, frames):
    f = peer_scene.orbit_frame(scene["camera"], scene["light"]["direction"], i, frames)
    view.CameraPosition = list(f["eye"])
    view.CameraFocalPoint = list(f["target"])
    view.CameraViewUp = list(f["up"])
    view.CameraViewAngle = scene["camera"]["fov_y_deg"]
    light.FocalPoint = list(f["target"])
    light.Position = list(f["target"] + f["light"])  # VTK: direction = focal point - position


def timed_render(view, window):
    t0 = time.perf_counter()
    Render(view)
    window.WaitForCompletion()
    return time.perf_counter() - t0


def main():
    a = parse_args()
    scene = peer_scene.load_json(a.scene)
    size = (scene["image"]["width"], scene["image"]["height"])
    view, light = make_view(size)
    reader = XMLImageDataReader(FileName=[a.vti])
    reader.PointArrayStatus = ["density"]
    display = Show(reader, view)
    display.SetRepresentationType("Volume")
    display.VolumeRenderingMode = "GPU Based"
    apply_tf(display, scene["transfer_function"]["points"], a.range[0], a.range[1], a.reference_distance)
    apply_mode(display, a.mode)
    window = view.GetRenderWindow()
    times = []
    for i in range(min(a.frames, a.timed_frames or a.frames)):
        set_frame(view, light, scene, i, a.frames)
        times.append(timed_render(view, window))
    if a.image:
        set_frame(view, light, scene, 0, a.frames)
        Render(view)
        SaveScreenshot(a.image, view, ImageResolution=list(size), TransparentBackground=0)
    out = {"mode": a.mode, "frames": a.frames, "frame_s": times,
           "ranks": servermanager.ActiveConnection.GetNumberOfDataPartitions(),
           "renderer": window.ReportCapabilities().splitlines()[1:3]}
    with open(a.json, "w") as f:
        json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
