// Helpers shared by the image tests: a temporary folder that lists what is left in it,
// PNG decoding to 8-bit RGBA (from a file or from memory), setting one pixel, and floats
// to check exact round trips with.
#pragma once
#include "tests/temp_dir.h"
#include <png.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "host/core/image.h"

namespace dtvr::testing {

// 8-bit pixels with `channels` bytes each, rows from the top.
struct Pixels8 {
  int width = 0, height = 0, channels = 4;
  std::vector<unsigned char> bytes;
  const unsigned char* pixel(int x, int y) const {
    return &bytes[(size_t(y) * width + x) * channels];
  }
};

// Finishes a read begun by png_image_begin_read_*, as 8-bit RGBA with no conversion of
// values (libpng's simplified API).
inline Pixels8 finish_png_read(png_image& image) {
  image.format = PNG_FORMAT_RGBA;
  Pixels8 png;
  png.width = int(image.width);
  png.height = int(image.height);
  png.bytes.resize(PNG_IMAGE_SIZE(image));
  REQUIRE(png_image_finish_read(&image, nullptr, png.bytes.data(), 0, nullptr));
  return png;
}

inline Pixels8 read_png(const std::string& path) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_file(&image, path.c_str()));
  return finish_png_read(image);
}

inline Pixels8 decode_png(const std::string& bytes) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  REQUIRE(png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()));
  return finish_png_read(image);
}

inline void set_pixel(Image& image, int x, int y, float r, float g, float b, float a) {
  float* p = image.pixel(x, y);
  p[0] = r, p[1] = g, p[2] = b, p[3] = a;
}

// 5x3 floats no 8- or 16-bit format would keep: negative, tiny, huge, -0 and a last
// digit in the seventh place.
inline Image awkward_floats() {
  Image image(5, 3);
  for (size_t i = 0; i < image.rgba.size(); ++i)
    image.rgba[i] = float(i) * 0.123456789f - 3.5f + (i % 7 == 0 ? 1e-30f : 0.0f);
  set_pixel(image, 4, 2, 1234.5678f, -0.0f, 1e20f, 0.999999f);
  return image;
}

// The same size and the same float bits (so -0 differs from 0).
inline bool same_floats(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.rgba.size() == b.rgba.size() &&
         std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
}

}  // namespace dtvr::testing
