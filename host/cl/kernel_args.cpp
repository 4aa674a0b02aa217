#include "host/cl/kernel_args.h"

#include <algorithm>
#include <utility>

namespace dtvr {

KernelArgs::KernelArgs(cl::Kernel kernel) : kernel_(std::move(kernel)) {
  kernel_name_ = kernel_.getInfo<CL_KERNEL_FUNCTION_NAME>();
  const cl_uint n = kernel_.getInfo<CL_KERNEL_NUM_ARGS>();
  try {
    for (cl_uint i = 0; i < n; ++i) {
      names_.push_back(kernel_.getArgInfo<CL_KERNEL_ARG_NAME>(i));
      spaces_.push_back(kernel_.getArgInfo<CL_KERNEL_ARG_ADDRESS_QUALIFIER>(i));
    }
  } catch (const cl::Error& e) {
    throw Error("kernel " + kernel_name_ + ": no argument names (" + cl_error_text(e) +
                "); build its program with -cl-kernel-arg-info");
  }
}

cl_uint KernelArgs::index(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it != names_.end()) return cl_uint(it - names_.begin());
  std::string known;
  for (const std::string& n : names_) known += (known.empty() ? "" : ", ") + n;
  throw Error("kernel " + kernel_name_ + " has no argument \"" + name + "\" (its arguments: " + known + ")");
}

std::string KernelArgs::where(const std::string& name) const {
  return "kernel " + kernel_name_ + ", argument " + name;
}

void KernelArgs::set_bytes(const std::string& name, size_t size, const void* value) {
  const cl_uint i = index(name);
  try {
    kernel_.setArg(i, size, value);
  } catch (const cl::Error& e) {
    throw Error(where(name) + ": " + cl_error_text(e));
  }
}

bool KernelArgs::has(const std::string& name) const {
  return std::find(names_.begin(), names_.end(), name) != names_.end();
}

bool KernelArgs::is_constant(const std::string& name) const {
  return spaces_[index(name)] == CL_KERNEL_ARG_ADDRESS_CONSTANT;
}

}  // namespace dtvr
