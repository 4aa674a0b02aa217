#!/usr/bin/env python3
"""CTest check of dtvr-sim (label sim): runs it under smpirun on a small platform and
asserts what must hold whatever the timings (docs/simulation.md#test).

    check_sim.py SMPIRUN DTVR_SIM MPIEXEC DTVR PLATFORM RANKS STRATEGY

- the bytes are what dtvr itself sends for the same split and frame: `MPIEXEC -np RANKS
  dtvr render --bricks RANKS,1,1 --wire dense --compositing STRATEGY --stats` (the same
  scene, image, light resolution and placement, one brick a rank) reports each rank's
  bytes sent and shadow-map bytes, which must equal the simulator's for that strategy,
  rank by rank (dense messages: the stand-in content does not change their size, only
  their rectangles do, and those come from the same frame plan); pass 1's bytes are the
  same for every strategy;
- pass 3's bytes are at most comm/partition.h's whole-image totals (the messages carry
  only what some framelet reaches): pipeline_bytes and direct_send_bytes (header, ring or
  direct exchange, gather), binary swap's header + one layer per fold + (m - 1) S + the
  gather of the m pieces;
- the samples the device model charges (bench/sim/slice_samples.h, counted from the slice
  polygons) are what dtvr render's kernels count for each rank (--stats "samples", with
  early termination off: the only part of the count that needs the voxels), within
  SAMPLE_TOLERANCE;
- each strategy takes its rounds plus the gather: N - 1 (pipeline), 1 (direct send),
  log2(m) (+1 with a fold; binary swap);
- the frame time is positive and is the sum of the pass times; the gather is part of
  pass 3; pass 1 sends maps when there are several bricks.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

W, H = 64, 48  # H divisible by 2, 3 and 4: equal strips, so the root's position does not matter
PIXEL = 16
# Geometric samples against the kernels' counters: pixel centres on a polygon's edge and
# float against double positions can go either way (at 2-4 ranks 0-2 samples of 2-6e5
# a rank, under 1e-5; before pass 1's receiver test was modelled, 2.3x on one rank).
SAMPLE_TOLERANCE = 1e-3


def strips(n):
    return [((k + 1) * H // n - k * H // n) * W * PIXEL for k in range(n)]


def whole_image_bytes(strategy, n):
    """What a strategy sends over the group when every layer covers the whole image: the
    most it can send (binary swap's gather: all m pieces when the root was folded away)."""
    header = 28 * n * (n - 1)  # 7 int32 a peer (comm/compositing.cpp Header); direct send carries it in its pieces
    s = strips(n)
    if strategy == "pipeline":
        ring = sum((n - 1 if k == 0 else n + k - 2) * s[k] for k in range(n))
        return header + ring + sum(s) - s[0]
    if strategy == "direct":
        return header + (n - 1) * sum(s) + sum(s) - s[0]
    m = 1 << int(math.log2(n))
    whole = W * H * PIXEL
    return header + (n - m) * whole + (m - 1) * whole + whole


def dtvr_counts(mpiexec, dtvr, ranks, strategy, tmp):
    """Per rank, (bytes sent, shadow-map bytes sent) and samples in one frame of dtvr render
    under MPI (early termination off: the samples then depend on the geometry alone, and
    dense messages on the rectangles alone)."""
    stats = os.path.join(tmp, "stats.json")
    cmd = [mpiexec, "-np", str(ranks), dtvr, "render", "--bricks", "%d,1,1" % ranks, "--skip-empty", "off",
           "--calibrate", "off", "--early-termination", "off", "--wire", "dense", "--compositing", strategy, "--size", "%dx%d" % (W, H),
           "--light-resolution", "64", "--out", os.path.join(tmp, "x.exr"), "--stats", stats]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if run.returncode != 0:
        fail("%s exited %d: %s" % (" ".join(cmd), run.returncode, run.stderr[-2000:]))
    rows = json.load(open(stats))["bytes_sent_per_rank"]
    return [(r["bytes_sent"], r["shadow_bytes_sent"]) for r in rows], [r["samples"] for r in rows]


def check_samples(result, real):
    """The model's samples per rank against the kernels' counts."""
    model = [e + l for e, l in zip(result["eye_samples_per_rank"], result["light_samples_per_rank"])]
    for rank, (m, r) in enumerate(zip(model, real)):
        if not r > 0 or abs(m - r) > SAMPLE_TOLERANCE * r:
            fail("rank %d: the model counts %d samples, dtvr render's kernels %d" % (rank, m, r))
    print("check_sim: samples per rank %s, dtvr render counts %s (worst %.4f%%)" % (
        model, real, 100 * max(abs(m - r) / r for m, r in zip(model, real))))


def fail(msg):
    print("check_sim: FAIL: " + msg)
    sys.exit(1)


def main():
    smpirun, sim, mpiexec, dtvr, platform = sys.argv[1:6]
    ranks, strategy = int(sys.argv[6]), sys.argv[7]
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sim.json")
        cmd = [smpirun, "-np", str(ranks), "-platform", platform, sim, "--compositing", "all", "--wire", "dense",
               "--size", "%dx%d" % (W, H), "--light-resolution", "64", "--bricks", "%d,1,1" % ranks,
               "--frames", "1", "--json", out]
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        if run.returncode != 0:
            fail("smpirun exited %d: %s" % (run.returncode, run.stderr[-2000:]))
        report = json.load(open(out))
        real, real_samples = dtvr_counts(mpiexec, dtvr, ranks, strategy, tmp)
    first = report["results"][0]
    check_samples(first, real_samples)
    for r in report["results"]:
        name = r["strategy"]
        got = sum(r["pass3_bytes_per_rank"])
        maps = sum(r["pass1_bytes_per_rank"])
        if r["pass1_bytes_per_rank"] != first["pass1_bytes_per_rank"]:
            fail("%s: pass 1 sent %s bytes per rank, %s: %s" % (name, r["pass1_bytes_per_rank"], first["strategy"],
                                                               first["pass1_bytes_per_rank"]))
        if name == strategy:
            sim_bytes = list(zip(r["bytes_per_rank"], r["pass1_bytes_per_rank"]))
            if sim_bytes != real:
                fail("%s: (bytes, shadow-map bytes) per rank %s, dtvr render sends %s" % (name, sim_bytes, real))
            print("check_sim: %s: bytes per rank as dtvr render sends them: %s" % (name, sim_bytes))
        if not 0 < got <= whole_image_bytes(name, ranks):
            fail("%s: pass 3 sent %d bytes, more than whole layers would (%d)" % (name, got, whole_image_bytes(name, ranks)))
        parts = r["pass1_ms"] + r["pass2_ms"] + r["pass3_ms"]
        if not r["frame_ms"] > 0 or abs(parts - r["frame_ms"]) > 1e-6 * r["frame_ms"]:
            fail("%s: frame %.6f ms but passes sum to %.6f" % (name, r["frame_ms"], parts))
        if not 0 < r["gather_ms"] <= r["pass3_ms"]:
            fail("%s: gather %.6f ms outside pass 3's %.6f" % (name, r["gather_ms"], r["pass3_ms"]))
        if ranks > 1 and (sum(r["pass1_messages_per_rank"]) < 1 or maps < 1):
            fail("%s: no shadow map sent between %d bricks" % (name, ranks))
        m = 1 << int(math.log2(ranks))
        rounds = {"pipeline": ranks - 1, "direct": 1, "binary-swap": int(math.log2(m)) + (ranks > m), "root": 0}[name]
        if max(r["composite_steps_per_rank"]) != rounds + 1:
            fail("%s: %g steps, expected %d rounds and the gather" % (name, max(r["composite_steps_per_rank"]), rounds))
        print("check_sim: %s: %d + %d bytes, frame %.3f ms (pass 1 %.3f, 2 %.3f, 3 %.3f)" % (
            name, maps, got, r["frame_ms"], r["pass1_ms"], r["pass2_ms"], r["pass3_ms"]))
    print("check_sim: ok")


if __name__ == "__main__":
    main()
