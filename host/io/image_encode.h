// Image encoders to memory: the bytes of a .png, .jpg or .exr, for HTTP bodies (the
// viewer's frames and downloads, SPEC §7) and for the file writers of image_io.h, which
// are these encoders plus an atomic write, so a file and a download hold the same bytes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "host/core/image.h"

namespace dtvr {

// The one conversion for 8-bit output: straight (not premultiplied) 8-bit sRGB of
// C + (1 - A) * background, with linear coverage in alpha; width*height*4 bytes, rows
// from the top. Throws dtvr::Error on an empty image.
std::vector<uint8_t> srgb8_over_background(const Image& image, const glm::dvec4& background);

// zlib levels for encode_png: the default is what dtvr's .png files have always used
// (zlib's Z_DEFAULT_COMPRESSION, level 6); the fast one is for frames sent while the
// view changes, where time matters more than size.
constexpr int kPngDefaultCompression = -1;
constexpr int kPngFastCompression = 1;

// The bytes of an 8-bit RGBA PNG of srgb8_over_background, tagged sRGB. `compression`
// is a zlib level (0..9, or -1). Throws dtvr::Error.
std::string encode_png(const Image& image, const glm::dvec4& background,
                       int compression = kPngDefaultCompression);
// The bytes of a baseline JPEG (4:2:0) of srgb8_over_background's colour; JPEG has no
// alpha, so coverage is dropped (an opaque background leaves none to drop).
// `quality` is libjpeg's 1..100. Throws dtvr::Error.
std::string encode_jpeg(const Image& image, const glm::dvec4& background, int quality = 85);

// The channels of dtvr's EXR files, in the order of Image::rgba.
extern const char* const kExrChannels[4];
// The bytes of a ZIP-compressed OpenEXR file of float R, G, B, A as stored (no
// background). Throws dtvr::Error.
std::string encode_exr(const Image& image);

}  // namespace dtvr
