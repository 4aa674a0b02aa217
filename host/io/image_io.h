// Image files: .exr (float RGBA as stored) and .png (8-bit sRGB over the background);
// their bytes come from the encoders of image_encode.h.
// Writers are atomic: a temporary file in the target's folder, renamed into place only
// after a complete write, so no partial file is left.
#pragma once
#include <string>

#include <glm/glm.hpp>

#include "host/core/image.h"

namespace dtvr {

// .exr: float R, G, B, A as stored (no background). Throws dtvr::Error.
void write_exr(const Image& image, const std::string& path);
Image read_exr(const std::string& path);
// .png: 8-bit sRGB of C + (1 - A) * background. Throws dtvr::Error.
void write_png(const Image& image, const glm::dvec4& background, const std::string& path);
// Picks the writer by extension (.exr or .png); anything else is an error.
void write_image(const Image& image, const glm::dvec4& background, const std::string& path);

}  // namespace dtvr
