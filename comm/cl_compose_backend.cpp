// The OpenCL compositing backend (see cl_compose_backend.h). Transfers are blocking: the
// next step needs the composed pixels on the host to send them anyway, and the queue is
// in order, so a blocking read also waits for the kernel before it.
#include "comm/cl_compose_backend.h"

#include <limits>

#include "host/core/error.h"

namespace dtvr {

static constexpr size_t kPixelBytes = 4 * sizeof(float);

ClComposeBackend::ClComposeBackend(ClDevice& device)
    : device_(device),
      kernel_(device.kernel("composite.cl", "", "compose_into")),
      rect_kernel_(device.kernel("composite.cl", "", "compose_rect")) {}

// Under the device mutex.
void ClComposeBackend::reserve_layer(size_t pixels) {
  if (pixels > size_t(std::numeric_limits<int>::max()))
    throw Error("opencl compose backend: layer of " + std::to_string(pixels) + " pixels is too large");
  if (pixels > layer_capacity_) {
    layer_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, pixels * kPixelBytes);
    layer_capacity_ = pixels;
    rect_loaded_ = false;
  }
  layer_pixels_ = pixels;
}

// Under the device mutex; n > 0.
void ClComposeBackend::upload_incoming(const float* incoming, size_t n) {
  if (n > incoming_capacity_) {
    incoming_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, n * kPixelBytes);
    incoming_capacity_ = n;
  }
  device_.queue().enqueueWriteBuffer(incoming_, CL_TRUE, 0, n * kPixelBytes, incoming);
}

void ClComposeBackend::load_layer(const float* rgba, size_t pixels) {
  std::lock_guard<std::mutex> lock(device_.mutex());
  try {
    // OpenCL has no zero-sized buffers: an empty layer keeps no buffer at all.
    reserve_layer(pixels);
    rect_loaded_ = false;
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
    upload_incoming(incoming, n);
    if (rect_loaded_)  // the rows it touches may hold non-zero pixels from now on
      dirty_ = bounding(dirty_, PixelRect{0, int(offset / width_), width_, int((offset + n - 1) / width_) + 1});
    cl::CommandQueue& q = device_.queue();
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

namespace {
// Origins and regions of the rectangle calls, in bytes and rows.
cl::array<cl::size_type, 3> rect_origin(const PixelRect& r) { return {size_t(r.x0) * kPixelBytes, size_t(r.y0), 0}; }
cl::array<cl::size_type, 3> rect_region(const PixelRect& r) { return {size_t(r.w()) * kPixelBytes, size_t(r.h()), 1}; }
const cl::array<cl::size_type, 3> kHostOrigin = {0, 0, 0};
}  // namespace

void ClComposeBackend::load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid) {
  const size_t pixels = size_t(width) * size_t(height);
  if (!valid.empty() && (valid.x0 < 0 || valid.y0 < 0 || valid.x1 > width || valid.y1 > height))
    throw Error("opencl compose backend: valid rectangle outside the layer");
  std::lock_guard<std::mutex> lock(device_.mutex());
  try {
    const bool same = rect_loaded_ && width == width_ && pixels == layer_pixels_;
    reserve_layer(pixels);
    width_ = width;
    if (pixels == 0) return;
    cl::CommandQueue& q = device_.queue();
    const PixelRect clear = same ? dirty_ : whole_image(width, height);
    if (!clear.empty())  // the dirtied rows, a contiguous range
      q.enqueueFillBuffer(layer_, cl_float(0), size_t(clear.y0) * width * kPixelBytes,
                          size_t(clear.h()) * width * kPixelBytes);
    if (!valid.empty()) {
      q.enqueueWriteBufferRect(layer_, CL_TRUE, rect_origin(valid), kHostOrigin, rect_region(valid),
                               size_t(width) * kPixelBytes, 0, pitch * sizeof(float), 0, rows);
    }
    q.finish();
    dirty_ = valid;
    rect_loaded_ = true;
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

void ClComposeBackend::compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front) {
  if (rect.empty()) return;
  if (rect.x0 < 0 || rect.y0 < 0 || rect.x1 > width_ || size_t(rect.y1) * size_t(width_) > layer_pixels_)
    throw Error("opencl compose backend: compose of a rectangle outside the layer");
  std::lock_guard<std::mutex> lock(device_.mutex());
  try {
    const size_t n = rect.pixels();
    upload_incoming(incoming, n);
    dirty_ = bounding(dirty_, rect);
    rect_kernel_.setArg(0, layer_);
    rect_kernel_.setArg(1, cl_int(width_));
    rect_kernel_.setArg(2, cl_int(rect.x0));
    rect_kernel_.setArg(3, cl_int(rect.y0));
    rect_kernel_.setArg(4, cl_int(rect.w()));
    rect_kernel_.setArg(5, cl_int(n));
    rect_kernel_.setArg(6, incoming_);
    rect_kernel_.setArg(7, cl_int(incoming_in_front ? 1 : 0));
    const size_t group = 64;
    device_.queue().enqueueNDRangeKernel(rect_kernel_, cl::NullRange, cl::NDRange((n + group - 1) / group * group),
                                         cl::NDRange(group));
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

void ClComposeBackend::read_rect(const PixelRect& rect, float* out, size_t pitch) {
  if (rect.empty()) return;
  if (rect.x0 < 0 || rect.y0 < 0 || rect.x1 > width_ || size_t(rect.y1) * size_t(width_) > layer_pixels_)
    throw Error("opencl compose backend: read of a rectangle outside the layer");
  std::lock_guard<std::mutex> lock(device_.mutex());
  try {
    const size_t layer_pitch = size_t(width_) * kPixelBytes;
    device_.queue().enqueueReadBufferRect(layer_, CL_TRUE, rect_origin(rect), kHostOrigin, rect_region(rect),
                                          layer_pitch, 0, pitch ? pitch * sizeof(float) : size_t(rect.w()) * kPixelBytes,
                                          0, out);
  } catch (const cl::Error& e) {
    throw Error("opencl compose backend: " + cl_error_text(e));
  }
}

}  // namespace dtvr
