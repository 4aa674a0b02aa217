#include "comm/message_fault.h"

#include <cstdlib>
#include <cstring>

namespace dtvr {

namespace {

// The environment variable as an int, or `fallback` when unset.
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

}  // namespace

void corrupt_message_for_test(std::vector<uint8_t>& message, const char* pass) {
  const char* when = std::getenv("DTVR_TEST_CORRUPT_PASS");
  if (!when || std::strcmp(when, pass) != 0) return;
  if (env_int("OMPI_COMM_WORLD_RANK", 0) != env_int("DTVR_TEST_CORRUPT_RANK", 0)) return;
  const char* how = std::getenv("DTVR_TEST_CORRUPT_HOW");
  if (!how || std::strcmp(how, "garbage") != 0) {
    message.resize(message.size() / 2);
    return;
  }
  uint32_t state = 0x9e3779b9u;  // xorshift32: the same garbage every run
  for (uint8_t& byte : message) {
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    byte = uint8_t(state);
  }
}

}  // namespace dtvr
