#!/usr/bin/env python3
"""How much faster one process runs its kernels alone than each of two at once
(docs/simulation.md#this-machine): view-0 renders of the default scene on 2 bricks
(calibrate.py's), one process alone, then two at once, --rounds times in turn; per round
the kernels' device time (eye + light) of the pair's mean over the one alone's.

    /usr/bin/python3 bench/sim/alone_pair.py [--rounds 3] [--out bench/results/sim/alone_pair.json]
"""
import argparse
import json
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import calibrate  # noqa: E402


def kernel_s(stats):
    t = calibrate.kernel_times(stats)
    return t["eye_s"] + t["light_s"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dtvr", default="build/dtvr")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default="bench/results/sim/alone_pair.json")
    a = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.rounds):
            alone = kernel_s(calibrate.render_stats(a.dtvr, tmp, (None,))[0])
            pair = statistics.mean(kernel_s(s) for s in calibrate.render_stats(a.dtvr, tmp))
            rows.append({"alone_s": alone, "pair_s": pair, "pair_over_alone": pair / alone, "uptime": calibrate.uptime()})
            print(json.dumps(rows[-1]), flush=True)
    result = {"rows": rows, "median_pair_over_alone": statistics.median(r["pair_over_alone"] for r in rows)}
    json.dump(result, open(a.out, "w"), indent=1)
    print("median pair / alone: %.2f" % result["median_pair_over_alone"])


if __name__ == "__main__":
    main()
