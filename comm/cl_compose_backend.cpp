// The OpenCL compositing backend (see cl_compose_backend.h). Transfers are blocking: the
// next step needs the composed pixels on the host to send them anyway, and the queue is
// in order, so a blocking read also waits for the kernel before it.
#include "comm/cl_compose_backend.h"

#include <limits>

#include "host/core/error.h"

namespace dtvr {

static constexpr size_t kPixelBytes = 4 * sizeof(float);

ClComposeBackend::ClComposeBackend(ClDevice& device)
    : device_(device), kernel_(device.kernel("composite.cl", "", "compose_into")) {}

void ClComposeBackend::load_layer(const float* rgba, size_t pixels) {
  std::lock_guard<std::mutex> lock(device_.mutex());
  if (pixels > size_t(std::numeric_limits<int>::max()))
    throw Error("opencl compose backend: layer of " + std::to_string(pixels) + " pixels is too large");
  try {
    // OpenCL has no zero-sized buffers: an empty layer keeps no buffer at all.
    if (pixels > layer_capacity_) {
      layer_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, pixels * kPixelBytes);
      layer_capacity_ = pixels;
    }
    layer_pixels_ = pixels;
    if (pixels > 0) device_.queue().enqueueWriteBuffer(layer_, CL_TRUE, 0, pixels * kPixelBytes, rgba);
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

void ClComposeBackend::compose(size_t offset, const float* incoming, size_t n,
                               bool incoming_in_front) {
  if (offset > layer_pixels_ || n > layer_pixels_ - offset)
    throw Error("opencl compose backend: compose outside the layer");
  if (n == 0) return;
  std::lock_guard<std::mutex> lock(device_.mutex());
  try {
    if (n > incoming_capacity_) {
      incoming_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, n * kPixelBytes);
      incoming_capacity_ = n;
    }
    cl::CommandQueue& q = device_.queue();
    q.enqueueWriteBuffer(incoming_, CL_TRUE, 0, n * kPixelBytes, incoming);
    kernel_.setArg(0, layer_);
    kernel_.setArg(1, cl_int(offset));
    kernel_.setArg(2, incoming_);
    kernel_.setArg(3, cl_int(n));
    kernel_.setArg(4, cl_int(incoming_in_front ? 1 : 0));
    const size_t group = 64;
    q.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange((n + group - 1) / group * group),
                           cl::NDRange(group));
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

void ClComposeBackend::read(size_t offset, size_t n, float* out) {
  std::lock_guard<std::mutex> lock(device_.mutex());
  if (offset > layer_pixels_ || n > layer_pixels_ - offset)
    throw Error("opencl compose backend: read outside the layer");
  if (n == 0) return;
  try {
    device_.queue().enqueueReadBuffer(layer_, CL_TRUE, offset * kPixelBytes, n * kPixelBytes, out);
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

}  // namespace dtvr
