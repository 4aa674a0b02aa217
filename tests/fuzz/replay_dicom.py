#!/usr/bin/env python3
"""Replays fuzz_volume's DICOM inputs through `dtvr info` (tests/fuzz/fuzz_volume.cpp lays
out the bytes: mode 6 is one slice, mode 7 two, after a 2-byte length). Each input once
made GDCM abort dtvr on one of its assertions (docs/reliability.md); each must now end
with exit status 1 and exactly one line on stderr, `dtvr: error: ...`, and no signal.
  replay_dicom.py DTVR INPUT_DIR..."""
import os
import subprocess
import sys
import tempfile


def write_series(data, folder):
    """The series folder fuzz_volume writes for `data` (its write_series)."""
    mode, rest = data[0] % 8, data[1:]
    if mode not in (6, 7):
        raise ValueError(f"mode {mode} is not a DICOM mode")
    slices = [rest]
    if mode == 7:
        first = rest
        if len(rest) >= 2:
            n = min(len(rest) - 2, rest[0] | rest[1] << 8)
            first = rest[2:]
        else:
            n = len(rest)
        slices = [first[:n], first[n:]]
    for name, body in zip(("a.dcm", "b.dcm"), slices):
        with open(os.path.join(folder, name), "wb") as f:
            f.write(body)


def check(dtvr, path):
    """'' when the input ends cleanly, else what is wrong."""
    with tempfile.TemporaryDirectory() as tmp:
        with open(path, "rb") as f:
            write_series(f.read(), tmp)
        run = subprocess.run([dtvr, "info", tmp], capture_output=True, text=True, errors="replace", timeout=60)
    lines = run.stderr.splitlines()
    if run.returncode < 0:
        return f"killed by signal {-run.returncode}: {run.stderr.strip()[-300:]}"
    if run.returncode != 1:
        return f"exit status {run.returncode} (expected 1: an error)"
    if len(lines) != 1 or not lines[0].startswith("dtvr: error: "):
        return f"{len(lines)} lines on stderr, expected one 'dtvr: error:' line: {run.stderr.strip()[-300:]}"
    return ""


def main():
    dtvr, folders = sys.argv[1], sys.argv[2:]
    inputs = sorted(os.path.join(d, n) for d in folders for n in os.listdir(d))
    failed = 0
    for path in inputs:
        why = check(dtvr, path)
        if why:
            failed += 1
            print(f"FAILED {os.path.basename(path)}: {why}")
    print(f"{len(inputs) - failed} passed, {failed} failed")
    return 1 if failed or not inputs else 0


if __name__ == "__main__":
    sys.exit(main())
