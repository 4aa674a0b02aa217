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
. "$(dirname "$0")/fault_job.sh"
mpiexec=$1 dtvr=$2 pass=$3 rank=$4 how=$5
err=$(mktemp)
trap 'rm -f "$err"' EXIT
export DTVR_TEST_DIE_IN_PASS=$pass DTVR_TEST_DIE_RANK=$rank DTVR_TEST_DIE_HOW=$how
run_fault_job "$err" DTVR_TEST_DIE_IN_PASS DTVR_TEST_DIE_RANK DTVR_TEST_DIE_HOW -- \
  "$dtvr" orbit --frames 3 --size 48x48 --bricks 3,1,1
check_job_failed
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
