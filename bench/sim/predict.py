#!/usr/bin/env python3
"""dtvr-sim on the GPU-cluster platforms (docs/simulation.md#predictions).

    python3 bench/sim/predict.py [--nodes 16,64,256,1024] [--volumes 512,1024,2048,4096]
        [--networks gpu_ib100,gpu_25gbe] [--size 512x512] [--out bench/results/sim/predictions.json]

Each (network, nodes, volume) is one smpirun of every compositing strategy (--compositing
all) on the default scene's object scanned at volume^3 voxels (a stand-in volume: every
brick visible), one brick per node, the default light resolution, dense or sparse wire
(--wire). Runs without privatization (the ranks share the job and the frame plans; see
bench/sim/sim_job.h) and with each run bounded by --timeout seconds; a run that fails or
times out is recorded as such. Results are appended as they come, so a cut sweep keeps
what it has. --no-host-time leaves out the CPU time of dtvr's host code (which SMPI
otherwise measures as it runs here, on a loaded VM: noisy by tens of ms a pass at 64
ranks), so that the frame is the device model and the network alone. --maps-per-sweep K
models pass-1 sweeps that make K maps each instead of the kernel's 8 (a what-if; write
those runs to their own --out).
"""
import argparse
import json
import os
import resource
import signal
import subprocess
import tempfile
import time


def run_one(net, nodes, volume, a, tmp):
    out = os.path.join(tmp, "sim.json")
    cmd = ["smpirun", "-no-privatize", "-np", str(nodes), "-platform", "bench/platforms/%s.xml" % net,
           "-hostfile", "bench/platforms/gpu.hosts"]
    if a.no_host_time:
        cmd.append("--cfg=smpi/simulate-computation:no")
    cmd += [a.sim, "--compositing", a.compositing,
           "--size", a.size, "--volume-dims", "%d,%d,%d" % (volume, volume, volume), "--wire", a.wire,
           "--frames", str(a.frames), "--json", out]
    if a.maps_per_sweep:
        cmd += ["--maps-per-sweep", str(a.maps_per_sweep)]
    start = time.time()
    # A session of its own, so that a time-out ends smpirun's simulator (smpimain) too, not
    # only the smpirun script (which left the simulator running on).
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=a.timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        return {"network": net, "nodes": nodes, "volume": volume, "failed": "timed out after %d s" % a.timeout}
    if proc.returncode != 0:
        return {"network": net, "nodes": nodes, "volume": volume,
                "failed": "exit %d: %s" % (proc.returncode, err.decode(errors="replace")[-300:])}
    report = json.load(open(out))
    peak_mib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {"network": net, "nodes": nodes, "volume": volume, "wall_s": time.time() - start,
            "peak_rss_mib_so_far": peak_mib, "report": report}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", default="16,64,256,1024")
    ap.add_argument("--sim", default="build/bench/dtvr-sim")
    ap.add_argument("--volumes", default="512,1024,2048,4096")
    ap.add_argument("--networks", default="gpu_ib100,gpu_25gbe")
    ap.add_argument("--size", default="512x512")
    ap.add_argument("--wire", default="sparse")
    ap.add_argument("--frames", type=int, default=1)
    ap.add_argument("--timeout", type=int, default=900)
    ap.add_argument("--out", default="bench/results/sim/predictions.json")
    ap.add_argument("--compositing", default="all", help="the strategies to run (dtvr-sim --compositing)")
    ap.add_argument("--maps-per-sweep", type=int, default=0,
                    help="what-if: pass-1 maps one sweep makes (default: the kernel's DTVR_MAX_RECEIVERS)")
    ap.add_argument("--no-host-time", action="store_true",
                    help="charge no host code to the frame (smpi/simulate-computation:no): device model and network only")
    a = ap.parse_args()
    rows = json.load(open(a.out))["runs"] if os.path.exists(a.out) else []
    done = {(r["network"], r["nodes"], r["volume"], r.get("size"), r.get("wire")) for r in rows if "report" in r}
    with tempfile.TemporaryDirectory() as tmp:
        for nodes in [int(x) for x in a.nodes.split(",")]:
            for net in a.networks.split(","):
                for volume in [int(x) for x in a.volumes.split(",")]:
                    if (net, nodes, volume, a.size, a.wire) in done:
                        continue
                    row = run_one(net, nodes, volume, a, tmp)
                    row.update({"size": a.size, "wire": a.wire,
                                "uptime": subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()})
                    rows.append(row)
                    os.makedirs(os.path.dirname(a.out), exist_ok=True)
                    with open(a.out, "w") as f:
                        json.dump({"runs": rows}, f, indent=1)
                    best = min(row["report"]["results"], key=lambda r: r["frame_ms"]) if "report" in row else None
                    print(net, nodes, volume, "%.0f s" % row.get("wall_s", -1),
                          best and (best["strategy"], round(best["frame_ms"], 2)), row.get("failed", ""), flush=True)


if __name__ == "__main__":
    main()
