// The element-length walk before GDCM (host/io/dicom_lengths.h). It reads only element
// headers (8 or 12 bytes each) and seeks over the values, so a slice is not read twice.
#include "host/io/dicom_lengths.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "host/core/error.h"
#include "host/io/file_bytes.h"

namespace dtvr {
namespace {

constexpr uint32_t kUndefined = 0xffffffffu;  // a sequence, item or pixel data ended by a delimiter
constexpr uint32_t kItem = 0xfffee000u, kSequenceEnd = 0xfffee0ddu, kPixelData = 0x7fe00010u;

// The encodings of a data set (PS3.5 section 7): VR in the header or not, byte order.
struct Encoding {
  bool explicit_vr = true;
  bool big_endian = false;
};

struct Header {
  uint32_t tag = 0;  // group << 16 | element
  char vr[3] = "";   // "" for items, delimiters and implicit VR
  uint32_t length = 0;
  uint32_t size = 8;  // bytes of the header
};

uint32_t get(const uint8_t* p, int bytes, bool big_endian) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint32_t(p[big_endian ? bytes - 1 - i : i]) << (8 * i);
  return v;
}

bool is_vr(const uint8_t* p) { return p[0] >= 'A' && p[0] <= 'Z' && p[1] >= 'A' && p[1] <= 'Z'; }

// Whether an explicit header has 2 reserved bytes and a 4-byte length: every VR but the
// ones with a 2-byte length (PS3.5 table 7.1-2), including a VR GDCM does not know,
// which it reads that way too (the fuzzer's "AA" for "AE" showed it).
bool long_form(const char* vr) {
  static const char* const kShort[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO",
                                       "LT", "PN", "SH", "SL", "SS", "ST", "TM", "UI", "UL", "US"};
  for (const char* v : kShort)
    if (std::strcmp(v, vr) == 0) return false;
  return true;
}

std::string tag_text(uint32_t tag) {
  char text[16];
  std::snprintf(text, sizeof text, "(%04x,%04x)", tag >> 16, tag & 0xffff);
  return text;
}

class Walk {
 public:
  explicit Walk(const std::string& path) : path_(path), size_(file_size_or_fail(path)), in_(path, std::ios::binary) {}
  bool run();

 private:
  bool read_at(uint64_t pos, uint8_t* out, size_t n) {
    if (pos + n > size_) return false;
    in_.seekg(std::streamoff(pos));
    return bool(in_.read(reinterpret_cast<char*>(out), std::streamsize(n)));
  }
  bool header_at(uint64_t pos, const Encoding& e, Header& h);
  uint64_t start();
  Encoding data_set_encoding();
  bool step(uint64_t& pos, const Encoding& e);
  void check_fits(uint64_t pos, const Header& h);

  std::string path_;
  uint64_t size_;
  std::ifstream in_;
  std::string syntax_;  // the transfer syntax UID of the meta group
  bool in_fragments_ = false;  // inside encapsulated pixel data: items hold bytes
};

// The header at `pos`, false if the file ends inside it. A VR that is not two capitals
// in an explicit data set is read as implicit, as GDCM's reader of explicit data sets
// does (ExplicitImplicitDataElement): that is also how the implicit-VR contents of an
// undefined-length UN value are read.
bool Walk::header_at(uint64_t pos, const Encoding& e, Header& h) {
  uint8_t b[12];
  if (!read_at(pos, b, 8)) return false;
  h = Header();
  h.tag = get(b, 2, e.big_endian) << 16 | get(b + 2, 2, e.big_endian);
  if (h.tag >> 16 != 0xfffe && e.explicit_vr && is_vr(b + 4)) {
    h.vr[0] = char(b[4]);
    h.vr[1] = char(b[5]);
    if (!long_form(h.vr)) {
      h.length = get(b + 6, 2, e.big_endian);
      return true;
    }
    if (!read_at(pos, b, 12)) return false;
    h.size = 12;
    h.length = get(b + 8, 4, e.big_endian);
    return true;
  }
  h.length = get(b + 4, 4, e.big_endian);
  return true;
}

void Walk::check_fits(uint64_t pos, const Header& h) {
  const uint64_t left = size_ - pos - h.size;
  if (h.length <= left) return;
  if (h.tag == kPixelData) fail_file(path_, byte_count_mismatch(h.length, left, "pixel data"));
  fail_file(path_, "element " + tag_text(h.tag) + " declares " + std::to_string(h.length) + " bytes, but only " +
                       std::to_string(left) + " follow it in the file (truncated or corrupt?)");
}

// Past the preamble and the file meta group, whose transfer syntax it keeps.
uint64_t Walk::start() {
  uint8_t magic[4];
  if (!read_at(128, magic, 4) || std::memcmp(magic, "DICM", 4) != 0) return 0;
  uint64_t pos = 132;
  Header h;
  const Encoding meta;  // always explicit VR little endian
  while (header_at(pos, meta, h) && h.tag >> 16 == 0x0002) {
    check_fits(pos, h);
    if (h.tag == 0x00020010u && h.length < 128) {
      uint8_t uid[128];
      read_at(pos + h.size, uid, h.length);
      syntax_.assign(reinterpret_cast<const char*>(uid), h.length);
      while (!syntax_.empty() && (syntax_.back() == '\0' || syntax_.back() == ' ')) syntax_.pop_back();
    }
    pos += h.size + h.length;
  }
  return pos;
}

Encoding Walk::data_set_encoding() {
  Encoding e;
  if (syntax_ == "1.2.840.10008.1.2") e.explicit_vr = false;
  if (syntax_ == "1.2.840.10008.1.2.2") e.big_endian = true;
  return e;
}

// One header at `pos`: checked, then entered (sequences, items, undefined lengths) or
// skipped. False where the walk ends.
bool Walk::step(uint64_t& pos, const Encoding& e) {
  Header h;
  if (!header_at(pos, e, h)) return false;
  if (h.length == kUndefined) {  // (an undefined-length UN holds implicit VR: header_at reads it)
    in_fragments_ = in_fragments_ || h.tag == kPixelData;
    pos += h.size;
    return true;
  }
  check_fits(pos, h);
  if (h.tag == kSequenceEnd) in_fragments_ = false;
  uint8_t first[4];
  // A defined length whose value starts with an item is a sequence to GDCM: in implicit
  // VR, and as a UN value (CP-246: a sequence written as UN).
  const bool maybe_sequence = !e.explicit_vr || std::strcmp(h.vr, "UN") == 0;
  const bool holds_items = maybe_sequence && h.length >= 8 && read_at(pos + h.size, first, 4) &&
                           (get(first, 2, e.big_endian) << 16 | get(first + 2, 2, e.big_endian)) == kItem;
  const bool enter = (h.tag == kItem && !in_fragments_) || std::strcmp(h.vr, "SQ") == 0 || holds_items;
  pos += h.size + (enter ? 0 : h.length);
  return true;
}

bool Walk::run() {
  if (!in_) return true;  // GDCM reports what it cannot open
  const uint64_t pos = start();
  if (pos == 0) return false;  // no "DICM" at 128: not a DICOM file (PS3.10 section 7.1)
  if (syntax_ == "1.2.840.10008.1.2.1.99") return true;  // deflated: GDCM inflates it
  const Encoding e = data_set_encoding();
  uint64_t at = pos;
  while (step(at, e)) {
  }
  return true;
}

}  // namespace

bool check_dicom_element_lengths(const std::string& path) { return Walk(path).run(); }

}  // namespace dtvr
