#!/usr/bin/env python3
"""Markdown tables of the dtvr-sim predictions (docs/simulation.md#predictions).

    python3 bench/sim/sim_table.py [--in bench/results/sim/predictions.json]
        [--before bench/results/sim/predictions_sweep_per_receiver.json]

Per network and volume: nodes; each strategy's pass 3 (the only pass the strategy changes;
passes 1 and 2 differ between the strategies' runs only by the noise of the measured host
code) and the winner by it; the winner's frame and passes, pass 1's share, the slowest
rank's modelled device time in pass 1 and bytes per node (mean over nodes). With --before,
a second table: per network, volume and nodes present in both files, the best strategy's
pass 1 and frame before and now, and pass 1's share of the frame in each.
"""
import argparse
import json
import statistics


def best_runs(path):
    out = {}
    for r in json.load(open(path))["runs"]:
        if "report" in r:
            out[(r["network"], r["volume"], r["nodes"])] = min(r["report"]["results"], key=lambda x: x["frame_ms"])
    return out


def before_after(before_path, now_path):
    before, now = best_runs(before_path), best_runs(now_path)
    print()
    print("| network | volume | nodes | pass 1 ms before / now | frame ms before / now | pass 1 share before / now |")
    print("|---|---|---|---|---|---|")
    for key in sorted(set(before) & set(now)):
        b, n = before[key], now[key]
        print("| %s | %d³ | %d | %.0f / %.0f | %.0f / %.0f | %.0f%% / %.0f%% |" % (
            key[0], key[1], key[2], b["pass1_ms"], n["pass1_ms"], b["frame_ms"], n["frame_ms"],
            100 * b["pass1_ms"] / b["frame_ms"], 100 * n["pass1_ms"] / n["frame_ms"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--in", dest="inp", default="bench/results/sim/predictions.json")
    ap.add_argument("--before", default=None)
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
        by_strategy = " / ".join("%.1f" % res[k]["pass3_ms"] if k in res else "–" for k in ("pipeline", "direct", "binary-swap"))
        print("| %s | %d³ | %d | %s | %s | %.0f (%.1f) | %.0f / %.0f / %.1f (%.1f) | %.0f%% | %.0f | %.2f (%.2f, %.2f) |" % (
            r["network"], r["volume"], r["nodes"], by_strategy, best["strategy"], best["frame_ms"], 1000 / best["frame_ms"], best["pass1_ms"],
            best["pass2_ms"], best["pass3_ms"], best["gather_ms"], 100 * best["pass1_ms"] / best["frame_ms"], dev1, mb, p1, p3))
    if a.before:
        before_after(a.before, a.inp)


if __name__ == "__main__":
    main()
