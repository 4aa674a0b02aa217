#!/usr/bin/env python3
"""Checks that every #include of host/ and comm/ follows the layer arrows of
CMakeLists.txt: a file may include its own layer and the layers below it, never one
above (core <- io <- cl <- comm <- slicing <- methods <- view <- cli). Run by CTest; prints each
include that points the wrong way and exits 1."""
import os
import re
import sys

LAYERS = ["host/core", "host/io", "host/cl", "comm", "host/slicing", "host/methods", "host/view", "host/cli"]


def layer_of(path):
    for i, layer in enumerate(LAYERS):
        if path.startswith(layer + "/"):
            return i
    return None


def main(root):
    bad = []
    for layer in LAYERS:
        for dirpath, _, files in os.walk(os.path.join(root, layer)):
            for name in files:
                if not name.endswith((".h", ".cpp")):
                    continue
                rel = os.path.relpath(os.path.join(dirpath, name), root)
                own = layer_of(rel)
                with open(os.path.join(root, rel), encoding="utf-8") as f:
                    for n, line in enumerate(f, 1):
                        m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
                        if not m:
                            continue
                        target = m.group(1)
                        other = layer_of(target)
                        if other is None and not target.startswith("kernels/"):
                            bad.append(f"{rel}:{n}: include \"{target}\" is not from the repository root")
                        elif other is not None and other > own:
                            bad.append(f"{rel}:{n}: {LAYERS[own]} includes {target} of the higher layer {LAYERS[other]}")
    for b in bad:
        print(b)
    print(f"{len(bad)} include(s) against the layer order")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")))
