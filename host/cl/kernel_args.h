// A kernel whose arguments are set by the names its OpenCL C source gives them rather
// than by position, so that a parameter list may change (an argument added, one variant
// with another list) without every caller's indices changing with it, and a wrong name
// fails at once with a message instead of binding the wrong buffer. The names come from
// CL_KERNEL_ARG_NAME, which needs the program built with -cl-kernel-arg-info: ClDevice
// builds every program with it (host/cl/cl_runtime.h).
#pragma once
#include <string>
#include <vector>

#include <CL/opencl.hpp>

#include "host/cl/cl_runtime.h"
#include "host/core/error.h"

namespace dtvr {

class KernelArgs {
 public:
  KernelArgs() = default;
  // Reads the kernel's argument names and address spaces. Throws dtvr::Error when the
  // device has no argument names (a program built without -cl-kernel-arg-info).
  explicit KernelArgs(cl::Kernel kernel);

  // Sets argument `name` (a cl::Buffer, or a scalar of the kernel's type). An unknown
  // name, or a value the kernel rejects (e.g. of another size), throws dtvr::Error
  // naming the kernel and the argument.
  template <class T>
  void set(const std::string& name, const T& value) {
    const cl_uint i = index(name);
    try {
      kernel_.setArg(i, value);
    } catch (const cl::Error& e) {
      throw Error(where(name) + ": " + cl_error_text(e));
    }
  }
  // The same for a struct passed by value (`size` bytes at `value`).
  void set_bytes(const std::string& name, size_t size, const void* value);

  bool has(const std::string& name) const;
  // Whether argument `name` is a __constant pointer (a buffer the device may cache),
  // rather than a __global pointer or a value. Throws like set() for an unknown name.
  bool is_constant(const std::string& name) const;
  const std::string& kernel_name() const { return kernel_name_; }
  cl::Kernel& kernel() { return kernel_; }

 private:
  cl_uint index(const std::string& name) const;
  std::string where(const std::string& name) const;  // "kernel K, argument A"

  cl::Kernel kernel_;
  std::string kernel_name_;
  std::vector<std::string> names_;
  std::vector<cl_kernel_arg_address_qualifier> spaces_;
};

}  // namespace dtvr
