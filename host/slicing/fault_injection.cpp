#include "host/slicing/fault_injection.h"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "host/core/error.h"

namespace dtvr {

void inject_fault_at_pass(const char* pass, int rank) {
  const char* when = std::getenv("DTVR_TEST_DIE_IN_PASS");
  if (!when || std::strcmp(when, pass) != 0) return;
  const char* who = std::getenv("DTVR_TEST_DIE_RANK");
  if ((who ? std::atoi(who) : 0) != rank) return;
  const char* how = std::getenv("DTVR_TEST_DIE_HOW");
  const bool fail = how && std::strcmp(how, "fail") == 0;
  const std::string what = "test fault: rank " + std::to_string(rank) + (fail ? " fails" : " is killed") +
                           " at the start of the " + pass + " pass";
  if (fail) throw Error(what);
  std::fprintf(stderr, "dtvr: %s\n", what.c_str());
  std::fflush(stderr);
  std::raise(SIGKILL);
}

}  // namespace dtvr
