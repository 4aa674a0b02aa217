// Compressed frame headers checked before GDCM decodes them (host/io/dicom_codestream.h).
#include "host/io/dicom_codestream.h"

#include <cstdint>

#include "host/core/error.h"
#include "host/io/file_bytes.h"

namespace dtvr {
namespace {

uint32_t be(const std::string& s, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | uint8_t(s[at + size_t(i)]);
  return v;
}

uint32_t le32(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | uint8_t(s[at + size_t(i)]);
  return v;
}

bool is_sof(int m, bool ls) {
  if (ls) return m == 0xf7;
  return m >= 0xc0 && m <= 0xcf && m != 0xc4 && m != 0xc8 && m != 0xcc;
}

void check_shape(uint32_t rows, uint32_t columns, uint32_t components, const FrameShape& shape, const char* what,
                 const std::string& path) {
  if (components == 1 && rows == uint32_t(shape.rows) && columns == uint32_t(shape.columns)) return;
  fail_file(path, std::string(what) + " header says " + std::to_string(columns) + "x" + std::to_string(rows) + ", " +
                      std::to_string(components) + " components; the slice is " + std::to_string(shape.columns) + "x" +
                      std::to_string(shape.rows) + " greyscale");
}

[[noreturn]] void corrupt_jpeg(const std::string& path, const std::string& why) {
  fail_file(path, "corrupt JPEG header in the pixel data: " + why);
}

// A marker that cannot start a segment of the header: fill, stuffing, RST, SOI, EOI.
bool stray_marker(int m) { return m == 0xff || m == 0x00 || m == 0x01 || (m >= 0xd0 && m <= 0xd9); }

// The frame header (SOF): precision, then the shape (lines, samples a line, components).
void check_frame_header(const std::string& f, size_t pos, size_t length, const FrameShape& shape, const std::string& path) {
  if (length < 8) corrupt_jpeg(path, "a short frame header");
  const uint32_t precision = uint8_t(f[pos + 4]);
  if (precision < 2 || precision > 16) corrupt_jpeg(path, "sample precision " + std::to_string(precision));
  check_shape(be(f, pos + 5, 2), be(f, pos + 7, 2), uint8_t(f[pos + 9]), shape, "the JPEG", path);
}

// JPEG and JPEG-LS: marker segments from SOI up to SOS, each FF xx then a length, with
// nothing between them; one SOF before the SOS. Returns the stream without APPn and COM
// segments when `strip` (the entropy-coded data after SOS is kept as it is).
std::string jpeg(const std::string& f, bool ls, bool strip, const FrameShape& shape, const std::string& path) {
  if (f.size() < 4 || uint8_t(f[0]) != 0xff || uint8_t(f[1]) != 0xd8) corrupt_jpeg(path, "no start-of-image marker");
  std::string out = f.substr(0, 2);
  bool sof = false;
  for (size_t pos = 2;;) {
    if (pos + 4 > f.size() || uint8_t(f[pos]) != 0xff) corrupt_jpeg(path, "a segment is not followed by a marker");
    const int m = uint8_t(f[pos + 1]);
    const size_t length = be(f, pos + 2, 2);
    if (stray_marker(m) || length < 2 || pos + 2 + length > f.size())
      corrupt_jpeg(path, "marker segment " + std::to_string(m) + " of length " + std::to_string(length));
    if (is_sof(m, ls)) {
      if (sof) corrupt_jpeg(path, "a second frame header");
      sof = true;
      check_frame_header(f, pos, length, shape, path);
    }
    if (m == 0xda) {
      if (!sof) corrupt_jpeg(path, "no frame header before the scan");
      return out + f.substr(pos);
    }
    const bool dropped = strip && ((m >= 0xe0 && m <= 0xef) || m == 0xfe);
    if (!dropped) out += f.substr(pos, 2 + length);
    pos += 2 + length;
  }
}

// A JPEG 2000 codestream (SOC, then SIZ); a JP2 file is left to OpenJPEG.
void j2k(const std::string& f, const FrameShape& shape, const std::string& path) {
  if (f.size() >= 12 && be(f, 0, 4) == 12 && f.compare(4, 4, "jP  ") == 0) return;
  if (f.size() < 42 || be(f, 0, 2) != 0xff4f || be(f, 2, 2) != 0xff51)
    fail_file(path, "corrupt JPEG 2000 codestream in the pixel data: no SOC and SIZ markers");
  const uint32_t x = be(f, 8, 4), y = be(f, 12, 4), x0 = be(f, 16, 4), y0 = be(f, 20, 4);
  if (x0 >= x || y0 >= y || be(f, 24, 4) == 0 || be(f, 28, 4) == 0)
    fail_file(path, "corrupt JPEG 2000 codestream in the pixel data: image or tile size 0");
  check_shape(y - y0, x - x0, be(f, 40, 2), shape, "the JPEG 2000", path);
}

// RLE (PS3.5 G.3.1): a 64-byte header of the segment count and 15 offsets.
void rle(const std::string& f, const FrameShape& shape, const std::string& path) {
  const uint32_t segments = f.size() >= 64 ? le32(f, 0) : 0;
  if (segments != uint32_t(shape.bits_allocated / 8))
    fail_file(path, "corrupt RLE pixel data: " + std::to_string(segments) + " segments, the slice needs " +
                        std::to_string(shape.bits_allocated / 8));
  uint32_t previous = 63;
  for (uint32_t i = 0; i < segments; ++i) {
    const uint32_t offset = le32(f, 4 + 4 * i);
    if (offset <= previous || offset >= f.size() || (i == 0 && offset != 64))
      fail_file(path, "corrupt RLE pixel data: segment " + std::to_string(i) + " at offset " + std::to_string(offset));
    previous = offset;
  }
}

}  // namespace

std::string checked_first_fragment(const std::string& fragment, const std::string& syntax, const FrameShape& shape,
                                   const std::string& path) {
  const std::string jpeg_prefix = "1.2.840.10008.1.2.4.";
  const std::string process = syntax.compare(0, jpeg_prefix.size(), jpeg_prefix) == 0 ? syntax.substr(jpeg_prefix.size()) : "";
  if (process == "50" || process == "51" || process == "57" || process == "70") return jpeg(fragment, false, true, shape, path);
  if (process == "80" || process == "81") return jpeg(fragment, true, false, shape, path);
  if (process == "90" || process == "91") {
    j2k(fragment, shape, path);
    return fragment;
  }
  if (syntax == "1.2.840.10008.1.2.5") {
    rle(fragment, shape, path);
    return fragment;
  }
  fail_file(path, "transfer syntax " + syntax + " is not supported (native, RLE, JPEG, JPEG-LS and JPEG 2000 are)");
}

}  // namespace dtvr
