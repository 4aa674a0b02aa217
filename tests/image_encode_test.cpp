// Tests of the encoders to memory (host/io/image_encode.h), which the viewer sends as
// HTTP bodies: each decodes to the pixels it was given, and the PNG and EXR bytes are
// exactly those of the files write_png and write_exr write.
// jpeglib.h uses size_t and FILE without declaring them.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>

#include <catch2/catch.hpp>
#include <csetjmp>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "host/core/error.h"
#include "host/core/image.h"
#include "host/io/image_encode.h"
#include "host/io/image_io.h"
#include "tests/test_images.h"

using dtvr::testing::decode_png;
using dtvr::testing::TempDir;
using dtvr::testing::Pixels8;
using dtvr::testing::set_pixel;

namespace {

std::string file_contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_contents(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  out.close();
  REQUIRE(out.good());
}

// libjpeg reports errors by longjmp; this one jumps back to decode_into, whose frame
// holds nothing with a destructor.
struct JpegReadErrors {
  jpeg_error_mgr manager;
  std::jmp_buf jump;
};

void on_jpeg_read_error(j_common_ptr codec) {
  std::longjmp(reinterpret_cast<JpegReadErrors*>(codec->err)->jump, 1);
}

bool decode_into(const std::string& bytes, Pixels8& out) {
  jpeg_decompress_struct codec;
  JpegReadErrors errors;
  codec.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = on_jpeg_read_error;
  if (setjmp(errors.jump)) {
    jpeg_destroy_decompress(&codec);
    return false;
  }
  jpeg_create_decompress(&codec);
  jpeg_mem_src(&codec, reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size());
  jpeg_read_header(&codec, TRUE);
  codec.out_color_space = JCS_RGB;
  jpeg_start_decompress(&codec);
  out.width = int(codec.output_width), out.height = int(codec.output_height), out.channels = 3;
  out.bytes.resize(size_t(out.width) * out.height * 3);
  while (codec.output_scanline < codec.output_height) {
    JSAMPROW row = &out.bytes[size_t(codec.output_scanline) * out.width * 3];
    jpeg_read_scanlines(&codec, &row, 1);
  }
  jpeg_finish_decompress(&codec);
  jpeg_destroy_decompress(&codec);
  return true;
}

Pixels8 decode_jpeg(const std::string& bytes) {
  Pixels8 rgb;
  REQUIRE(decode_into(bytes, rgb));
  return rgb;
}

void require_size(const Pixels8& pixels, int width, int height) {
  REQUIRE(pixels.width == width);
  REQUIRE(pixels.height == height);
}

void check_rgba(const Pixels8& png, int x, int y, int r, int g, int b, int a) {
  INFO("pixel " << x << ", " << y);
  const unsigned char* p = png.pixel(x, y);
  CHECK(int(p[0]) == r);
  CHECK(int(p[1]) == g);
  CHECK(int(p[2]) == b);
  CHECK(int(p[3]) == a);
}

// Every pixel of `rgb` within `tolerance` of (r, g, b).
void check_all_near(const Pixels8& rgb, int r, int g, int b, int tolerance, int x0, int x1) {
  for (int y = 0; y < rgb.height; ++y)
    for (int x = x0; x < x1; ++x) {
      INFO("pixel " << x << ", " << y);
      const unsigned char* p = rgb.pixel(x, y);
      CHECK(std::abs(int(p[0]) - r) <= tolerance);
      CHECK(std::abs(int(p[1]) - g) <= tolerance);
      CHECK(std::abs(int(p[2]) - b) <= tolerance);
    }
}

const glm::dvec4 kBackground(0.2, 0.4, 0.8, 1.0);

// Premultiplied pixels whose 8-bit sRGB over kBackground the PNG test spells out.
dtvr::Image hand_made_image() {
  dtvr::Image image(3, 2);
  set_pixel(image, 0, 0, 0.1f, 0.3f, 0.0f, 0.5f);  // half covered: (0.2, 0.5, 0.4)
  // (1, 0) stays transparent: the background shows.
  set_pixel(image, 2, 0, 1.0f, 1.0f, 1.0f, 1.0f);
  set_pixel(image, 0, 1, 0.001f, 0.0f, 0.05f, 1.0f);  // 0.001: the curve's linear part
  set_pixel(image, 1, 1, 0.7f, 0.1f, 0.9f, 1.0f);
  set_pixel(image, 2, 1, 0.05f, 0.05f, 0.05f, 0.75f);  // (0.1, 0.15, 0.25)
  return image;
}

// Two flat 16x16 blocks, one JPEG macroblock each, so the DCT blurs nothing across the
// colour edge: left (0.2, 0.5, 0.4) over kBackground, right
// (0.7, 0.1, 0.9), the first two pixels of hand_made_image.
dtvr::Image two_blocks() {
  dtvr::Image image(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      if (x < 16)
        set_pixel(image, x, y, 0.1f, 0.3f, 0.0f, 0.5f);
      else
        set_pixel(image, x, y, 0.7f, 0.1f, 0.9f, 1.0f);
    }
  return image;
}

// A smooth gradient with fine detail, where quality changes the size.
dtvr::Image detailed(int width, int height) {
  dtvr::Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      set_pixel(image, x, y, float(x) / float(width), float((x * 7 + y * 13) % 17) / 17.0f,
                float(y) / float(height), 1.0f);
  return image;
}

}  // namespace

TEST_CASE("encode_png decodes to the 8-bit sRGB of the image over the background", "[encode]") {
  const Pixels8 png = decode_png(dtvr::encode_png(hand_made_image(), kBackground));
  require_size(png, 3, 2);
  check_rgba(png, 0, 0, 124, 188, 170, 255);
  check_rgba(png, 1, 0, 124, 170, 231, 255);
  check_rgba(png, 2, 0, 255, 255, 255, 255);
  check_rgba(png, 0, 1, 3, 0, 63, 255);  // 12.92 * 0.001 * 255 = 3.29
  check_rgba(png, 1, 1, 218, 89, 243, 255);
  check_rgba(png, 2, 1, 89, 108, 137, 255);

  // A half-transparent (premultiplied) background: straight colour 0.2 / 0.5 = 0.4 at
  // coverage 0.5 (127.5 rounds up).
  const Pixels8 clear = decode_png(dtvr::encode_png(dtvr::Image(1, 1), {0.2, 0.0, 0.0, 0.5}));
  check_rgba(clear, 0, 0, 170, 0, 0, 128);
}

TEST_CASE("encode_png is write_png's file, and its fast level the same pixels", "[encode]") {
  TempDir dir;
  const dtvr::Image image = detailed(64, 48);
  dtvr::write_png(image, kBackground, dir.file("out.png"));
  const std::string bytes = dtvr::encode_png(image, kBackground);
  CHECK(bytes == file_contents(dir.file("out.png")));

  const std::string fast = dtvr::encode_png(image, kBackground, dtvr::kPngFastCompression);
  CHECK(fast != bytes);  // another zlib level, other bytes
  const Pixels8 a = decode_png(bytes), b = decode_png(fast);
  require_size(a, 64, 48);
  CHECK(a.bytes == b.bytes);
  CHECK_THROWS_WITH(dtvr::encode_png(image, kBackground, 10),
                    "PNG compression level 10 is not in -1..9");
}

TEST_CASE("encode_jpeg decodes to the same pixels within JPEG's error", "[encode]") {
  const Pixels8 jpeg = decode_jpeg(dtvr::encode_jpeg(two_blocks(), kBackground));
  require_size(jpeg, 32, 16);
  // The decoder's smooth ("fancy") chroma upsampling, as browsers do it, blends the two
  // columns beside the edge; the rest of each block keeps its colour.
  check_all_near(jpeg, 124, 188, 170, 3, 0, 15);
  check_all_near(jpeg, 218, 89, 243, 3, 17, 32);

  // A size that fills no whole block still comes back at its own size.
  dtvr::Image odd(13, 7);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) set_pixel(odd, x, y, 0.7f, 0.1f, 0.9f, 1.0f);
  const Pixels8 small = decode_jpeg(dtvr::encode_jpeg(odd, kBackground));
  require_size(small, 13, 7);
  check_all_near(small, 218, 89, 243, 3, 0, 13);
}

TEST_CASE("encode_jpeg's quality trades size for error", "[encode]") {
  const dtvr::Image image = detailed(96, 64);
  const std::string low = dtvr::encode_jpeg(image, kBackground, 20);
  const std::string high = dtvr::encode_jpeg(image, kBackground, 95);
  CHECK(low.size() < high.size());
  CHECK(decode_jpeg(low).width == 96);
  CHECK_THROWS_WITH(dtvr::encode_jpeg(image, kBackground, 0), "JPEG quality 0 is not in 1..100");
  CHECK_THROWS_AS(dtvr::encode_jpeg(dtvr::Image(), kBackground), dtvr::Error);
}

TEST_CASE("encode_exr holds the floats exactly, as write_exr's file", "[encode]") {
  TempDir dir;
  const dtvr::Image image = dtvr::testing::awkward_floats();
  const std::string bytes = dtvr::encode_exr(image);
  write_contents(dir.file("memory.exr"), bytes);
  CHECK(dtvr::testing::same_floats(dtvr::read_exr(dir.file("memory.exr")), image));

  dtvr::write_exr(image, dir.file("file.exr"));
  CHECK(file_contents(dir.file("file.exr")) == bytes);
  CHECK_THROWS_AS(dtvr::encode_exr(dtvr::Image()), dtvr::Error);
}
