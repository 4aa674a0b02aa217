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

static void check_rect(const PixelRect& r, int width, size_t pixels, const char* what) {
  if (r.empty()) return;
  if (r.x0 < 0 || r.y0 < 0 || width <= 0 || r.x1 > width || size_t(r.y1) * size_t(width) > pixels)
    throw Error(std::string("compose backend: ") + what + " of a rectangle outside the layer");
}

void ComposeBackend::load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid) {
  std::vector<float> layer(size_t(width) * size_t(height) * 4, 0.0f);
  for (int y = valid.y0; y < valid.y1 && !valid.empty(); ++y)
    std::copy_n(rows + size_t(y - valid.y0) * pitch, size_t(valid.w()) * 4,
                layer.data() + (size_t(y) * width + valid.x0) * 4);
  load_layer(layer.data(), size_t(width) * size_t(height));
  width_ = width;
}

void ComposeBackend::compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front) {
  for (int y = rect.y0; y < rect.y1 && !rect.empty(); ++y)
    compose(size_t(y) * width_ + rect.x0, incoming + size_t(y - rect.y0) * rect.w() * 4, rect.w(), incoming_in_front);
}

void ComposeBackend::read_rect(const PixelRect& rect, float* out, size_t pitch) {
  if (pitch == 0) pitch = size_t(rect.w()) * 4;
  for (int y = rect.y0; y < rect.y1 && !rect.empty(); ++y)
    read(size_t(y) * width_ + rect.x0, rect.w(), out + size_t(y - rect.y0) * pitch);
}

void CpuComposeBackend::load_layer(const float* rgba, size_t pixels) {
  layer_.assign(rgba, rgba + pixels * 4);
  rect_loaded_ = false;
}

void CpuComposeBackend::load_layer(const float* rows, size_t pitch, int width, int height, const PixelRect& valid) {
  const size_t pixels = size_t(width) * size_t(height);
  check_rect(valid, width, pixels, "load");
  if (!rect_loaded_ || width != width_ || layer_.size() != pixels * 4) {
    layer_.assign(pixels * 4, 0.0f);
  } else {
    for (int y = dirty_.y0; y < dirty_.y1 && !dirty_.empty(); ++y)
      std::fill_n(layer_.data() + (size_t(y) * width + dirty_.x0) * 4, size_t(dirty_.w()) * 4, 0.0f);
  }
  for (int y = valid.y0; y < valid.y1 && !valid.empty(); ++y)
    std::copy_n(rows + size_t(y - valid.y0) * pitch, size_t(valid.w()) * 4,
                layer_.data() + (size_t(y) * width + valid.x0) * 4);
  width_ = width;
  dirty_ = valid;
  rect_loaded_ = true;
}

void CpuComposeBackend::compose_rect(const PixelRect& rect, const float* incoming, bool incoming_in_front) {
  check_rect(rect, width_, layer_.size() / 4, "compose");
  dirty_ = bounding(dirty_, rect);
  for (int y = rect.y0; y < rect.y1 && !rect.empty(); ++y)
    compose_pixels(layer_.data() + (size_t(y) * width_ + rect.x0) * 4, incoming + size_t(y - rect.y0) * rect.w() * 4,
                   rect.w(), incoming_in_front);
}

void CpuComposeBackend::read_rect(const PixelRect& rect, float* out, size_t pitch) {
  check_rect(rect, width_, layer_.size() / 4, "read");
  if (pitch == 0) pitch = size_t(rect.w()) * 4;
  for (int y = rect.y0; y < rect.y1 && !rect.empty(); ++y)
    std::copy_n(layer_.data() + (size_t(y) * width_ + rect.x0) * 4, size_t(rect.w()) * 4,
                out + size_t(y - rect.y0) * pitch);
}

void CpuComposeBackend::compose(size_t offset, const float* incoming, size_t n,
                                bool incoming_in_front) {
  check_range(offset, n, layer_.size() / 4, "compose");
  if (n > 0 && width_ > 0)  // the rows it touches may hold non-zero pixels from now on
    dirty_ = bounding(dirty_, PixelRect{0, int(offset / width_), width_, int((offset + n - 1) / width_) + 1});
  compose_pixels(layer_.data() + offset * 4, incoming, n, incoming_in_front);
}

void CpuComposeBackend::read(size_t offset, size_t n, float* out) {
  check_range(offset, n, layer_.size() / 4, "read");
  std::copy_n(layer_.data() + offset * 4, n * 4, out);
}

}  // namespace dtvr
