// A test-only fault (tests/mpi/dead_rank.sh): a rank that dies, or fails, as one of the
// three passes of a frame starts, so that a test can time a rank's death to a pass
// rather than to a moment of wall time. Off unless the environment asks for it:
//   DTVR_TEST_DIE_IN_PASS=shadow|render|composite  the pass
//   DTVR_TEST_DIE_RANK=R                           the rank (default 0)
//   DTVR_TEST_DIE_HOW=kill|fail                    SIGKILL itself (default), or throw
//                                                  dtvr::Error as a failing device would
// Either way "test fault: rank R ... the P pass" reaches stderr: kill writes it first,
// fail's error is reported as any rank's ("dtvr: error: rank R: test fault: ...").
#pragma once

namespace dtvr {

// Called by the distributed renderer as `pass` starts on `rank`.
void inject_fault_at_pass(const char* pass, int rank);

}  // namespace dtvr
