// OpenCL C sources: the renderer's table embedded at build time (cmake/EmbedKernels.cmake,
// kernels/), or the files of the folder named by DTVR_KERNEL_DIR when set (to iterate on
// kernels without rebuilding); plus further tables a binary adds (the benchmarks' own
// kernels, bench/kernels), which DTVR_KERNEL_DIR does not override. `#include "x.h"`
// lines are expanded here, since an embedded program has no folder for the OpenCL
// compiler's -I.
#pragma once
#include <string>
#include <vector>

namespace dtvr {

struct KernelFile {
  std::string name;
  std::string text;
};

// The renderer's kernels (kernels/*.cl and their headers).
const std::vector<KernelFile>& embedded_kernel_files();

// Makes kernel_source() find the files of `table` too (a table that lives as long as the
// program, e.g. a generated one; adding it again does nothing). Its names must not be
// those of the renderer's files; its files may include the renderer's headers.
void add_kernel_files(const std::vector<KernelFile>& table);

// The full text of kernel file `name` with its includes expanded. Throws dtvr::Error.
std::string kernel_source(const std::string& name);

}  // namespace dtvr
