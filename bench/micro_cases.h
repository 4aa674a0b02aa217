// The cases of dtvr-micro (bench/micro_bench.cpp): one kernel (or the native baseline, or
// a transfer) at one size, with what a run moves and computes, so that the report can
// give rates, GB/s, GFLOP/s and fractions of the device's measured peak.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "host/cl/cl_runtime.h"
#include "host/cl/tuning.h"

namespace dtvr {

struct MicroCase {
  std::string name;   // "compose_into/px1048576"
  std::string group;  // peak, slice, native, composite, shadow, convert, transfer
  std::string unit;   // what `items` counts: samples, pixels, texels, voxels, elements, bytes
  double items = 0, bytes = 0, flops = 0;  // per run; set by prepare()
  int iterations = 10;                     // timed runs
  // The native case measured beside a per-slice kernel case (ratio in the report).
  std::string native_case;
  // Builds buffers and programs and does one untimed warm-up run (PoCL compiles per
  // local size on first launch); may set items, bytes, flops.
  std::function<void(MicroCase&)> prepare;
  std::function<double()> run;      // one timed run: device time (profiling events) or wall, s
  std::function<void()> release;    // frees what prepare() made
  std::vector<double> seconds;      // filled while running
  double median_s() const;
  double min_s() const;
};

struct MicroOptions {
  bool full = false;       // the size sweep; else the quick set
  KernelTuning tuning;     // of the per-slice kernels
};

// Peak probes: copy and triad (float, float4, float16) and FMA chains (float, float4,
// float16), an empty kernel.
void add_peak_cases(ClDevice& device, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out);
// compose_into, multiply_rect, conversions and host<->device transfers.
void add_buffer_cases(ClDevice& device, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out);
// eye_slice and light_slice with the native baseline of each beside it.
void add_slice_cases(ClDevice& device, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out);

// Flops of one sample of the per-slice kernels, counted from kernels/slice.cl (an FMA
// or mix counts 2, every other arithmetic operation and each exp 1; address arithmetic
// and comparisons are not counted).
extern const double kEyeSampleFlops, kLightSampleFlops;

}  // namespace dtvr
