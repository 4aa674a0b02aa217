# Sourced by dead_rank.sh and bad_message.sh: the job they break and what every such job
# must do. Expects $mpiexec.
#
# run_fault_job ERR VAR... -- COMMAND...: runs COMMAND on 3 ranks under `timeout 60`, one
# PoCL thread a rank and a 10 s communication timeout, with the variables VAR... (set by
# the caller) exported to every rank; stdout is dropped, stderr goes to the file ERR and
# is printed after the exit status, which is left in $status.
run_fault_job() {
  local err=$1 start
  local exports=(-x POCL_MAX_PTHREAD_COUNT -x DTVR_COMM_TIMEOUT)
  shift
  while [ "$1" != -- ]; do
    exports+=(-x "$1")
    shift
  done
  shift
  start=$(date +%s)
  POCL_MAX_PTHREAD_COUNT=1 DTVR_COMM_TIMEOUT=10 \
    timeout 60 "$mpiexec" -np 3 --oversubscribe "${exports[@]}" "$@" >/dev/null 2>"$err"
  status=$?
  echo "job ended with status $status after $(( $(date +%s) - start )) s; its stderr:"
  cat "$err"
}

fail() {
  echo "FAIL: $*"
  exit 1
}

# The job ended by itself (not by the 60 s timeout) and reported a failure.
check_job_failed() {
  [ "$status" -ne 124 ] || fail "the job still ran after 60 s"
  [ "$status" -ne 0 ] || fail "exit status 0"
}
