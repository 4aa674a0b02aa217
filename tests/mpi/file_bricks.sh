#!/usr/bin/env bash
# Each rank reads only its own bricks from the file (issue #13). A generated uint16 NRRD
# (raw encoding; uint16 so that the ranks scan the data range in slabs and reduce it)
# with 2x2x2 bricks is rendered on 1 rank, on 3 ranks, and on 2 ranks under
# --host-memory-mb 1 (a cap below each rank's share: bricks are streamed from the file
# within the frame). Every image must equal the 1-rank image within SPEC §6's 1e-4, the
# capped run must have re-read bricks; a gzip-encoded copy must render bit for bit as the
# raw file (see below).
# Usage: file_bricks.sh MPIEXEC DTVR DTVR_MAKE_VOLUME DTVR_BENCH
set -euo pipefail
mpiexec=$1 dtvr=$2 make_volume=$3 bench=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() { "$mpiexec" -np "$1" --oversubscribe "${@:2}"; }

"$make_volume" --dims 128 128 96 --type uint16 --out "$work/v.nrrd"
scene() {  # scene() FILE OUT.json
  cat > "$2" <<JSON
{"volume": {"file": "$1"},
 "camera": {"projection": "perspective", "eye": [150, -260, 120], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y_deg": 35},
 "light": {"direction": [-0.5, -0.4, -0.77], "ambient": 0.2},
 "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.4, 0.9, 0.5, 0.3, 0], [0.6, 1, 0.8, 0.5, 0.05], [1, 1, 1, 1, 0.2]]},
 "image": {"width": 64, "height": 64},
 "quality": {"light_resolution": 64},
 "distribution": {"bricks": [2, 2, 2]}}
JSON
}
scene v.nrrd "$work/s.json"

run 1 "$dtvr" render --scene "$work/s.json" --out "$work/np1.exr" --stats "$work/np1.json"
run 3 "$dtvr" render --scene "$work/s.json" --out "$work/np3.exr"
run 2 "$dtvr" render --scene "$work/s.json" --out "$work/cap.exr" --host-memory-mb 1 --stats "$work/cap.json"

python3 - "$work" "$bench" <<'PY'
import json, subprocess, sys
work, bench = sys.argv[1], sys.argv[2]
def compare(a, b):
    out = subprocess.run([bench, "compare", f"{work}/{a}", f"{work}/{b}"], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)
for other in ("np3.exr", "cap.exr"):
    d = compare("np1.exr", other)
    print(other, d)
    assert d["max_abs"] <= 1e-4, f"{other} differs from the 1-rank image: {d}"
one = json.load(open(f"{work}/np1.json"))
peak = one["bytes_sent_per_rank"][0]["peak_resident_bytes"]
assert peak > 0, "no peak resident memory in --stats"
cap = json.load(open(f"{work}/cap.json"))
mem = cap["device_memory"][0]
bricks_here = sum(1 for w in cap["worker_of_brick"] if cap["workers"][w]["rank"] == 0)
print("capped rank 0:", mem, "bricks", bricks_here)
assert mem["cap_bytes"] == 1 << 20, mem
assert mem["uploads"] > bricks_here, f"no brick was streamed under the cap: {mem}"
assert mem["peak_resident_bytes"] <= 1 << 20, mem
PY

# gzip encoding is decoded once per rank, keeping only that rank's bricks (GzipFileSource):
# the images equal the raw file's bit for bit, on 2 ranks also under a cap that leaves the
# devices room beside what is kept, while a cap below what a rank keeps is refused in one
# line, as is a corrupt stream, with no image written.
python3 - "$work" <<'PY'
import gzip, sys
work = sys.argv[1]
data = open(f"{work}/v.nrrd", "rb").read()
head, body = data.split(b"\n\n", 1)
z = gzip.compress(body)
head = head.replace(b"encoding: raw", b"encoding: gzip") + b"\n\n"
open(f"{work}/g.nrrd", "wb").write(head + z)
bad = bytearray(z)
for i in range(len(bad) // 2, len(bad) // 2 + 64):
    bad[i] ^= 0x5A
open(f"{work}/bad.nrrd", "wb").write(head + bytes(bad))
PY
scene g.nrrd "$work/g.json"
scene bad.nrrd "$work/bad.json"
run 1 "$dtvr" render --scene "$work/g.json" --out "$work/g1.exr"
run 2 "$dtvr" render --scene "$work/s.json" --out "$work/np2.exr"
# --calibrate off deals the 8 bricks 4 and 4: placed by measured speeds, a rank can get 5,
# keep more of the stream, and leave its devices a cap below one brick, which then goes
# up alone (frame_plan.h), over the cap the assertion below holds it to (CI, 2026-12-22).
run 2 "$dtvr" render --scene "$work/g.json" --out "$work/g2.exr" --host-memory-mb 3 --calibrate off --stats "$work/g2.json"
python3 - "$work" "$bench" <<'PY'
import json, subprocess, sys
work, bench = sys.argv[1], sys.argv[2]
for raw, gz in (("np1.exr", "g1.exr"), ("np2.exr", "g2.exr")):
    d = json.loads(subprocess.run([bench, "compare", f"{work}/{raw}", f"{work}/{gz}"], check=True,
                                  capture_output=True, text=True).stdout)
    print(gz, d)
    assert d["max_abs"] == 0, f"{gz} differs from the raw file's {raw}: {d}"
mem = json.load(open(f"{work}/g2.json"))["device_memory"][0]
print("gzip, capped rank 0:", mem)
assert 0 < mem["cap_bytes"] < 3 << 20, f"what the stream keeps is not taken from the cap: {mem}"
assert mem["peak_resident_bytes"] <= mem["cap_bytes"], mem
PY
expect_error() {  # expect_error SCENE OUT PATTERN [options]
  set +e
  msg=$(run 2 "$dtvr" render --scene "$1" --out "$2" "${@:4}" 2>&1)
  status=$?
  set -e
  echo "$msg"
  [ "$status" -ne 0 ] || { echo "FAIL: $1 rendered"; exit 1; }
  echo "$msg" | grep -q "$3" || { echo "FAIL: wrong message for $1"; exit 1; }
  [ ! -e "$2" ] || { echo "FAIL: an image was written for $1"; exit 1; }
}
expect_error "$work/g.json" "$work/g_cap.exr" "host-memory-mb: this rank keeps .* MiB of .*g.nrrd decoded" --host-memory-mb 1
expect_error "$work/bad.json" "$work/bad.exr" "bad.nrrd: corrupt gzip data"
echo "file_bricks: ok"
