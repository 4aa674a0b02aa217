#include "host/core/process_stats.h"

#include <ctime>

#include <dirent.h>

#include <cstdio>
#include <cstring>

namespace dtvr {
namespace {

// The value of a "Name:   1234 kB" line of /proc/self/status, in bytes (0 if absent).
uint64_t status_kib_field(const char* name) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return 0;
  const size_t n = std::strlen(name);
  char line[256];
  unsigned long long kib = 0;
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, name, n) == 0 && line[n] == ':') {
      if (std::sscanf(line + n + 1, "%llu", &kib) != 1) kib = 0;
      break;
    }
  }
  std::fclose(f);
  return uint64_t(kib) * 1024;
}

}  // namespace

uint64_t resident_bytes() { return status_kib_field("VmRSS"); }

uint64_t peak_resident_bytes() { return status_kib_field("VmHWM"); }

int open_fd_count() {
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return -1;
  int count = 0;
  while (const dirent* e = readdir(dir))
    if (e->d_name[0] != '.') ++count;
  closedir(dir);
  return count - 1;  // the listing's own descriptor
}

double cpu_seconds() {
  timespec t{};
  if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t) != 0) return 0.0;
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

}  // namespace dtvr
