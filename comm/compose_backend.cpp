// The host compositing backend and the pixel operation it shares with the tests' idea of
// "over" (see compose_backend.h).
#include "comm/compose_backend.h"

#include <algorithm>

#include "host/core/error.h"

namespace dtvr {

void compose_pixels(float* layer, const float* incoming, size_t n, bool incoming_in_front) {
  for (size_t i = 0; i < n; ++i) {
    float* l = layer + 4 * i;
    const float* in = incoming + 4 * i;
    if (incoming_in_front) {
      const float t = 1.0f - in[3];
      for (int c = 0; c < 4; ++c) l[c] = in[c] + t * l[c];
    } else {
      const float t = 1.0f - l[3];
      for (int c = 0; c < 4; ++c) l[c] = l[c] + t * in[c];
    }
  }
}

static void check_range(size_t offset, size_t n, size_t pixels, const char* what) {
  if (offset > pixels || n > pixels - offset)
    throw Error(std::string("compose backend: ") + what + " of pixels [" + std::to_string(offset) +
                ", " + std::to_string(offset + n) + ") outside a layer of " + std::to_string(pixels));
}

void CpuComposeBackend::load_layer(const float* rgba, size_t pixels) {
  layer_.assign(rgba, rgba + pixels * 4);
}

void CpuComposeBackend::compose(size_t offset, const float* incoming, size_t n,
                                bool incoming_in_front) {
  check_range(offset, n, layer_.size() / 4, "compose");
  compose_pixels(layer_.data() + offset * 4, incoming, n, incoming_in_front);
}

void CpuComposeBackend::read(size_t offset, size_t n, float* out) {
  check_range(offset, n, layer_.size() / 4, "read");
  std::copy_n(layer_.data() + offset * 4, n * 4, out);
}

}  // namespace dtvr
