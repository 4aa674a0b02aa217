#include "comm/message_fault.h"

#include <cstdlib>
#include <cstring>
#include <string>

namespace dtvr {

namespace {

// The environment variable as an int, or `fallback` when unset.
int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atoi(v) : fallback;
}

// What the environment asks of this rank, read once (every message goes past here).
struct Fault {
  std::string pass;  // empty: none for this rank
  bool garbage = false;
};

Fault read_fault() {
  Fault f;
  const char* when = std::getenv("DTVR_TEST_CORRUPT_PASS");
  if (!when || env_int("OMPI_COMM_WORLD_RANK", 0) != env_int("DTVR_TEST_CORRUPT_RANK", 0)) return f;
  f.pass = when;
  const char* how = std::getenv("DTVR_TEST_CORRUPT_HOW");
  f.garbage = how && std::strcmp(how, "garbage") == 0;
  return f;
}

}  // namespace

void corrupt_message_for_test(std::vector<uint8_t>& message, const char* pass) {
  static const Fault fault = read_fault();
  if (fault.pass.empty() || fault.pass != pass) return;
  if (!fault.garbage) {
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
