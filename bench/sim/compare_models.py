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
"""
import argparse
import json
import os
import re
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import validate  # noqa: E402

PASSES = [k for k, _ in validate.PASSES]


def platform(template, cal, counts0, per_sample, path):
    """this_machine.xml with the calibration's loopback and one of the two device models."""
    d = cal["device"]
    props = {"launch-us": d["launch_us"]}
    for k in ("eye", "light"):
        if per_sample:
            props[k + "-items-per-s"], props[k + "-samples-per-s"] = d[k + "_items_per_s"], d[k + "_samples_per_s"]
        else:
            props[k + "-items-per-s"], props[k + "-samples-per-s"] = counts0[k + "_items"] / d[k + "_s"], 1e30
    text = open(template).read()
    for prop, value in props.items():
        text = re.sub(r'(id="dtvr/%s" value=")[^"]*' % prop, r"\g<1>%.4g" % value, text)
    text = re.sub(r'(<link id="loopback" bandwidth=")[^"]*(" latency=")[^"]*',
                  r"\g<1>%.3gGBps\g<2>%.4gus" % (cal["loopback_GBps"], cal["loopback_latency_us"]), text)
    open(path, "w").write(text)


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
    a = ap.parse_args()
    v = json.load(open(a.validation))
    counts0 = v["views"]["counts"][0]
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for row in v["rows"]:
            entry = {"ranks": row["ranks"], "uptime": [c["uptime"] for c in row["calibration"]]}
            for name, per_sample in (("per_sample", True), ("per_item", False)):
                sims = []
                for i, cal in enumerate(row["calibration"]):
                    path = os.path.join(tmp, "p%d.xml" % i)
                    platform(a.platform, cal, counts0, per_sample, path)
                    sims.append(validate.simulated(row["ranks"], v["frames"], v["compositing"], tmp, path))
                entry[name] = summarize(row["measured"], sims)
            out.append(entry)
            print(json.dumps({"ranks": entry["ranks"], **{n: {"frame": round(entry[n]["ratio"]["frame_ms"], 3),
                                                              "shape": [round(x, 2) for x in entry[n]["shape"]]}
                                                          for n in ("per_sample", "per_item")}}), flush=True)
    json.dump({"validation": a.validation, "rows": out}, open(a.out, "w"), indent=1)


if __name__ == "__main__":
    main()
