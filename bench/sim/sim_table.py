#!/usr/bin/env python3
"""Markdown tables of the dtvr-sim predictions (docs/simulation.md#predictions).

    python3 bench/sim/sim_table.py [--in bench/results/sim/predictions.json]

Per network and volume: nodes, each strategy's frame time, the winner, pass 1's share of
the winner's frame, pass times and bytes per node (mean over nodes).
"""
import argparse
import json
import statistics


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="inp", default="bench/results/sim/predictions.json")
    a = ap.parse_args()
    runs = [r for r in json.load(open(a.inp))["runs"] if "report" in r]
    print("| network | volume | nodes | pipeline ms | direct ms | binary swap ms | best | fps | pass 1 / 2 / 3 (gather) ms | pass 1 share | MB sent / node (pass 1, pass 3) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(runs, key=lambda r: (r["network"], r["volume"], r["nodes"])):
        res = {x["strategy"]: x for x in r["report"]["results"]}
        best = min(res.values(), key=lambda x: x["frame_ms"])
        mb = statistics.mean(best["bytes_per_rank"]) / 1e6
        p1 = statistics.mean(best["pass1_bytes_per_rank"]) / 1e6
        p3 = statistics.mean(best["pass3_bytes_per_rank"]) / 1e6
        print("| %s | %d³ | %d | %.1f | %.1f | %.1f | %s | %.1f | %.1f / %.1f / %.1f (%.1f) | %.0f%% | %.2f (%.2f, %.2f) |" % (
            r["network"], r["volume"], r["nodes"], res["pipeline"]["frame_ms"], res["direct"]["frame_ms"],
            res["binary-swap"]["frame_ms"], best["strategy"], 1000 / best["frame_ms"], best["pass1_ms"], best["pass2_ms"],
            best["pass3_ms"], best["gather_ms"], 100 * best["pass1_ms"] / best["frame_ms"], mb, p1, p3))


if __name__ == "__main__":
    main()
