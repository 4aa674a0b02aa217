#!/usr/bin/env bash
# A rank whose messages arrive truncated or as garbage must end the job with a non-zero
# exit and a line that names the sender: "... from brick B (rank R) ...", where R is the
# rank the test corrupted (comm/message_fault.h). Not a crash, not a hang, no image.
# Usage: bad_message.sh MPIEXEC DTVR PASS RANK HOW   (PASS shadow|composite, HOW truncate|garbage)
set -u
. "$(dirname "$0")/fault_job.sh"
mpiexec=$1 dtvr=$2 pass=$3 rank=$4 how=$5
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export DTVR_TEST_CORRUPT_PASS=$pass DTVR_TEST_CORRUPT_RANK=$rank DTVR_TEST_CORRUPT_HOW=$how
# --calibrate off: bricks placed by measured speeds under load could leave the corrupted
# rank a brick whose map is empty and never read, and the job then ended 0.
run_fault_job "$dir/err" DTVR_TEST_CORRUPT_PASS DTVR_TEST_CORRUPT_RANK DTVR_TEST_CORRUPT_HOW -- \
  "$dtvr" render --size 48x48 --bricks 3,1,1 --calibrate off --out "$dir/out.exr"
check_job_failed
[ ! -e "$dir/out.exr" ] || fail "an image was written"
# The sender is named as "... from brick B (rank R)" (a message that does not decode) or
# "brick B (rank R) has ..." (a compositing header whose fields are impossible).
sender="(from brick [0-9]+ \\(rank [0-9]+\\)|brick [0-9]+ \\(rank [0-9]+\\) has)"
senders=$(grep -E "^dtvr: error: " "$dir/err" | grep -Eo "$sender" | grep -Eo "rank [0-9]+" | sort -u)
[ -n "$senders" ] || fail "no dtvr error line names a sender"
[ "$senders" = "rank $rank" ] || fail "the senders named are $senders, not rank $rank"
! grep -Eqi "segmentation|core dumped|AddressSanitizer|terminate called" "$dir/err" || fail "it crashed"
echo "PASS"
