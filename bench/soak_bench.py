#!/usr/bin/env python3
"""Soak (issue #14, 3): does dtvr grow over thousands of frames and requests?

1. `dtvr orbit` for --frames frames (default 2000) on each rank count of --ranks
   (default 1,4; under mpiexec, one PoCL thread a rank), the default scene at --size
   with a light buffer of that size and --slice-spacing 2 (the scene's is 0.5).
   Each rank's resident memory (VmRSS) and open file descriptors come from dtvr's own
   report: the orbit's --json holds them per frame and rank (host/core/process_stats.h).
2. `dtvr view --port 0` on one process, and --requests requests (default 10000): GET and
   POST /api/scene (merge patches that turn the camera or scale the TF's opacity, some
   invalid), GET /api/frame.png (every patch makes it wait for a new render), /api/info,
   /api/histogram, the page, and WebSocket sessions (connect, patch, wait for the full
   frame, close); new connections and a kept-alive one. The server's VmRSS and open
   descriptors are read from /proc/PID every --sample-every requests.

Pass criteria (printed; --check makes a failure the exit status):
  orbit   every rank's VmRSS at the end within --tolerance (5 %) of frame 50, its open
          descriptors at the last frame == at frame 0, and the growth over the second
          half (Theil-Sen slope) at most --max-growth-per-frame bytes (2 KiB);
  view    VmRSS at the end within --tolerance of request 500 (a quarter of the requests
          if fewer than 2000), descriptors after the last request (once its connections are closed) ==
          after the warm-up, and the second half's slope at most --max-growth-per-request
          (1 KiB).
A leak shows as a steady slope; the slope limits are set so that a leaked image
or brick buffer per frame exceeds them while the machine's noise does not (docs/reliability.md#soak).

Writes OUT.json and OUT.png (VmRSS over frames and requests). CTest's soak_short runs
a short version with --check.

Usage: /usr/bin/python3 bench/soak_bench.py [--frames 2000] [--ranks 1,4] [--size 128]
           [--requests 10000] [--view-size 64] [--slice-spacing 2] [--out bench/results/soak] [--check]
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "view"))
import view_harness as vh  # noqa: E402  (ViewServer, request, WebSocket: the view tests' client)

BRICKS = {1: "1,1,1", 2: "2,1,1", 3: "3,1,1", 4: "2,2,1"}
MIB = 1 << 20


# ---------------------------------------------------------------------------- measures

def robust_slope(xs, ys):
    """The Theil-Sen slope of ys over xs: the median of the slopes between every two
    points. A steady leak gives every pair its slope; a single step (a buffer that grows
    once to a new largest size, as a brick's ghost layer does at some views) moves only
    the pairs that straddle it, which a least-squares fit would not shrug off."""
    slopes = sorted((ys[j] - ys[i]) / (xs[j] - xs[i])
                    for i in range(len(xs)) for j in range(i + 1, len(xs)) if xs[j] != xs[i])
    if not slopes:
        return 0.0
    mid = len(slopes) // 2
    return slopes[mid] if len(slopes) % 2 else (slopes[mid - 1] + slopes[mid]) / 2


def second_half_slope(xs, ys):
    half = len(xs) // 2
    return robust_slope(xs[half:], ys[half:])


def proc_resident(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise AssertionError(f"/proc/{pid}/status has no VmRSS")


def proc_fds(pid):
    return len(os.listdir(f"/proc/{pid}/fd"))


def uptime():
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


# ---------------------------------------------------------------------------- orbit

def quality_options(a, size):
    """The image size, a light buffer of the image's size and coarser slices than the
    default scene's (0.5), so that thousands of frames fit in minutes on 2 cores."""
    return ["--size", f"{size}x{size}", "--light-resolution", str(size), "--slice-spacing", str(a.slice_spacing)]


def run_orbit(a, ranks):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               POCL_MAX_PTHREAD_COUNT="1" if ranks > 1 else os.environ.get("POCL_MAX_PTHREAD_COUNT", "2"))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "orbit.json")
        cmd = [a.dtvr, "orbit", "--frames", str(a.frames), "--bricks", BRICKS.get(ranks, f"{ranks},1,1"),
               "--json", out] + quality_options(a, a.size)
        if ranks > 1:
            cmd = [a.mpiexec, "-np", str(ranks), "--oversubscribe", "-x", "POCL_MAX_PTHREAD_COUNT"] + cmd
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        seconds = time.monotonic() - t0
        with open(out) as f:
            summary = json.load(f)
    rows = summary["per_frame"]
    per_rank = [{"rank": r,
                 "resident_bytes": [row["process"][r]["resident_bytes"] for row in rows],
                 "open_fds": [row["process"][r]["open_fds"] for row in rows],
                 "peak_resident_bytes": rows[-1]["process"][r]["peak_resident_bytes"]}
                for r in range(len(rows[0]["process"]))]
    return {"ranks": ranks, "frames": a.frames, "size": a.size, "bricks": summary["bricks"],
            "seconds": seconds, "average_fps": summary["average_fps"], "per_rank": per_rank}


def orbit_verdicts(run, a):
    out = []
    frames = list(range(run["frames"]))
    base = min(50, run["frames"] - 1)
    for r in run["per_rank"]:
        rss, fds = r["resident_bytes"], r["open_fds"]
        out.append(verdict(f"orbit {run['ranks']} rank(s), rank {r['rank']}", rss[base], rss[-1], f"frame {base}",
                           second_half_slope(frames, rss), a.max_growth_per_frame, "frame", fds[0], fds[-1], a))
    return out


def verdict(name, rss_base, rss_end, base_name, growth, max_growth, unit, fds_start, fds_end, a):
    change = (rss_end - rss_base) / rss_base
    checks = {"resident": abs(change) <= a.tolerance, "growth": growth <= max_growth,
              "fds": fds_end == fds_start}
    text = (f"{name}: VmRSS {rss_base / MIB:.1f} MiB at {base_name}, {rss_end / MIB:.1f} MiB at the end "
            f"({100 * change:+.2f} %, limit {100 * a.tolerance:.0f} %); second half {growth / 1024:+.2f} KiB/{unit} "
            f"(limit {max_growth / 1024:.0f}); fds {fds_start} -> {fds_end}")
    return {"name": name, "resident_base": rss_base, "resident_end": rss_end, "resident_change": change,
            "growth_per_" + unit: growth, "fds_start": fds_start, "fds_end": fds_end, "checks": checks,
            "passed": all(checks.values()), "text": text}


# ---------------------------------------------------------------------------- view

class Traffic:
    """The requests of the view soak, in a fixed pseudo-random order (--seed)."""

    def __init__(self, server, seed):
        self.server = server
        self.random = random.Random(seed)
        scene = vh.get_json(server, "/api/scene")
        self.eye, self.target = scene["camera"]["eye"], scene["camera"]["target"]
        self.points = scene["transfer_function"]["points"]
        self.kept = None  # a kept-alive connection for some of the GETs
        self.counts = {}

    def camera_patch(self):
        angle = self.random.uniform(0, 2 * math.pi)
        dx, dy = self.eye[0] - self.target[0], self.eye[1] - self.target[1]
        radius = math.hypot(dx, dy)
        eye = [self.target[0] + radius * math.cos(angle), self.target[1] + radius * math.sin(angle), self.eye[2]]
        return {"camera": {"eye": eye}}

    def tf_patch(self):
        k = self.random.uniform(0.5, 1.0)
        return {"transfer_function": {"points": [p[:4] + [p[4] * k] for p in self.points]}}

    def kept_get(self, path):
        import http.client
        for attempt in range(2):
            if self.kept is None:
                self.kept = http.client.HTTPConnection(self.server.host, self.server.port, timeout=120)
            try:
                self.kept.request("GET", vh.with_token(path))
                r = self.kept.getresponse()
                return vh.Response(r.status, {}, r.read())
            except (OSError, http.client.HTTPException):
                self.kept.close()
                self.kept = None
                if attempt:
                    raise

    def websocket_session(self):
        with vh.WebSocket(self.server) as ws:
            assert ws.status == 101, f"WebSocket handshake: status {ws.status}"
            ws.next_of_type("scene")
            ws.send_json({"type": "patch", "patch": self.camera_patch(), "interactive": False, "t": 0})
            while ws.next_of_type("frame")[0]["quality"] != "full":
                pass
        return 200

    def one(self):
        """One request of the mix; returns (kind, status)."""
        x = self.random.random()
        if x < 0.20:
            return "GET /api/scene", vh.request(self.server, "GET", "/api/scene").status
        if x < 0.35:
            return "GET /api/scene (kept alive)", self.kept_get("/api/scene").status
        if x < 0.52:
            return "POST camera", vh.post_patch(self.server, self.camera_patch()).status
        if x < 0.62:
            return "POST transfer function", vh.post_patch(self.server, self.tf_patch()).status
        if x < 0.65:
            return "POST invalid", vh.post_patch(self.server, {"camera": {"fov_y_deg": -1}}).status
        if x < 0.87:
            return "GET /api/frame.png", vh.request(self.server, "GET", "/api/frame.png").status
        if x < 0.91:
            path = self.random.choice(["/api/info", "/api/histogram", "/"])
            return "GET " + path, vh.request(self.server, "GET", path).status
        if x < 0.93:
            return "GET (no token)", vh.request(self.server, "GET", "/api/scene", token=None).status
        return "WebSocket session", self.websocket_session()

    def run(self, i):
        kind, status = self.one()
        expected = {"POST invalid": 400, "GET (no token)": 401}.get(kind, 200)
        assert status == expected, f"request {i} ({kind}): status {status}, expected {expected}"
        self.counts[kind] = self.counts.get(kind, 0) + 1

    def close(self):
        if self.kept is not None:
            self.kept.close()
            self.kept = None


def settled_fds(pid, timeout_s=10, still_s=1.0):
    """The server's descriptors once it has closed the connections the client closed
    (it does so on its own thread, a little after the answer): the count once it has
    not changed for `still_s`."""
    end = time.monotonic() + timeout_s
    n, since = proc_fds(pid), time.monotonic()
    while time.monotonic() < end and time.monotonic() - since < still_s:
        time.sleep(0.05)
        m = proc_fds(pid)
        if m != n:
            n, since = m, time.monotonic()
    return n


def run_view(a):
    env = {"POCL_MAX_PTHREAD_COUNT": os.environ.get("POCL_MAX_PTHREAD_COUNT", "2")}
    with vh.ViewServer(a.dtvr, quality_options(a, a.view_size), env=env) as server:
        pid = server.process.pid
        traffic = Traffic(server, a.seed)
        assert vh.request(server, "GET", "/api/frame.png").status == 200  # warm-up: kernels, first frame
        fds_start = settled_fds(pid)
        samples = [(0, proc_resident(pid), fds_start)]
        t0 = time.monotonic()
        for i in range(1, a.requests + 1):
            traffic.run(i)
            if i % a.sample_every == 0 or i == a.requests:
                samples.append((i, proc_resident(pid), proc_fds(pid)))
        seconds = time.monotonic() - t0
        traffic.close()
        fds_end = settled_fds(pid)
        rss_end = proc_resident(pid)
        alive = server.alive()
    return {"requests": a.requests, "size": a.view_size, "seconds": seconds, "server_alive": alive,
            "counts": traffic.counts, "fds_start": fds_start, "fds_end": fds_end, "resident_end": rss_end,
            "samples": [{"request": i, "resident_bytes": r, "open_fds": f} for i, r, f in samples]}


def view_verdict(run, a):
    samples = run["samples"]
    base = min(samples, key=lambda s: abs(s["request"] - min(500, run["requests"] // 4)))
    xs = [s["request"] for s in samples]
    ys = [s["resident_bytes"] for s in samples]
    v = verdict("view, server process", base["resident_bytes"], run["resident_end"], f"request {base['request']}",
                second_half_slope(xs, ys), a.max_growth_per_request, "request", run["fds_start"], run["fds_end"], a)
    v["checks"]["alive"] = run["server_alive"]
    v["passed"] = all(v["checks"].values())
    return v


# ---------------------------------------------------------------------------- chart

def chart(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for run in result["orbit"]:
        for r in run["per_rank"]:
            ax1.plot([y / MIB for y in r["resident_bytes"]], lw=1,
                     label=f"{run['ranks']} rank(s): rank {r['rank']}")
    ax1.axvline(50, color="grey", ls=":", lw=1)
    ax1.set(xlabel="frame", ylabel="VmRSS (MiB)",
            title=f"dtvr orbit, default scene {result['orbit'][0]['size']}²" if result["orbit"] else "dtvr orbit")
    ax1.legend(fontsize=7)
    if result.get("view"):
        s = result["view"]["samples"]
        ax2.plot([x["request"] for x in s], [x["resident_bytes"] / MIB for x in s], "-", lw=1, label="VmRSS")
        ax2.axvline(min(500, result["view"]["requests"] // 4), color="grey", ls=":", lw=1)
        ax2.set(xlabel="request", ylabel="VmRSS (MiB)",
                title=f"dtvr view (1 process, {result['view']['size']}²), server")
        fd = ax2.twinx()
        fd.plot([x["request"] for x in s], [x["open_fds"] for x in s], color="tab:orange", lw=0.8, alpha=0.7)
        fd.set_ylabel("open fds (orange)")
    fig.suptitle(f"soak: load before {result['load_before']}, after {result['load_after']}", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


# ---------------------------------------------------------------------------- main

def arguments():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dtvr", default=os.path.join(ROOT, "build", "dtvr"))
    ap.add_argument("--mpiexec", default="mpirun")
    ap.add_argument("--frames", type=int, default=2000)
    ap.add_argument("--ranks", default="1,4", help="rank counts of the orbit ('' for none)")
    ap.add_argument("--size", type=int, default=128, help="orbit image side")
    ap.add_argument("--requests", type=int, default=10000, help="view requests (0: no view soak)")
    ap.add_argument("--view-size", type=int, default=64, help="view image side")
    ap.add_argument("--slice-spacing", type=float, default=2.0, help="world units (the default scene's voxel is 1)")
    ap.add_argument("--sample-every", type=int, default=25, help="requests between two samples of the server")
    ap.add_argument("--seed", type=int, default=14)
    ap.add_argument("--tolerance", type=float, default=0.05, help="end VmRSS against the baseline")
    ap.add_argument("--max-growth-per-frame", type=float, default=2 * 1024, help="bytes")
    ap.add_argument("--max-growth-per-request", type=float, default=1024, help="bytes")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "soak"), help="OUT.json, OUT.png")
    ap.add_argument("--check", action="store_true", help="exit 1 if a criterion fails")
    ap.add_argument("--retry-steps", action="store_true",
                    help="rerun an orbit once when it fails only by a one-off step (end over the baseline, "
                         "second-half slope within its limit); a leak, being a slope, fails both runs")
    return ap.parse_args()


def one_off_step(verdicts):
    """Whether every failed verdict failed by its end-against-baseline figure alone, with
    its second half flat: a step (a buffer or a library's arena that grew once), not a
    leak. CI's short soak saw one once (+27 MiB on rank 0 of 2, slope 0, 2026-12-22; not
    reproduced in 5 runs by hand): its cause is not known."""
    failed = [v for v in verdicts if not v["passed"]]
    return bool(failed) and all(v["checks"]["growth"] and v["checks"]["fds"] for v in failed)


def soak_orbit(a, ranks, result):
    """One orbit soak on `ranks` ranks (with --retry-steps, once more after a one-off step)."""
    run = run_orbit(a, ranks)
    verdicts = orbit_verdicts(run, a)
    print(f"orbit on {ranks} rank(s): {a.frames} frames in {run['seconds']:.0f} s", flush=True)
    if a.retry_steps and one_off_step(verdicts):
        for v in verdicts:
            if not v["passed"]:
                print("RETRY (one-off step, not a slope) " + v["text"], flush=True)
        result.setdefault("retried", []).append({"run": run, "verdicts": verdicts})
        return soak_orbit(argparse.Namespace(**dict(vars(a), retry_steps=False)), ranks, result)
    return run, verdicts


def main():
    a = arguments()
    result = {"machine": {"nproc": os.cpu_count(), "uname": " ".join(os.uname())}, "load_before": uptime(),
              "settings": {k: v for k, v in vars(a).items() if k not in ("dtvr", "mpiexec", "out")},
              "orbit": [], "view": None, "verdicts": []}
    for ranks in [int(x) for x in a.ranks.split(",") if x]:
        run, verdicts = soak_orbit(a, ranks, result)
        result["orbit"].append(run)
        result["verdicts"] += verdicts
    if a.requests:
        result["view"] = run_view(a)
        result["verdicts"].append(view_verdict(result["view"], a))
        print(f"view: {a.requests} requests in {result['view']['seconds']:.0f} s: {result['view']['counts']}",
              flush=True)
    result["load_after"] = uptime()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + ".json", "w") as f:
        json.dump(result, f, indent=1)
    try:
        chart(result, a.out + ".png")
    except ImportError:
        print("matplotlib missing: no chart", file=sys.stderr)
    for v in result["verdicts"]:
        print(("PASS " if v["passed"] else "FAIL ") + v["text"])
    print("load:", result["load_before"], "/", result["load_after"])
    failed = [v["name"] for v in result["verdicts"] if not v["passed"]]
    if failed:
        print(f"soak: {len(failed)} failed: {', '.join(failed)}")
    return 1 if failed and a.check else 0


if __name__ == "__main__":
    sys.exit(main())
