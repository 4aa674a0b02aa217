#!/usr/bin/env bash
# A rank that dies mid-job (killed with SIGKILL during an orbit) must end the whole job
# with a non-zero exit and a message naming the rank, within a bounded time, not hang.
# Usage: dead_rank.sh MPIEXEC DTVR
set -u
mpiexec=$1
dtvr=$2
err=$(mktemp)
POCL_MAX_PTHREAD_COUNT=1 DTVR_COMM_TIMEOUT=10 "$mpiexec" -np 3 --oversubscribe \
  -x POCL_MAX_PTHREAD_COUNT -x DTVR_COMM_TIMEOUT \
  "$dtvr" orbit --frames 100000 --size 96x96 --bricks 3,1,1 >/dev/null 2>"$err" &
job=$!
# Wait until the three ranks are rendering, then kill one of them.
for _ in $(seq 1 100); do
  [ "$(pgrep -f -c "$dtvr orbit")" -ge 3 ] && break
  sleep 0.2
done
sleep 3
victim=$(pgrep -f "$dtvr orbit" | sort -n | sed -n 2p)
[ -n "$victim" ] || { echo "FAIL: no rank to kill"; kill $job; exit 1; }
kill -9 "$victim"
start=$(date +%s)
for _ in $(seq 1 600); do  # at most 60 s
  kill -0 $job 2>/dev/null || break
  sleep 0.1
done
if kill -0 $job 2>/dev/null; then
  echo "FAIL: the job still runs 60 s after a rank died"
  pkill -9 -f "$dtvr orbit"
  exit 1
fi
wait $job
status=$?
elapsed=$(( $(date +%s) - start ))
echo "job ended with status $status ${elapsed} s after the kill"
grep -m1 -i "rank" "$err"
[ $status -ne 0 ] || { echo "FAIL: exit status 0"; exit 1; }
grep -qi "rank [0-9]" "$err" || { echo "FAIL: no message naming a rank"; exit 1; }
echo "PASS"
