// Kernel arguments bound by name (host/cl/kernel_args.h): a kernel runs with arguments
// set out of order by name; an unknown name, a value of the wrong size and a program
// without argument names are errors that say which kernel and argument.
#include <catch2/catch.hpp>

#include <vector>

#include "host/cl/cl_runtime.h"
#include "host/cl/kernel_args.h"
#include "host/core/error.h"

using namespace dtvr;
using Catch::Matchers::Contains;

TEST_CASE("kernel args: bound by name, multiply_rect multiplies its rectangle", "[device][kernel-args]") {
  ClDevice device(select_device(""));
  KernelArgs k(device.kernel("shadow.cl", "", "multiply_rect"));
  CHECK(k.kernel_name() == "multiply_rect");
  CHECK(k.has("light_w"));
  CHECK(!k.has("lightw"));
  std::vector<float> light(4 * 2, 2.0f), map = {3.0f, 0.5f};
  cl::Buffer light_buf(device.context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, light.size() * 4, light.data());
  cl::Buffer map_buf(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, map.size() * 4, map.data());
  // Out of their order in the parameter list (light, light_w, map, x0, y0, w, h).
  k.set("h", 1);
  k.set("w", 2);
  k.set("map", map_buf);
  k.set("y0", 1);
  k.set("x0", 1);
  k.set("light", light_buf);
  k.set("light_w", 4);
  device.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(2, 1));
  device.queue().enqueueReadBuffer(light_buf, CL_TRUE, 0, light.size() * 4, light.data());
  CHECK(light == std::vector<float>{2, 2, 2, 2, 2, 6, 1, 2});
}

TEST_CASE("kernel args: a wrong name or value names the kernel and the argument", "[device][kernel-args]") {
  ClDevice device(select_device(""));
  KernelArgs k(device.kernel("shadow.cl", "", "multiply_rect"));
  CHECK_THROWS_AS(k.set("lightw", 4), Error);
  CHECK_THROWS_WITH(k.set("lightw", 4), Contains("multiply_rect") && Contains("\"lightw\"") && Contains("light_w"));
  CHECK_THROWS_WITH(k.is_constant("nope"), Contains("multiply_rect") && Contains("\"nope\""));
  // A double where the kernel takes an int: OpenCL's CL_INVALID_ARG_SIZE, with the names.
  CHECK_THROWS_WITH(k.set("light_w", 4.0), Contains("multiply_rect") && Contains("light_w") && Contains("-51"));
}

TEST_CASE("kernel args: address spaces, and programs without argument names", "[device][kernel-args]") {
  ClDevice device(select_device(""));
  const char* source =
      "__kernel void k(__constant const float* c, float v, __global float* out) { out[0] = c[0] * v; }";
  cl::Program with(device.context(), source), without(device.context(), source);
  with.build({device.info().device}, "-cl-std=CL1.2 -cl-kernel-arg-info");
  without.build({device.info().device}, "-cl-std=CL1.2");
  const KernelArgs k(cl::Kernel(with, "k"));
  CHECK(k.is_constant("c"));
  CHECK(!k.is_constant("v"));
  CHECK(!k.is_constant("out"));
  CHECK_THROWS_WITH(KernelArgs(cl::Kernel(without, "k")), Contains("kernel k") && Contains("-cl-kernel-arg-info"));
}
