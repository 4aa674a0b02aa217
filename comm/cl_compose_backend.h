// The OpenCL compositing backend: the layer lives in a device buffer, each received piece
// is uploaded and composed into it by kernels/composite.cl, pieces to send are read back.
// One backend per thread: it uses its ClDevice's queue, which is not shared safely.
#pragma once
#include "host/cl/cl_runtime.h"
#include "comm/compose_backend.h"

namespace dtvr {

class ClComposeBackend : public ComposeBackend {
 public:
  explicit ClComposeBackend(ClDevice& device);
  std::string name() const override { return "opencl"; }
  void load_layer(const float* rgba, size_t pixels) override;
  void compose(size_t offset, const float* incoming, size_t n, bool incoming_in_front) override;
  void read(size_t offset, size_t n, float* out) override;
  using ComposeBackend::read;
  // Rectangle transfers (clEnqueue{Read,Write}BufferRect), one kernel per rectangle;
  // a new layer clears only the rows the previous one dirtied.
  void load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid) override;
  void compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front) override;
  void read_rect(const PixelRect& rect, float* out, size_t pitch = 0) override;

 private:
  void reserve_layer(size_t pixels);
  void upload_incoming(const float* incoming, size_t n);

  ClDevice& device_;
  cl::Kernel kernel_, rect_kernel_;
  cl::Buffer layer_, incoming_;
  size_t layer_pixels_ = 0, layer_capacity_ = 0, incoming_capacity_ = 0;
  PixelRect dirty_;  // outside it the layer is zero (when rect_loaded_)
  bool rect_loaded_ = false;
};

}  // namespace dtvr
