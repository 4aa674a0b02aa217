// The benchmarks' own OpenCL kernels (bench/kernels: peak.cl, the device's best memory
// and arithmetic rates; convert.cl, format conversions), embedded in the benchmark
// binaries only (a second table, cmake/EmbedKernels.cmake), not in dtvr.
#pragma once
#include <string>

#include "host/cl/cl_runtime.h"

namespace dtvr {

// device.kernel() for the benchmarks' kernels and the renderer's alike: adds the
// benchmarks' table to the kernel sources on first use.
cl::Kernel bench_kernel(ClDevice& device, const std::string& file, const std::string& defines,
                        const std::string& name);

}  // namespace dtvr
