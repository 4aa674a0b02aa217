#!/usr/bin/env bash
# A rank that dies in one of a frame's three passes must end the whole job with a
# non-zero exit and a message naming that rank, within a bounded time, not hang.
# The death is timed to the pass by dtvr's test hook (host/slicing/fault_injection.h):
#   kill: the rank SIGKILLs itself as the pass starts; Open MPI's mpiexec names it
#         ("process rank R ... exited on signal 9"), since a killed rank cannot speak;
#   fail: the rank throws as the pass starts; dtvr's own line names it
#         ("dtvr: error: rank R: ...") and the job aborts.
# Either way the hook's own text must show that rank R died in that pass, and no other
# rank may be named as the one that died.
# Usage: dead_rank.sh MPIEXEC DTVR PASS RANK HOW   (PASS shadow|render|composite, HOW kill|fail)
set -u
mpiexec=$1 dtvr=$2 pass=$3 rank=$4 how=$5
err=$(mktemp)
trap 'rm -f "$err"' EXIT
start=$(date +%s)
DTVR_TEST_DIE_IN_PASS=$pass DTVR_TEST_DIE_RANK=$rank DTVR_TEST_DIE_HOW=$how \
  POCL_MAX_PTHREAD_COUNT=1 DTVR_COMM_TIMEOUT=10 \
  timeout 60 "$mpiexec" -np 3 --oversubscribe \
  -x DTVR_TEST_DIE_IN_PASS -x DTVR_TEST_DIE_RANK -x DTVR_TEST_DIE_HOW \
  -x POCL_MAX_PTHREAD_COUNT -x DTVR_COMM_TIMEOUT \
  "$dtvr" orbit --frames 3 --size 48x48 --bricks 3,1,1 >/dev/null 2>"$err"
status=$?
echo "job ended with status $status after $(( $(date +%s) - start )) s; its stderr:"
cat "$err"
fail() { echo "FAIL: $*"; exit 1; }
[ $status -ne 124 ] || fail "the job still ran after 60 s"
[ $status -ne 0 ] || fail "exit status 0"
verb=$([ "$how" = kill ] && echo "is killed" || echo "fails")
grep -q "test fault: rank $rank $verb at the start of the $pass pass" "$err" ||
  fail "rank $rank did not die at the start of the $pass pass"
if [ "$how" = kill ]; then
  grep -Eq "process rank $rank .*(signal 9|Killed)" "$err" || fail "mpiexec does not name rank $rank"
  ! grep -Eo "process rank [0-9]+" "$err" | grep -vq "rank $rank\$" || fail "another rank is named"
else
  grep -q "^dtvr: error: rank $rank: test fault" "$err" || fail "no dtvr error line naming rank $rank"
  ! grep -Eo "^dtvr: error: rank [0-9]+" "$err" | grep -vq "rank $rank\$" || fail "another rank is named"
fi
echo "PASS"
