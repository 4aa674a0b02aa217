#!/usr/bin/env python3
"""dtvr against ParaView 5.11 (pvbatch, llvmpipe under Xvfb) on the same scene, one run.

For 1, 2 and 4 ranks, renders the orbit of `dtvr orbit` (the volume turning about two
axes) with ParaView unshaded, gradient-shaded and with volumetric shadows, and with
`dtvr orbit` at its defaults (shadows, one brick per rank), and reports seconds per
frame (median over the orbit, frame 0 excluded as warm-up). Then the error against
dtvr's reference integrator where the models agree (ambient 1, no shading: both are the
emission-absorption integral of SPEC §2): RMS over linear RGB of frame 0, ParaView's
8-bit PNG against dtvr's float EXR and its 8-bit rounding. Writes peer.json, peer.csv
and peer.png (bench/peer_chart.py) in --out, and frame-0 images beside them.

Usage: /usr/bin/python3 bench/peer_bench.py [--frames 6] [--ranks 1,2,4]
           [--modes unshaded,shaded,shadows] [--volume blobs|FILE.nrrd] [--out bench/results]
"""
import argparse
import csv
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from PIL import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exr_zip  # noqa: E402
import peer_scene  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORES = os.cpu_count() or 2


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--ranks", default="1,2,4")
    ap.add_argument("--modes", default="unshaded,shaded,shadows")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    ap.add_argument("--name", default="peer", help="stem of the output files")
    ap.add_argument("--reference-step", default="0.25")
    ap.add_argument("--skip-reference", action="store_true")
    ap.add_argument("--slow-frames", type=int,
                    help="ParaView's shaded and shadow modes render only the orbit's first K frames")
    ap.add_argument("--rows-from", help="JSON lines of rows from an earlier pass of this script to include")
    return ap.parse_args()


def threads_per_rank(ranks):
    """PoCL and llvmpipe threads a rank: the cores shared out, at least one."""
    return max(1, CORES // ranks)


def mpi_env(ranks):
    return dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
                POCL_MAX_PTHREAD_COUNT=str(threads_per_rank(ranks)),
                LP_NUM_THREADS=str(threads_per_rank(ranks)))


def mpirun(ranks):
    return ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks),
            "-x", "POCL_MAX_PTHREAD_COUNT", "-x", "LP_NUM_THREADS", "-x", "DISPLAY", "-x", "XAUTHORITY"]


class Xvfb:
    """One X server for every pvbatch run (xvfb-run's fixed sleep lost the race with a
    loaded machine: 'bad X server connection'); ready once a client can connect."""

    def __enter__(self):
        read, write = os.pipe()
        self.proc = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1024x768x24",
                                      "-nolisten", "tcp"], pass_fds=(write,), stderr=subprocess.DEVNULL)
        os.close(write)
        with os.fdopen(read) as f:
            self.display = ":" + f.readline().strip()
        for _ in range(60):
            if subprocess.run(["xdpyinfo", "-display", self.display], capture_output=True).returncode == 0:
                break
            time.sleep(1)
        os.environ["DISPLAY"] = self.display
        os.environ.setdefault("XAUTHORITY", "/dev/null")
        return self

    def __exit__(self, *exc):
        self.proc.terminate()
        self.proc.wait()


def median_after_warmup(seconds):
    return statistics.median(seconds[1:] if len(seconds) > 1 else seconds)


def run_paraview(data, mode, ranks, frames, image, timed_frames=None):
    out = os.path.join(data["tmp"], f"pv_{mode}_{ranks}.json")
    cmd = mpirun(ranks) + ["pvbatch", os.path.join(ROOT, "bench", "peer_pvbatch.py"), "--vti", data["vti"],
                           "--scene", data["scene_shadows"] if mode != "unshaded" else data["scene_ambient1"],
                           "--mode", mode, "--frames", str(frames), "--json", out]
    cmd += ["--image", image] if image else []
    cmd += ["--timed-frames", str(timed_frames)] if timed_frames else []
    log = subprocess.run(cmd, env=mpi_env(ranks), capture_output=True, text=True)
    if log.returncode != 0 and not os.path.exists(out):
        # Once more: a rank can abort at start-up on a loaded machine (seen at 4 ranks).
        log = subprocess.run(cmd, env=mpi_env(ranks), capture_output=True, text=True)
    if log.returncode != 0 or not os.path.exists(out):
        lines = (log.stdout + log.stderr).strip().splitlines()
        tail = [x for x in lines if "ERR|" in x][:2] + lines[-4:]
        return {"error": f"pvbatch exited {log.returncode}: " + " | ".join(tail)}
    return peer_scene.load_json(out)


def run_dtvr_orbit(data, build, ranks, frames):
    out = os.path.join(data["tmp"], f"dtvr_{ranks}.json")
    bricks = {1: "1,1,1", 2: "2,1,1", 4: "2,2,1"}.get(ranks, f"{ranks},1,1")
    cmd = mpirun(ranks) + [os.path.join(build, "dtvr"), "orbit", "--scene", data["scene_shadows"],
                           "--frames", str(frames), "--bricks", bricks, "--json", out]
    subprocess.run(cmd, env=mpi_env(ranks), check=True, stdout=subprocess.DEVNULL)
    r = peer_scene.load_json(out)
    return {"frame_s": [row["frame_ms"] / 1000.0 for row in r["per_frame"]], "bricks": bricks}


def prepare_data(tmp):
    vol = peer_scene.blobs_and_noise()
    data = {"tmp": tmp, "nrrd": os.path.join(tmp, "blobs.nrrd"), "vti": os.path.join(tmp, "blobs.vti")}
    peer_scene.write_nrrd(data["nrrd"], vol)
    peer_scene.write_vti(data["vti"], vol)
    for key, ambient in (("scene_shadows", 0.0), ("scene_ambient1", 1.0)):
        data[key] = os.path.join(tmp, key + ".json")
        peer_scene.write_scene(data[key], peer_scene.scene_json(data["nrrd"], ambient))
    return data


def dtvr_images(data, build, out_dir, name, reference_step, skip_reference):
    """Frame 0 of the orbit: dtvr with shadows (PNG, to look at), dtvr at ambient 1 and
    the reference at ambient 1 (EXR)."""
    dtvr = os.path.join(build, "dtvr")
    env = dict(os.environ, POCL_MAX_PTHREAD_COUNT=str(CORES))
    shadows = os.path.join(data["tmp"], "dtvr_shadows.exr")
    subprocess.run([dtvr, "render", "--scene", data["scene_shadows"], "--out", shadows], env=env, check=True)
    write_linear_png(shadows, os.path.join(out_dir, f"{name}_dtvr_shadows.png"))
    paths = {"dtvr": os.path.join(data["tmp"], "dtvr_ambient1.exr"),
             "reference": os.path.join(data["tmp"], "reference_ambient1.exr")}
    subprocess.run([dtvr, "render", "--scene", data["scene_ambient1"], "--out", paths["dtvr"]], env=env, check=True)
    # The default early termination (opacity 0.99) is most of the slicer's error here.
    paths["dtvr_no_et"] = os.path.join(data["tmp"], "dtvr_ambient1_no_et.exr")
    subprocess.run([dtvr, "render", "--scene", data["scene_ambient1"], "--early-termination", "off", "--out",
                    paths["dtvr_no_et"]], env=env, check=True)
    if not skip_reference:
        t0 = time.perf_counter()
        subprocess.run([dtvr, "render", "--method", "reference", "--reference-step", reference_step, "--scene",
                        data["scene_ambient1"], "--out", paths["reference"]], env=env, check=True)
        paths["reference_s"] = time.perf_counter() - t0
    return paths


def write_linear_png(exr, png):
    """dtvr's image as ParaView's PNG holds it: linear 8-bit RGB over black (dtvr's own
    PNG is sRGB-encoded, which lifts the faint noise and would mislead side by side)."""
    rgb = exr_zip.read_exr(exr)[:, :, :3]
    Image.fromarray((to_8bit(rgb) * 255).astype(np.uint8)).save(png)


def rms(a, b):
    return float(np.sqrt(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)))


def to_8bit(rgb):
    return np.rint(np.clip(rgb, 0, 1) * 255) / 255


def unshaded_images(out_dir, name):
    """ParaView's unshaded frame-0 images in out_dir, this pass's and an earlier one's."""
    found = glob.glob(os.path.join(out_dir, f"{name}_paraview_unshaded_*.png"))
    return {int(os.path.splitext(p)[0].rsplit("_", 1)[1]): p for p in sorted(found)}


def errors(paths, pv_images):
    """RMS over linear RGB against the reference, frame 0. ParaView's PNG holds the
    framebuffer's bytes, linear and premultiplied over black (no sRGB step in VTK 9.2's
    volume mapper), which is dtvr's C over a black background."""
    if not os.path.exists(paths["reference"]):
        return {}
    ref = exr_zip.read_exr(paths["reference"])[:, :, :3]
    dtvr = exr_zip.read_exr(paths["dtvr"])[:, :, :3]
    e = {"dtvr_float": rms(dtvr, ref), "dtvr_8bit": rms(to_8bit(dtvr), ref),
         "dtvr_no_early_termination": rms(exr_zip.read_exr(paths["dtvr_no_et"])[:, :, :3], ref),
         "reference_8bit_floor": rms(to_8bit(ref), ref), "reference_mean": float(ref.mean())}
    for ranks, png in pv_images.items():
        if os.path.exists(png):
            pv = np.asarray(Image.open(png).convert("RGB"), np.float64) / 255
            e[f"paraview_unshaded_{ranks}"] = rms(pv, ref)
    return e


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def benchmark(a, data):
    """Every (renderer, mode, ranks) of the run, in one interleaved pass per rank count."""
    rows = []
    for ranks in [int(x) for x in a.ranks.split(",") if x]:  # "": only images, errors, chart
        for mode in a.modes.split(","):
            slow = mode != "unshaded"
            # Frame-0 images: unshaded ones for the error, the others at 1 rank to look at.
            image = os.path.join(a.out, f"{a.name}_paraview_{mode}_{ranks}.png") if ranks == 1 or not slow else None
            r = run_paraview(data, mode, ranks, a.frames, image, a.slow_frames if slow else None)
            rows.append(row("paraview", mode, ranks, r))
            print(json.dumps(rows[-1]), flush=True)
        rows.append(row("dtvr", "shadows", ranks, run_dtvr_orbit(data, a.build, ranks, a.frames)))
        print(json.dumps(rows[-1]), flush=True)
    return rows


def earlier_rows(path):
    """Rows an earlier pass printed (one JSON object a line), marked as such."""
    if not path:
        return []
    with open(path) as f:
        rows = [json.loads(line) for line in f if line.startswith('{"renderer"')]
    return [dict(r, **{"pass": "earlier"}) for r in rows]


def row(renderer, mode, ranks, r):
    out = {"renderer": renderer, "mode": mode, "ranks": ranks, "threads_per_rank": threads_per_rank(ranks),
           "load_after": uptime()}
    if "error" in r:
        return dict(out, error=r["error"])
    return dict(out, s_per_frame=median_after_warmup(r["frame_s"]), frame_s=r["frame_s"],
                timed_frames=max(1, len(r["frame_s"]) - 1))


def write_outputs(a, rows, err, meta):
    with open(os.path.join(a.out, f"{a.name}.json"), "w") as f:
        json.dump(dict(meta, rows=rows, error_rms_rgb=err), f, indent=2)
    with open(os.path.join(a.out, f"{a.name}.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["renderer", "mode", "ranks", "threads_per_rank", "s_per_frame", "timed_frames", "pass", "error"])
        for r in rows:
            w.writerow([r["renderer"], r["mode"], r["ranks"], r["threads_per_rank"], r.get("s_per_frame", ""),
                        r.get("timed_frames", len(r.get("frame_s", [0, 0])) - 1), r.get("pass", "this"),
                        r.get("error", "")])


def check_tools(build):
    for tool in ("pvbatch", "Xvfb", "xdpyinfo", "mpirun"):
        if not shutil.which(tool):
            sys.exit(f"peer_bench: {tool} not found (cmake/install_deps.sh --peer installs ParaView and Xvfb)")
    if not os.access(os.path.join(build, "dtvr"), os.X_OK):
        sys.exit(f"peer_bench: {build}/dtvr not found (build dtvr first)")


def main():
    a = parse_args()
    check_tools(a.build)
    os.makedirs(a.out, exist_ok=True)
    meta = {"machine": {"nproc": CORES, "uname": " ".join(os.uname())}, "frames": a.frames,
            "image": peer_scene.IMAGE, "volume": f"{peer_scene.SIZE}^3 uint8 blobs+noise (bench/peer_scene.py)",
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load_before": uptime()}
    tmp = tempfile.mkdtemp(prefix="peer_bench_")
    try:
        data = prepare_data(tmp)
        with Xvfb():
            rows = benchmark(a, data)
        rows = earlier_rows(a.rows_from) + rows
        paths = dtvr_images(data, a.build, a.out, a.name, a.reference_step, a.skip_reference)
        meta["reference_s"] = paths.get("reference_s")
        meta["load_after"] = uptime()
        err = errors(paths, unshaded_images(a.out, a.name))
        print(json.dumps(err), flush=True)
        write_outputs(a, rows, err, meta)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    subprocess.run([sys.executable, os.path.join(ROOT, "bench", "peer_chart.py"),
                    os.path.join(a.out, f"{a.name}.json")], check=False)


if __name__ == "__main__":
    main()
