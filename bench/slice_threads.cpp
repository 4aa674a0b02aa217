// dtvr-slice-threads — the device's start and end times of dtvr-micro's slice launches,
// for bench/slice_threads.py, which lines them up with a scheduler trace to show what
// each PoCL thread does during a launch.
//   dtvr-slice-threads single|run [--type uint8|uint16] [--preintegrated] [--count N]
// single: N launches of the middle slice's eye_slice, each as dtvr-micro's eye_slice case
// times it (buffers restored, host wait, one launch, host wait); run: N slice runs as the
// slice_run case times them (16 planes, eye then light, no host waits). Prints "pid P",
// then one "launch START END" line (ns, the device's profiling clock) per timed launch.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "bench/micro_slice.h"
#include "bench/micro_slice_run.h"
#include "host/cl/tuning.h"
#include "host/core/error.h"

namespace {

using namespace dtvr;

struct Args {
  bool run = false, preintegrated = false;
  VoxelType type = VoxelType::UInt8;
  int count = 40;
};

VoxelType voxel_type(const std::string& name) {
  if (name == "uint8") return VoxelType::UInt8;
  if (name == "uint16") return VoxelType::UInt16;
  throw Error("dtvr-slice-threads: --type must be uint8 or uint16, got " + name);
}

Args parse(int argc, char** argv) {
  if (argc < 2 || (std::string(argv[1]) != "single" && std::string(argv[1]) != "run"))
    throw Error("usage: dtvr-slice-threads single|run [--type uint8|uint16] [--preintegrated] [--count N]");
  Args a;
  a.run = std::string(argv[1]) == "run";
  for (int i = 2; i < argc; ++i) {
    const std::string o = argv[i];
    if (o == "--preintegrated") a.preintegrated = true;
    else if (o == "--type" && i + 1 < argc) a.type = voxel_type(argv[++i]);
    else if (o == "--count" && i + 1 < argc) a.count = std::atoi(argv[++i]);
    else throw Error("dtvr-slice-threads: unknown or incomplete option " + o);
  }
  if (a.count < 1 || a.count > 10000) throw Error("dtvr-slice-threads: --count must be 1 to 10000");
  return a;
}

void print_launch(uint64_t start, uint64_t end) {
  std::printf("launch %llu %llu\n", static_cast<unsigned long long>(start), static_cast<unsigned long long>(end));
}

int run(int argc, char** argv) {
  const Args a = parse(argc, argv);
  ClDevice device(select_device(""));
  SliceFixture f(device, SliceCaseSpec{512, 128, a.type});
  const KernelTuning t = tuning_for(device.info());
  const int m = f.middle_slice();
  std::printf("pid %d\n", int(getpid()));
  if (!a.run) {
    f.run_eye(m, t);  // warm-up: PoCL compiles the launch shape
    for (int i = 0; i < a.count; ++i) {
      const cl::Event e = f.timed_launch(true, m, t);
      print_launch(e.getProfilingInfo<CL_PROFILING_COMMAND_START>(), e.getProfilingInfo<CL_PROFILING_COMMAND_END>());
    }
    return 0;
  }
  SliceRun r(device, f, t, a.preintegrated, m - 8, 17);
  for (int i = 0; i < a.count; ++i) {
    r.run();
    for (const auto& [start, end] : r.last_launches()) print_launch(start, end);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "dtvr-slice-threads: error: " << e.what() << "\n";
  }
  return 1;
}
