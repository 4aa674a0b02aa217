// This process's resident memory and open descriptors (host/core/process_stats.h), which
// the orbit reports per rank and frame for the soak runs: each must follow what the
// process does, not just be a plausible number.
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstring>

#include "host/core/process_stats.h"

using namespace dtvr;

TEST_CASE("process stats: resident memory follows pages the process touches", "[process]") {
  const uint64_t before = resident_bytes();
  REQUIRE(before > 0);
  constexpr size_t kBytes = size_t(64) << 20;
  // Pages from mmap itself, not from malloc: whether free returns memory to the kernel
  // is the allocator's choice (glibc does for 64 MiB; ASan's quarantine keeps it).
  void* const map = ::mmap(nullptr, kBytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  REQUIRE(map != MAP_FAILED);
  char* const block = static_cast<char*>(map);
  std::memset(block, 1, kBytes);  // untouched pages would not be resident
  const uint64_t during = resident_bytes();
  CHECK(during >= before + kBytes * 9 / 10);
  // The kernel keeps the counters behind both per thread and folds them in batches, so
  // VmHWM may trail VmRSS by some pages: within 1 MiB.
  constexpr uint64_t kSlack = 1 << 20;
  CHECK(peak_resident_bytes() + kSlack >= during);
  const volatile char keep = block[kBytes / 2];  // the memset must happen
  (void)keep;
  REQUIRE(::munmap(map, kBytes) == 0);
  CHECK(resident_bytes() < during - kBytes * 9 / 10);
  CHECK(peak_resident_bytes() + kSlack >= during);  // the high-water mark stays
}

TEST_CASE("process stats: open descriptors count files opened and closed", "[process]") {
  const int before = open_fd_count();
  REQUIRE(before >= 0);
  const int a = ::open("/proc/self/status", O_RDONLY);
  const int b = ::dup(a);
  REQUIRE(a >= 0);
  REQUIRE(b >= 0);
  CHECK(open_fd_count() == before + 2);
  ::close(a);
  ::close(b);
  CHECK(open_fd_count() == before);
}

// The orbit's per-pass CPU times (cpu_ms) come from cpu_seconds: it must count this
// process's computing, and not its sleeping.
TEST_CASE("process stats: CPU seconds grow with work and not with sleep", "[process]") {
  const double t0 = cpu_seconds();
  volatile double x = 0;
  for (int i = 0; i < 20000000; ++i) x = x + 1e-9 * i;
  const double t1 = cpu_seconds();
  usleep(200000);
  const double t2 = cpu_seconds();
  INFO("busy " << t1 - t0 << " s, asleep " << t2 - t1 << " s");
  CHECK(t1 - t0 > 0.005);
  CHECK(t2 - t1 < 0.05);
}
