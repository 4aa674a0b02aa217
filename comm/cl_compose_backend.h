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

 private:
  ClDevice& device_;
  cl::Kernel kernel_;
  cl::Buffer layer_, incoming_;
  size_t layer_pixels_ = 0, layer_capacity_ = 0, incoming_capacity_ = 0;
};

}  // namespace dtvr
