#!/usr/bin/env bash
# Which PoCL kernel variants does an orbit compile, and at which frame? (docs/reliability.md,
# soak_short's one-off step.) Runs soak_short's 2-rank orbit (200 frames, 64x64, slice
# spacing 2, --bricks 2,1,1) with POCL_CACHE_DIR=CACHE (a fresh folder when unset), logs
# every cache entry with its time since the start, and prints the slow frames and each
# rank's RSS steps from the orbit's JSON.
#   bench/pocl_variants.sh DTVR OUT_DIR [CACHE]
# To see a mid-orbit compile in a warm process: run once into a fresh cache, copy it,
# delete one `<program>/eye_slice/*goffs0*` folder from the copy, run again with the copy.
set -euo pipefail
dtvr=$1 out=$2
mkdir -p "$out"
export POCL_CACHE_DIR=${3:-$(mktemp -d /tmp/pocl_cache_XXXX)}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 POCL_MAX_PTHREAD_COUNT=1
touch "$out/t0"
t0=$(date +%s.%N)
mpirun -np 2 --oversubscribe -x POCL_MAX_PTHREAD_COUNT -x POCL_CACHE_DIR "$dtvr" orbit --frames 200 \
  --bricks 2,1,1 --json "$out/orbit.json" --size 64x64 --light-resolution 64 --slice-spacing 2 > "$out/stdout"
find "$POCL_CACHE_DIR" -name '*.so' -newer "$out/t0" -printf '%T@ %P\n' | sort |
  awk -v t0="$t0" '{printf "compiled at %.1f s: %s\n", $1 - t0, $2}'
echo "cache: $POCL_CACHE_DIR"
/usr/bin/python3 - "$out/orbit.json" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))["per_frame"]
print("frames over 300 ms:", [(r["frame"], round(r["frame_ms"])) for r in rows if r["frame_ms"] > 300])
prev = None
for r in rows:
    rss = [round(p["resident_bytes"] / 2**20, 1) for p in r["process"]]
    if prev is None or r["frame"] == len(rows) - 1 or any(abs(a - b) > 0.5 for a, b in zip(rss, prev)):
        print(f"frame {r['frame']}: {round(r['frame_ms'])} ms, RSS MiB by rank {rss}")
    prev = rss
PY
