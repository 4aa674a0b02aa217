#!/usr/bin/env bash
# PoCL compiles a second work-group function for launches whose global offset is zero;
# the first such launch used to come mid-orbit and stall its frame for seconds
# (SliceKernels::warm_launch_variants, docs/reliability.md "Soak"). One frame of the soak
# orbit's split, in a fresh PoCL cache: every program's eye_slice and light_slice must
# already have both variants. Skipped (exit 77) where the device is not PoCL's.
#   launch_variants.sh MPIEXEC DTVR
set -euo pipefail
mpiexec=$1 dtvr=$2
cache=$(mktemp -d /tmp/dtvr_variants_XXXX)
trap 'rm -rf "$cache"' EXIT
export POCL_CACHE_DIR=$cache POCL_MAX_PTHREAD_COUNT=1
"$mpiexec" -np 2 --oversubscribe -x POCL_CACHE_DIR -x POCL_MAX_PTHREAD_COUNT "$dtvr" render --bricks 2,1,1 \
  --size 64x64 --light-resolution 64 --slice-spacing 2 --out "$cache/frame.exr" 2>/dev/null
programs=$(find "$cache" -type d -name eye_slice | wc -l)
if [ "$programs" -eq 0 ]; then echo "no PoCL kernel cache: not PoCL's device"; exit 77; fi
missing=0
for kernel_dir in $(find "$cache" -type d \( -name eye_slice -o -name light_slice \)); do
  zero=$(find "$kernel_dir" -maxdepth 1 -type d -name '*goffs0*' | wc -l)
  other=$(find "$kernel_dir" -mindepth 1 -maxdepth 1 -type d ! -name '*goffs0*' | wc -l)
  if [ "$zero" -eq 0 ] || [ "$other" -eq 0 ]; then
    echo "missing a launch variant after one frame: ${kernel_dir#$cache/} (offset 0: $zero, other: $other)"
    missing=1
  fi
done
[ "$missing" -eq 0 ] && echo "both launch variants of eye_slice and light_slice in $programs programs"
exit "$missing"
