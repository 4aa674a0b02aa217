#!/usr/bin/env python3
"""The validation's measurements against both device models (docs/simulation.md#validation).

    /usr/bin/python3 bench/sim/compare_models.py [--validation bench/results/sim/validation.json]
        [--out bench/results/sim/validation_models.json]

For each row of validate.py's output and each of its two calibrations, simulates the same
frames again with the model of this session (per work-item + per sample + per launch,
the calibration's rates) and with the model before it (per work-item + per launch: each
kernel's work-items over its device time at view 0, what calibrate.py measured then, from
the same calibration renders), and writes per row and model the simulated / measured
frame and pass means and each frame's ratio, and the "shape": each frame's ratio over
frame 0's, which the level of the calibration (the machine's load at that moment) does
not change, so it isolates what the model says about the change of cost across the views.

--one-core A adds a third model, a what-if: the per-sample model on a host of one core
whose rates are A times the calibration's (A: how much faster one process alone runs its
kernels than each of two at once, measured separately; the calibration renders two at
once). With A = 2 it is the 2-core model wherever both cores are busy, and differs where
fewer ranks compute than there are cores (pass 1 of 2 ranks, 1 rank).
"""
import argparse
import json
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import validate  # noqa: E402

PASSES = [k for k, _ in validate.PASSES]


def platform(template, cal, counts0, model, path):
    """this_machine.xml with the calibration's loopback and one of the device models:
    ("per_sample", 1), ("per_item", 1) or ("per_sample", A) on one core at A times the rates."""
    d = cal["device"]
    kind, speedup = model
    dev = {"launch_us": d["launch_us"] / speedup}
    for k in ("eye", "light"):
        if kind == "per_sample":
            dev[k + "_items_per_s"] = speedup * d[k + "_items_per_s"]
            dev[k + "_samples_per_s"] = speedup * d[k + "_samples_per_s"]
        else:
            dev[k + "_items_per_s"], dev[k + "_samples_per_s"] = counts0[k + "_items"] / d[k + "_s"], 1e30
    validate.write_platform(template, dict(cal, device=dev), speedup != 1, path)


def summarize(m, sims):
    """Means of the two calibrations' simulations against the measurement."""
    s = {k: [(a + b) / 2 for a, b in zip(sims[0][k + "_per_frame"], sims[1][k + "_per_frame"])] for k in PASSES}
    ratio = {k: statistics.mean(s[k]) / statistics.mean(m[k + "_per_frame"]) for k in PASSES}
    per_frame = [b / a for a, b in zip(m["frame_ms_per_frame"], s["frame_ms"])]
    return {"ratio": ratio, "frame_ratio_per_frame": per_frame, "shape": [r / per_frame[0] for r in per_frame],
            "calibration_range": [statistics.mean(x["frame_ms_per_frame"]) / statistics.mean(m["frame_ms_per_frame"])
                                  for x in sims]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--validation", default="bench/results/sim/validation.json")
    ap.add_argument("--platform", default="bench/platforms/this_machine.xml")
    ap.add_argument("--out", default="bench/results/sim/validation_models.json")
    ap.add_argument("--one-core", type=float, default=0, help="also the one-core what-if at this speed-up")
    a = ap.parse_args()
    models = {"per_sample": ("per_sample", 1), "per_item": ("per_item", 1)}
    if a.one_core:
        models["one_core"] = ("per_sample", a.one_core)
    v = json.load(open(a.validation))
    counts0 = v["views"]["counts"][0]
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for row in v["rows"]:
            entry = {"ranks": row["ranks"], "uptime": [c["uptime"] for c in row["calibration"]]}
            for name, model in models.items():
                sims = []
                for i, cal in enumerate(row["calibration"]):
                    path = os.path.join(tmp, "p%d.xml" % i)
                    platform(a.platform, cal, counts0, model, path)
                    sims.append(validate.simulated(row["ranks"], v["frames"], v["compositing"], tmp, path))
                entry[name] = summarize(row["measured"], sims)
            out.append(entry)
            print(json.dumps({"ranks": entry["ranks"], **{n: {k: round(v, 2) for k, v in entry[n]["ratio"].items()}
                                                          for n in models}}), flush=True)
    json.dump({"validation": a.validation, "one_core_speedup": a.one_core, "rows": out}, open(a.out, "w"), indent=1)


if __name__ == "__main__":
    main()
