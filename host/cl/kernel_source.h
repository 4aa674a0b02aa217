// OpenCL C sources: the table embedded at build time (cmake/EmbedKernels.cmake), or the
// files of the folder named by DTVR_KERNEL_DIR when set (to iterate on kernels without
// rebuilding). `#include "x.h"` lines are expanded here, since an embedded program has
// no folder for the OpenCL compiler's -I.
#pragma once
#include <string>
#include <vector>

namespace dtvr {

struct KernelFile {
  std::string name;
  std::string text;
};

const std::vector<KernelFile>& embedded_kernel_files();

// The full text of kernel file `name` with its includes expanded. Throws dtvr::Error.
std::string kernel_source(const std::string& name);

}  // namespace dtvr
