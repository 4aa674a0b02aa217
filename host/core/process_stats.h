// This process's resident memory and open file descriptors, as Linux reports them in
// /proc/self. For the soak runs (bench/soak_bench.py) and per-rank statistics: memory
// that grows from frame to frame, or a descriptor left open per request, is a leak that
// no single render shows. Where /proc is missing (not Linux) each returns 0, or -1 for
// the descriptors, rather than failing: a statistic must never end a render.
#pragma once
#include <cstdint>

namespace dtvr {

// VmRSS: the bytes of this process now in RAM.
uint64_t resident_bytes();

// VmHWM: the most bytes this process has had in RAM at once. The kernel folds its
// per-thread counters in batches, so this may trail a VmRSS just read by some pages.
uint64_t peak_resident_bytes();

// The file descriptors this process has open (sockets, files, pipes, devices), not
// counting the one used to list them.
int open_fd_count();

// CPU seconds this process has used, all its threads (OpenCL CPU devices' workers
// included): how much a pass worked, whatever else shares the cores.
double cpu_seconds();

}  // namespace dtvr
