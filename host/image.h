// A float RGBA image: premultiplied, linear, over a transparent background (SPEC §2).
// Row 0 is the top row (SPEC §3). Writers are atomic: a temporary file in the target's
// folder, renamed into place only after a complete write, so no partial file is left.
#pragma once
#include <string>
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

// .exr: float R, G, B, A as stored (no background). Throws dtvr::Error.
void write_exr(const Image& image, const std::string& path);
Image read_exr(const std::string& path);
// .png: 8-bit sRGB of C + (1 - A) * background. Throws dtvr::Error.
void write_png(const Image& image, const glm::dvec4& background, const std::string& path);
// Picks the writer by extension (.exr or .png); anything else is an error.
void write_image(const Image& image, const glm::dvec4& background, const std::string& path);

}  // namespace dtvr
