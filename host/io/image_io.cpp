// Image files: float RGBA OpenEXR (the renderer's exact output, SPEC §5) and 8-bit sRGB
// PNG composited over the scene's background. Both writers go through one atomic-write
// helper, so a failed write never leaves a partial file at the target path (SPEC §5).
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <functional>
#include <vector>

#include "host/io/atomic_file.h"
#include "host/core/error.h"
#include "host/io/image_io.h"

namespace dtvr {
namespace {

const char* const kChannels[4] = {"R", "G", "B", "A"};

void check_not_empty(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != size_t(image.width) * image.height * 4)
    throw Error("image is empty or its pixel buffer does not match its size");
}

// Linear to sRGB (IEC 61966-2-1 piecewise curve), clamped to [0, 1], as an 8-bit value.
png_byte to_srgb8(double linear) {
  if (!(linear > 0.0)) return 0;  // also maps NaN to 0
  const double v =
      linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
  return png_byte(std::lround(std::min(v, 1.0) * 255.0));
}

png_byte to_linear8(double v) {
  if (!(v > 0.0)) return 0;
  return png_byte(std::lround(std::min(v, 1.0) * 255.0));
}

// libpng reports errors by longjmp; C++ exceptions must not unwind through its C frames.
// This handler records the message and jumps back to the setjmp in encode_png.
struct PngErrorState {
  char message[256] = "unknown libpng error";
};

void png_on_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message);
  png_longjmp(png, 1);
}

void png_on_warning(png_structp, png_const_charp) {}  // warnings are not failures

// Encodes 8-bit RGBA rows into `file`. Only trivially destructible objects live in this
// frame, so the longjmp from png_on_error skips no destructors. Returns false on error.
bool encode_png(std::FILE* file, int width, int height, png_bytep* rows, PngErrorState& state) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, png_on_error, png_on_warning);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

void write_exr(const Image& image, const std::string& path) {
  write_atomically(path, "EXR", [&](const std::string& temporary) {
    check_not_empty(image);
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    const size_t x_stride = 4 * sizeof(float), y_stride = x_stride * size_t(image.width);
    // OpenEXR's Slice wants a non-const pointer even for writing; it only reads here.
    char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgba.data()));
    for (int c = 0; c < 4; ++c) {
      header.channels().insert(kChannels[c], Imf::Channel(Imf::FLOAT));
      frame.insert(kChannels[c],
                   Imf::Slice(Imf::FLOAT, base + c * sizeof(float), x_stride, y_stride));
    }
    // The file is closed when `out` goes out of scope, before the rename.
    Imf::OutputFile out(temporary.c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(image.height);
  });
}

Image read_exr(const std::string& path) {
  try {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i window = in.header().dataWindow();
    Image image(window.max.x - window.min.x + 1, window.max.y - window.min.y + 1);
    Imf::FrameBuffer frame;
    for (int c = 0; c < 4; ++c) {
      if (!in.header().channels().findChannel(kChannels[c]))
        throw Error(std::string("missing channel ") + kChannels[c]);
      // Slice::Make offsets the base pointer so that the data window's corner lands on
      // pixel (0, 0), whatever the file's window origin.
      frame.insert(kChannels[c],
                   Imf::Slice::Make(Imf::FLOAT, image.rgba.data() + c, window, 4 * sizeof(float),
                                    4 * sizeof(float) * size_t(image.width)));
    }
    in.setFrameBuffer(frame);
    in.readPixels(window.min.y, window.max.y);
    return image;
  } catch (const std::exception& e) {
    throw Error(path + ": cannot read EXR: " + e.what());
  }
}

void write_png(const Image& image, const glm::dvec4& background, const std::string& path) {
  write_atomically(path, "PNG", [&](const std::string& temporary) {
    check_not_empty(image);
    // SPEC §4: rgb = C + (1 - A) * bg over the premultiplied pixel. The background is
    // premultiplied too, so its alpha composites the same way; PNG stores straight
    // colour, hence the division where the result is not opaque.
    std::vector<png_byte> bytes(size_t(image.width) * image.height * 4);
    for (size_t i = 0; i < bytes.size(); i += 4) {
      const float* p = &image.rgba[i];
      const double transmit = 1.0 - double(p[3]);
      const double alpha = double(p[3]) + transmit * background.a;
      for (int c = 0; c < 3; ++c) {
        const double premultiplied = double(p[c]) + transmit * background[c];
        bytes[i + c] = to_srgb8(alpha > 0.0 ? premultiplied / std::min(alpha, 1.0) : 0.0);
      }
      bytes[i + 3] = to_linear8(alpha);  // PNG alpha is linear coverage
    }
    std::vector<png_bytep> rows(size_t(image.height));
    for (int y = 0; y < image.height; ++y) rows[size_t(y)] = &bytes[size_t(y) * image.width * 4];

    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (!file) throw Error(std::strerror(errno));
    PngErrorState state;
    const bool encoded = encode_png(file, image.width, image.height, rows.data(), state);
    bool written = encoded && std::fflush(file) == 0 && !std::ferror(file);
    int error = errno;
    if (std::fclose(file) != 0 && written) written = false, error = errno;
    if (!encoded) throw Error(state.message);
    if (!written) throw Error(std::strerror(error));
  });
}

void write_image(const Image& image, const glm::dvec4& background, const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (extension == ".exr")
    write_exr(image, path);
  else if (extension == ".png")
    write_png(image, background, path);
  else
    throw Error(path + ": unsupported image extension (use .exr or .png)");
}

}  // namespace dtvr
