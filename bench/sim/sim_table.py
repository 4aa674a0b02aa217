#!/usr/bin/env python3
"""Markdown tables of the dtvr-sim predictions (docs/simulation.md#predictions).

    python3 bench/sim/sim_table.py [--in bench/results/sim/predictions.json]

Per network and volume: nodes; each strategy's pass 3 (the only pass the strategy changes;
passes 1 and 2 differ between the strategies' runs only by the noise of the measured host
code) and the winner by it; the winner's frame and passes, pass 1's share, the slowest
rank's modelled device time in pass 1 and bytes per node (mean over nodes).
"""
import argparse
import json
import statistics


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="inp", default="bench/results/sim/predictions.json")
    a = ap.parse_args()
    runs = [r for r in json.load(open(a.inp))["runs"] if "report" in r]
    print("| network | volume | nodes | pass 3 ms: pipeline / direct / binary swap | best | frame ms (fps) | pass 1 / 2 / 3 (gather) ms | pass 1 share | pass 1 device ms (slowest rank) | MB sent / node (pass 1, pass 3) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(runs, key=lambda r: (r["network"], r["volume"], r["nodes"])):
        res = {x["strategy"]: x for x in r["report"]["results"]}
        best = min(res.values(), key=lambda x: x["pass3_ms"])
        mb = statistics.mean(best["bytes_per_rank"]) / 1e6
        p1 = statistics.mean(best["pass1_bytes_per_rank"]) / 1e6
        p3 = statistics.mean(best["pass3_bytes_per_rank"]) / 1e6
        dev1 = max(d - d2 for d, d2 in zip(best["device_ms_per_rank"], best["pass2_device_ms_per_rank"]))
        print("| %s | %d³ | %d | %.1f / %.1f / %.1f | %s | %.0f (%.1f) | %.0f / %.0f / %.1f (%.1f) | %.0f%% | %.0f | %.2f (%.2f, %.2f) |" % (
            r["network"], r["volume"], r["nodes"], res["pipeline"]["pass3_ms"], res["direct"]["pass3_ms"],
            res["binary-swap"]["pass3_ms"], best["strategy"], best["frame_ms"], 1000 / best["frame_ms"], best["pass1_ms"],
            best["pass2_ms"], best["pass3_ms"], best["gather_ms"], 100 * best["pass1_ms"] / best["frame_ms"], dev1, mb, p1, p3))


if __name__ == "__main__":
    main()
