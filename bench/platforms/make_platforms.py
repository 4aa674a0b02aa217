#!/usr/bin/env python3
"""Writes the GPU-cluster platforms of dtvr-sim (docs/simulation.md#platforms).

    python3 bench/platforms/make_platforms.py        # writes bench/platforms/gpu_*.xml and .hosts
    python3 bench/platforms/make_platforms.py --split-from bench/results/sim/calibration.json
                                                     # also gpu_*_split.xml (a what-if)

Two fat trees of 1024 nodes (32 leaf switches of 32 nodes, 32 spine switches, full
bisection), one GPU per node, which differ only in their links:
  gpu_ib100: 100 Gb/s InfiniBand, 0.4 us a link (about 1.6 us node to node across a spine);
  gpu_25gbe: 25 Gb/s Ethernet, 5 us a link (about 20 us across a spine: a TCP stack's).
A run of N < 1024 ranks takes the first N hosts of the .hosts file (whole leaf switches).
The GPU's speed is an assumption (no GPU was measured for dtvr): GPU_ITEMS_PER_S work-items
a second for each slice kernel and GPU_LAUNCH_US per launch. Host code (compositing on
the host backend, wire encoding) runs at this machine's per-core speed (1 Gf = what
SMPI measures here, smpi/host-speed).

--split-from CALIBRATION: the what-if of docs/simulation.md#what-the-sample-count-changes:
also gpu_*_split.xml, whose kernels cost per work-item and per sample in the ratio this
machine's calibration measured (calibrate.py item_per_sample_cost), at the speed that
makes the default scene's view 0 on 2 bricks (the calibration's counts) cost what
GPU_ITEMS_PER_S says: samples/s = GPU_ITEMS_PER_S (r I0 + S0) / I0, items/s = samples/s / r.
"""
import argparse
import json
import os

GPU_ITEMS_PER_S = 1e10
GPU_LAUNCH_US = 5.0
NODES = 1024
FAT_TREE = "2;32,32;1,32;1,1"
NETWORKS = {"gpu_ib100": ("12.5GBps", "0.4us"), "gpu_25gbe": ("3.125GBps", "5us")}

TEMPLATE = """<?xml version='1.0'?>
<!DOCTYPE platform SYSTEM "https://simgrid.org/simgrid.dtd">
<!-- Written by bench/platforms/make_platforms.py; see docs/simulation.md. -->
<platform version="4.1">
  <config>
    <prop id="smpi/host-speed" value="1Gf"/>
    <prop id="smpi/test" value="0"/>
  </config>
  <zone id="world" routing="Full">
    <cluster id="{name}" prefix="node-" suffix="" radical="0-{last}" speed="1Gf" bw="{bw}" lat="{lat}"
             topology="FAT_TREE" topo_parameters="{tree}" loopback_bw="100GBps" loopback_lat="0.1us">
      <prop id="dtvr/eye-items-per-s" value="{eye_items:g}"/>
      <prop id="dtvr/light-items-per-s" value="{light_items:g}"/>
      <prop id="dtvr/launch-us" value="{launch:g}"/>{samples}
    </cluster>
  </zone>
</platform>
"""


SAMPLE_PROPS = """
      <prop id="dtvr/eye-samples-per-s" value="{eye:g}"/>
      <prop id="dtvr/light-samples-per-s" value="{light:g}"/>"""


def split_rates(calibration):
    """Per kernel (items/s, samples/s) of the --split-from what-if."""
    views = json.load(open(calibration))["views"]
    out = {}
    for k in ("eye", "light"):
        r, c = views["item_per_sample_cost"][k], views["counts"][0]
        samples = GPU_ITEMS_PER_S * (r * c[k + "_items"] + c[k + "_samples"]) / c[k + "_items"]
        out[k] = (samples / r, samples)
    return out


def write(path, name, bw, lat, eye_items, light_items, samples=""):
    with open(path, "w") as f:
        f.write(TEMPLATE.format(name=name, last=NODES - 1, bw=bw, lat=lat, tree=FAT_TREE, eye_items=eye_items,
                                light_items=light_items, launch=GPU_LAUNCH_US, samples=samples))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--split-from", help="calibration.json: also write the gpu_*_split.xml what-if")
    a = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    for name, (bw, lat) in NETWORKS.items():
        write(os.path.join(here, name + ".xml"), name, bw, lat, GPU_ITEMS_PER_S, GPU_ITEMS_PER_S)
        if a.split_from:
            r = split_rates(a.split_from)
            write(os.path.join(here, name + "_split.xml"), name, bw, lat, r["eye"][0], r["light"][0],
                  SAMPLE_PROPS.format(eye=r["eye"][1], light=r["light"][1]))
    with open(os.path.join(here, "gpu.hosts"), "w") as f:
        f.write("".join("node-%d\n" % i for i in range(NODES)))


if __name__ == "__main__":
    main()
