#include "bench/bench_kernels.h"

#include "host/cl/kernel_source.h"

namespace dtvr {

// Generated from bench/kernels (bench/CMakeLists.txt).
const std::vector<KernelFile>& bench_kernel_files();

cl::Kernel bench_kernel(ClDevice& device, const std::string& file, const std::string& defines,
                        const std::string& name) {
  static const bool added = (add_kernel_files(bench_kernel_files()), true);
  (void)added;
  return device.kernel(file, defines, name);
}

}  // namespace dtvr
