// Encoders to memory. PNG through libpng with a write callback, JPEG through libjpeg's
// jpeglib.h (libjpeg62-turbo-dev: what CMake's FindJPEG finds, already installed
// beside libpng, and whose JCS_EXT_RGBA reads the same RGBA bytes as the PNG, so both
// formats share one conversion; turbojpeg.h would be a second package for the same
// codec), EXR through an Imf::OStream that writes to a string.
#include "host/io/image_encode.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
// jpeglib.h uses size_t and FILE without declaring them.
#include <cstddef>
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <exception>

#include "host/core/error.h"
#include "host/io/srgb8.h"

namespace dtvr {

const char* const kExrChannels[4] = {"R", "G", "B", "A"};

namespace {

void check_not_empty(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != size_t(image.width) * image.height * 4)
    throw Error("image is empty or its pixel buffer does not match its size");
}

uint8_t to_linear8(double v) {
  if (!(v > 0.0)) return 0;
  return uint8_t(std::lround(std::min(v, 1.0) * 255.0));
}

// Both C libraries report errors by longjmp, and C++ exceptions must not unwind through
// their C frames. Their handlers record the message here and jump back to a setjmp in
// a frame that holds only trivially destructible objects, so the jump skips no
// destructor; the caller then throws.
struct CodecError {
  char message[JMSG_LENGTH_MAX > 256 ? JMSG_LENGTH_MAX : 256] = "unknown codec error";
};

// ---- PNG ----

struct PngSink {
  std::string bytes;
  CodecError error;
};

void png_on_error(png_structp png, png_const_charp message) {
  auto* sink = static_cast<PngSink*>(png_get_error_ptr(png));
  std::snprintf(sink->error.message, sizeof sink->error.message, "%s", message);
  png_longjmp(png, 1);
}

void png_on_warning(png_structp, png_const_charp) {}  // warnings are not failures

// The append may throw (out of memory); it is caught here, inside C++, and reported
// the libpng way once the catch block is left.
void png_append(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  bool appended = true;
  try {
    sink->bytes.append(reinterpret_cast<const char*>(data), length);
  } catch (const std::exception&) {
    appended = false;
  }
  if (!appended) png_error(png, "out of memory for the PNG bytes");
}

void png_flush_nothing(png_structp) {}  // a string has nothing to flush

// Writes 8-bit RGBA rows into `sink`. Returns false on error (message in sink.error).
bool run_png(PngSink& sink, int width, int height, const uint8_t* rgba, int compression) {
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, png_on_error, png_on_warning);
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
  png_set_write_fn(png, &sink, png_append, png_flush_nothing);
  png_set_compression_level(png, compression);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) png_write_row(png, rgba + size_t(y) * width * 4);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---- JPEG ----

// libjpeg's handlers find this through the codec's client_data. The destination writes
// into `bytes`, a C++ string that outlives run_jpeg's frame; jpeg_mem_dest is not used
// because after a failed growth its caller's pointer may name a buffer already freed.
struct JpegSink {
  jpeg_destination_mgr destination;
  jpeg_error_mgr errors;
  std::jmp_buf jump;
  CodecError error;
  std::string bytes;
};

JpegSink& sink_of(j_compress_ptr codec) { return *static_cast<JpegSink*>(codec->client_data); }

void jpeg_on_error(j_common_ptr codec) {
  auto& sink = *static_cast<JpegSink*>(codec->client_data);
  (*codec->err->format_message)(codec, sink.error.message);
  std::longjmp(sink.jump, 1);
}

void jpeg_on_message(j_common_ptr) {}  // warnings are not failures; stderr stays clean

// Hands libjpeg the free tail of `bytes` after the first `used` bytes, doubling the
// string (from 64 KiB) to make room.
void give_jpeg_room(j_compress_ptr codec, size_t used) {
  JpegSink& sink = sink_of(codec);
  bool grown = true;
  try {
    sink.bytes.resize(std::max(size_t(1) << 16, 2 * used));
  } catch (const std::exception&) {
    grown = false;
  }
  if (!grown) ERREXIT1(codec, JERR_OUT_OF_MEMORY, 0);
  sink.destination.next_output_byte = reinterpret_cast<JOCTET*>(&sink.bytes[used]);
  sink.destination.free_in_buffer = sink.bytes.size() - used;
}

void jpeg_start_bytes(j_compress_ptr codec) { give_jpeg_room(codec, 0); }

// Called only when the whole buffer is full.
boolean jpeg_more_bytes(j_compress_ptr codec) {
  give_jpeg_room(codec, sink_of(codec).bytes.size());
  return TRUE;
}

void jpeg_end_bytes(j_compress_ptr codec) {
  JpegSink& sink = sink_of(codec);
  sink.bytes.resize(sink.bytes.size() - sink.destination.free_in_buffer);
}

void set_up_jpeg(jpeg_compress_struct& codec, JpegSink& sink, int width, int height,
                 int quality) {
  sink.destination.init_destination = jpeg_start_bytes;
  sink.destination.empty_output_buffer = jpeg_more_bytes;
  sink.destination.term_destination = jpeg_end_bytes;
  codec.dest = &sink.destination;
  codec.image_width = JDIMENSION(width);
  codec.image_height = JDIMENSION(height);
  codec.input_components = 4;
  codec.in_color_space = JCS_EXT_RGBA;  // libjpeg-turbo: skips the alpha byte itself
  jpeg_set_defaults(&codec);
  jpeg_set_quality(&codec, quality, TRUE);
}

// Compresses 8-bit RGBA rows into `sink`. Returns false on error (message in
// sink.error).
bool run_jpeg(JpegSink& sink, int width, int height, const uint8_t* rgba, int quality) {
  jpeg_compress_struct codec;
  codec.err = jpeg_std_error(&sink.errors);
  sink.errors.error_exit = jpeg_on_error;
  sink.errors.output_message = jpeg_on_message;
  if (setjmp(sink.jump)) {
    jpeg_destroy_compress(&codec);
    return false;
  }
  codec.client_data = &sink;  // jpeg_create_compress keeps it, for errors from there on
  jpeg_create_compress(&codec);
  set_up_jpeg(codec, sink, width, height, quality);
  jpeg_start_compress(&codec, TRUE);
  while (codec.next_scanline < codec.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(rgba + size_t(codec.next_scanline) * width * 4);
    jpeg_write_scanlines(&codec, &row, 1);
  }
  jpeg_finish_compress(&codec);
  jpeg_destroy_compress(&codec);
  return true;
}

// ---- EXR ----

// OpenEXR writes the pixels, then seeks back to fill in the table of chunk offsets, so
// the stream is a string with a write position rather than an append-only sink.
class StringOStream : public Imf::OStream {
 public:
  StringOStream() : Imf::OStream("(memory)") {}
  void write(const char c[], int n) override {
    if (position_ + size_t(n) > bytes_.size()) bytes_.resize(position_ + size_t(n));
    std::memcpy(&bytes_[position_], c, size_t(n));
    position_ += size_t(n);
  }
  uint64_t tellp() override { return position_; }
  void seekp(uint64_t position) override { position_ = size_t(position); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
  size_t position_ = 0;
};

void check_setting(int value, int low, int high, const char* what) {
  if (value < low || value > high)
    throw Error(std::string(what) + " " + std::to_string(value) + " is not in " +
                std::to_string(low) + ".." + std::to_string(high));
}

// The one conversion (declared in the header), then a codec's run (run_png, run_jpeg)
// into its sink.
template <typename Sink, typename Run>
std::string encode_8bit(const Image& image, const glm::dvec4& background, int setting, Run run) {
  const std::vector<uint8_t> rgba = srgb8_over_background(image, background);
  Sink sink;
  if (!run(sink, image.width, image.height, rgba.data(), setting)) throw Error(sink.error.message);
  return std::move(sink.bytes);
}

}  // namespace

std::vector<uint8_t> srgb8_over_background(const Image& image, const glm::dvec4& background) {
  check_not_empty(image);
  // SPEC §4: rgb = C + (1 - A) * bg over the premultiplied pixel. The background is
  // premultiplied too, so its alpha composites the same way; the output is straight
  // colour, hence the division where the result is not opaque.
  std::vector<uint8_t> bytes(size_t(image.width) * image.height * 4);
  for (size_t i = 0; i < bytes.size(); i += 4) {
    const float* p = &image.rgba[i];
    const double transmit = 1.0 - double(p[3]);
    const double alpha = double(p[3]) + transmit * background.a;
    for (int c = 0; c < 3; ++c) {
      const double premultiplied = double(p[c]) + transmit * background[c];
      bytes[i + c] = srgb8(alpha > 0.0 ? premultiplied / std::min(alpha, 1.0) : 0.0);
    }
    bytes[i + 3] = to_linear8(alpha);  // alpha is linear coverage
  }
  return bytes;
}

std::string encode_png(const Image& image, const glm::dvec4& background, int compression) {
  check_setting(compression, -1, 9, "PNG compression level");
  return encode_8bit<PngSink>(image, background, compression, run_png);
}

std::string encode_jpeg(const Image& image, const glm::dvec4& background, int quality) {
  check_setting(quality, 1, 100, "JPEG quality");
  return encode_8bit<JpegSink>(image, background, quality, run_jpeg);
}

std::string encode_exr(const Image& image) {
  check_not_empty(image);
  Imf::Header header(image.width, image.height);
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::FrameBuffer frame;
  const size_t x_stride = 4 * sizeof(float), y_stride = x_stride * size_t(image.width);
  // OpenEXR's Slice wants a non-const pointer even for writing; it only reads here.
  char* base = reinterpret_cast<char*>(const_cast<float*>(image.rgba.data()));
  for (int c = 0; c < 4; ++c) {
    header.channels().insert(kExrChannels[c], Imf::Channel(Imf::FLOAT));
    frame.insert(kExrChannels[c],
                 Imf::Slice(Imf::FLOAT, base + c * sizeof(float), x_stride, y_stride));
  }
  StringOStream stream;
  try {
    // The file is complete (its offset table written) when `out` is destroyed.
    Imf::OutputFile out(stream, header);
    out.setFrameBuffer(frame);
    out.writePixels(image.height);
  } catch (const std::exception& e) {
    throw Error(e.what());
  }
  return stream.take();
}

}  // namespace dtvr
