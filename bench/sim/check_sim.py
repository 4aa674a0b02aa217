#!/usr/bin/env python3
"""CTest check of dtvr-sim (label sim): runs it under smpirun on a small platform and
asserts what must hold whatever the timings (docs/simulation.md#test).

    check_sim.py SMPIRUN DTVR_SIM PLATFORM RANKS

- pass 3's bytes over the group equal comm/partition.h's formulas with dense messages:
  pipeline_bytes and direct_send_bytes (header, ring or direct exchange, gather), and
  binary swap's header + one layer per fold + (m - 1) S + the gather of the m pieces but
  the root's (all m when the root was folded away);
- binary swap takes log2(n) rounds plus the gather (the steps dtvr counts);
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


def strips(n):
    return [((k + 1) * H // n - k * H // n) * W * PIXEL for k in range(n)]


def expected_bytes(strategy, n):
    """The totals a strategy may send; binary swap's gather depends on whether the root
    kept a piece or was folded away (n not a power of two), so it has two."""
    header = 28 * n * (n - 1)  # 7 int32 a peer (comm/compositing.cpp Header); direct send carries it in its pieces
    s = strips(n)
    if strategy == "pipeline":
        ring = sum((n - 1 if k == 0 else n + k - 2) * s[k] for k in range(n))
        return {header + ring + sum(s) - s[0]}
    if strategy == "direct":
        return {header + (n - 1) * sum(s) + sum(s) - s[0]}
    m = 1 << int(math.log2(n))
    whole = W * H * PIXEL
    rounds = header + (n - m) * whole + (m - 1) * whole
    return {rounds + (m - 1) * whole // m} | ({rounds + whole} if n > m else set())


def fail(msg):
    print("check_sim: FAIL: " + msg)
    sys.exit(1)


def main():
    smpirun, sim, platform, ranks = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sim.json")
        cmd = [smpirun, "-np", str(ranks), "-platform", platform, sim, "--compositing", "all", "--wire", "dense",
               "--size", "%dx%d" % (W, H), "--light-resolution", "64", "--bricks", "%d,1,1" % ranks,
               "--frames", "2", "--json", out]
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        if run.returncode != 0:
            fail("smpirun exited %d: %s" % (run.returncode, run.stderr[-2000:]))
        report = json.load(open(out))
    for r in report["results"]:
        name = r["strategy"]
        got = sum(r["pass3_bytes_per_rank"])
        want = expected_bytes(name, ranks)
        if got not in want:
            fail("%s: pass 3 sent %d bytes over the group, partition.h says %s" % (name, got, sorted(want)))
        parts = r["pass1_ms"] + r["pass2_ms"] + r["pass3_ms"]
        if not r["frame_ms"] > 0 or abs(parts - r["frame_ms"]) > 1e-6 * r["frame_ms"]:
            fail("%s: frame %.6f ms but passes sum to %.6f" % (name, r["frame_ms"], parts))
        if not 0 < r["gather_ms"] <= r["pass3_ms"]:
            fail("%s: gather %.6f ms outside pass 3's %.6f" % (name, r["gather_ms"], r["pass3_ms"]))
        if ranks > 1 and sum(r["pass1_messages_per_rank"]) < 1:
            fail("%s: no shadow map sent between %d bricks" % (name, ranks))
        print("check_sim: %s: %d bytes as predicted, frame %.3f ms" % (name, got, r["frame_ms"]))
        m = 1 << int(math.log2(ranks))
        rounds = {"pipeline": ranks - 1, "direct": 1, "binary-swap": int(math.log2(m)) + (ranks > m)}[name]
        if max(r["composite_steps_per_rank"]) != rounds + 1:
            fail("%s: %g steps, expected %d rounds and the gather" % (name, max(r["composite_steps_per_rank"]), rounds))
    print("check_sim: ok")


if __name__ == "__main__":
    main()
