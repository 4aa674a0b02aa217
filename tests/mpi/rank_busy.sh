#!/usr/bin/env bash
# Per-rank busy and CPU times (issue #15 item 4): `dtvr orbit --json` on 2 ranks records,
# per frame and rank, how long the rank worked in passes 1 and 2 before it waited at the
# pass's barrier (busy_ms) and the CPU its process used in passes 1-3 (cpu_ms), which
# bench/ranks_bench.py reads to say where ranks lose time. Each rank's busy time must fit
# in the pass's wall time, the slowest rank's must fill most of it, and every rank that
# renders a brick must have used CPU in pass 2.
# Usage: rank_busy.sh MPIEXEC DTVR
set -euo pipefail
mpiexec=$1 dtvr=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$mpiexec" -np 2 --oversubscribe "$dtvr" orbit --frames 3 --size 64x64 --light-resolution 64 \
  --bricks 2,1,1 --json "$work/orbit.json" > /dev/null
python3 - "$work/orbit.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))
assert o["ranks"] == 2, o["ranks"]
for row in o["per_frame"]:
    busy = row["busy_ms"]
    assert [b["rank"] for b in busy] == [0, 1], busy
    for b in busy:
        # Rank 0's wall times run from barrier to barrier; a rank leaves a barrier a
        # little before or after another, hence the slack.
        assert 0 <= b["shadow_pass"] <= row["shadow_ms"] + 5, (row["frame"], b, row["shadow_ms"])
        assert 0 <= b["render_pass"] <= row["render_ms"] + 5, (row["frame"], b, row["render_ms"])
        cpu = b["cpu_ms"]
        assert cpu["render_pass"] > 0 and cpu["shadow_pass"] >= 0 and cpu["composite_pass"] >= 0, b
    slowest = max(b["render_pass"] for b in busy)
    assert slowest >= 0.5 * row["render_ms"], (row["frame"], busy, row["render_ms"])
print("busy and CPU per rank:", [(r["frame"], r["busy_ms"]) for r in o["per_frame"]])
PY
