// A test-only fault (tests/mpi/bad_message.sh): a rank whose messages of one pass arrive
// truncated or as garbage, so that a test can check that the receiver's error names the
// sender (issue #14) rather than reading out of bounds or rendering nonsense. Off unless
// the environment asks for it:
//   DTVR_TEST_CORRUPT_PASS=shadow|composite  which messages (shadow maps, framelet pieces)
//   DTVR_TEST_CORRUPT_RANK=R                 the sending MPI rank (default 0), read from
//                                            Open MPI's OMPI_COMM_WORLD_RANK
//   DTVR_TEST_CORRUPT_HOW=truncate|garbage   half the bytes (default), or the same length
//                                            of pseudo-random bytes
#pragma once
#include <cstdint>
#include <vector>

namespace dtvr {

// Called by a sender with a message of `pass` just before it goes out.
void corrupt_message_for_test(std::vector<uint8_t>& message, const char* pass);

}  // namespace dtvr
