// A float RGBA image: premultiplied, linear, over a transparent background (SPEC §2).
// Row 0 is the top row (SPEC §3). Reading and writing image files is host/io/image_io.h.
#pragma once
#include <vector>

#include <glm/glm.hpp>

namespace dtvr {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;  // width*height*4, row-major from the top row

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(size_t(w) * h * 4, 0.0f) {}
  float* pixel(int x, int y) { return &rgba[(size_t(y) * width + x) * 4]; }
  const float* pixel(int x, int y) const { return &rgba[(size_t(y) * width + x) * 4]; }
};

}  // namespace dtvr
