#!/usr/bin/env python3
"""Chart of dtvr-hdf5-isolation-bench's JSON: median ms of each way to read, in this
process (before issue #14) and in a child process, per file layout.
  hdf5_isolation_chart.py RESULT.json OUT.png"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    r = json.load(open(path))
    files = [k for k in ("contiguous", "chunked_gzip_shuffle_64") if k in r]
    reads = [("whole", "whole volume (load_hdf5)"), ("bricks", "8 bricks of 128^3 (open_hdf5)")]
    fig, axes = plt.subplots(1, len(files), figsize=(5 * len(files), 4))
    for ax, f in zip(axes, files):
        ms = r[f]["median_ms"]
        xs = range(len(reads))
        before = [ms[f"{k}_in_process"] for k, _ in reads]
        after = [ms[f"{k}_isolated"] for k, _ in reads]
        ax.bar([x - 0.2 for x in xs], before, 0.4, label="in this process (before)")
        ax.bar([x + 0.2 for x in xs], after, 0.4, label="child process (now)")
        for x, b, a in zip(xs, before, after):
            ax.text(x + 0.2, a, f"{a / b:.2f}x", ha="center", va="bottom")
        ax.set_xticks(list(xs))
        ax.set_xticklabels([label for _, label in reads], fontsize=8)
        ax.set_ylabel("median ms")
        ax.set_title(f"{r['edge']}^3 {r['type']}, {f} ({r[f]['file_bytes'] / 2**20:.0f} MiB)", fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle(f"HDF5 read in a child process, {r['reps']} interleaved reps; load {r.get('load', '?')}", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
