// Fuzz target: the image encoders' inputs (image_encode.h). Byte 0-1: width and height
// (1-64, so a run stays fast), bytes 2-33: the background (4 doubles) and the PNG
// level / JPEG quality; the rest fills the pixels as raw floats, so NaN, infinities,
// negative and huge values all occur. Every encoder must return bytes or throw
// dtvr::Error, and none may read outside the image.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "host/core/error.h"
#include "host/io/image_encode.h"

namespace {

constexpr size_t kHead = 2 + 4 * sizeof(double) + 2;

dtvr::Image image_from(const uint8_t* data, size_t size) {
  dtvr::Image image(1 + data[0] % 64, 1 + data[1] % 64);
  const size_t bytes = std::min(size - kHead, image.rgba.size() * sizeof(float));
  std::memcpy(image.rgba.data(), data + kHead, bytes);
  return image;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < kHead) return 0;
  const dtvr::Image image = image_from(data, size);
  glm::dvec4 background;
  std::memcpy(&background[0], data + 2, 4 * sizeof(double));
  const int level = int(data[kHead - 2] % 12) - 1;   // -1..10: one past zlib's levels
  const int quality = int(data[kHead - 1] % 102);    // 0..101: one past each end
  try {
    dtvr::encode_png(image, background, level);
  } catch (const dtvr::Error&) {
  }
  try {
    dtvr::encode_jpeg(image, background, quality);
  } catch (const dtvr::Error&) {
  }
  try {
    dtvr::encode_exr(image);
  } catch (const dtvr::Error&) {
  }
  return 0;
}
