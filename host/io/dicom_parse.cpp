// The DICOM structure parser (host/io/dicom_parse.h). A recursive descent over the file's
// bytes: a data set is elements up to an end (the file's, an item's length, or an item
// delimiter); a sequence is items; every length is checked before it is used.
#include "host/io/dicom_parse.h"

#include <cstdio>
#include <cstring>

#include "host/core/error.h"
#include "host/io/file_bytes.h"

namespace dtvr {
namespace {

constexpr uint32_t kUndefined = 0xffffffffu;
constexpr uint32_t kItem = 0xfffee000u, kItemEnd = 0xfffee00du, kSequenceEnd = 0xfffee0ddu;
// Deeper than any image's sequences (the functional groups nest three deep); a bound
// that keeps the recursion's stack small whatever the file.
constexpr int kMaxDepth = 16;

std::string tag_text(uint32_t tag) {
  char text[16];
  std::snprintf(text, sizeof text, "(%04x,%04x)", tag >> 16, tag & 0xffff);
  return text;
}

bool is_vr(const uint8_t* p) { return p[0] >= 'A' && p[0] <= 'Z' && p[1] >= 'A' && p[1] <= 'Z'; }

// Whether an explicit VR has the 2-byte length form (PS3.5 table 7.1-2); any other,
// including one this table does not know, has 2 reserved bytes and a 4-byte length.
bool short_form(const std::string& vr) {
  static const char* const kShort[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO",
                                       "LT", "PN", "SH", "SL", "SS", "ST", "TM", "UI", "UL", "US"};
  for (const char* v : kShort)
    if (vr == v) return true;
  return false;
}

struct Header {
  uint32_t tag = 0;
  std::string vr;
  uint32_t length = 0;
  uint64_t size = 8;  // bytes of the header
};

class Parser {
 public:
  Parser(const std::string& path, std::vector<uint8_t> bytes) : path_(path), b_(std::move(bytes)) {}
  DicomFile run();

 private:
  [[noreturn]] void fail(const std::string& what) const { fail_file(path_, what); }
  uint32_t get(uint64_t pos, int bytes, bool big) const {
    uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= uint32_t(b_[pos + uint64_t(big ? bytes - 1 - i : i)]) << (8 * i);
    return v;
  }
  Header header(uint64_t pos, uint64_t end, bool explicit_vr) const;
  void check_fits(uint64_t pos, const Header& h, uint64_t end) const;
  void elements(DicomItem& into, uint64_t& pos, uint64_t end, bool explicit_vr, int depth, bool in_item);
  void element(DicomElement& e, const Header& h, uint64_t& pos, uint64_t end, bool explicit_vr, int depth);
  void sequence(DicomElement& e, uint64_t& pos, uint64_t end, bool explicit_vr, int depth);
  void fragments(DicomElement& e, uint64_t& pos, uint64_t end);
  uint64_t meta(DicomFile& f);

  std::string path_;
  std::vector<uint8_t> b_;
  bool big_ = false;  // the data set's byte order
};

// The header at `pos` (the caller has checked that 8 bytes are left). A VR that is not two
// capitals in an explicit data set is read as implicit, as GDCM does; that is also how the
// implicit-VR contents of an undefined-length UN value read.
Header Parser::header(uint64_t pos, uint64_t end, bool explicit_vr) const {
  Header h;
  h.tag = get(pos, 2, big_) << 16 | get(pos + 2, 2, big_);
  if (h.tag >> 16 != 0xfffe && explicit_vr && is_vr(&b_[pos + 4])) {
    h.vr.assign(reinterpret_cast<const char*>(&b_[pos + 4]), 2);
    if (short_form(h.vr)) {
      h.length = get(pos + 6, 2, big_);
      return h;
    }
    if (end - pos < 12) fail("element " + tag_text(h.tag) + " is cut inside its header (truncated?)");
    h.size = 12;
    h.length = get(pos + 8, 4, big_);
    return h;
  }
  h.length = get(pos + 4, 4, big_);
  return h;
}

void Parser::check_fits(uint64_t pos, const Header& h, uint64_t end) const {
  const uint64_t left = end - pos - h.size;
  if (h.length <= left) return;
  if (h.tag == kDicomPixelData) fail(byte_count_mismatch(h.length, left, "pixel data"));
  fail("element " + tag_text(h.tag) + " declares " + std::to_string(h.length) + " bytes, but only " +
       std::to_string(left) + " follow it in the file (truncated or corrupt?)");
}

// Elements from `pos` to `end`, or (in an undefined-length item) to the item delimiter.
void Parser::elements(DicomItem& into, uint64_t& pos, uint64_t end, bool explicit_vr, int depth, bool in_item) {
  while (pos < end) {
    if (end - pos < 8) fail("the data ends inside an element header at byte " + std::to_string(pos) + " (truncated?)");
    const Header h = header(pos, end, explicit_vr);
    if (h.tag == kItemEnd && in_item) {
      if (h.length != 0) fail("item delimiter with length " + std::to_string(h.length) + " (PS3.5 7.5.2: 0)");
      pos += 8;
      return;
    }
    if (h.tag >> 16 == 0xfffe) fail("unexpected " + tag_text(h.tag) + " outside a sequence");
    into.elements.emplace_back();
    element(into.elements.back(), h, pos, end, explicit_vr, depth);
  }
  if (in_item) fail("an item of undefined length has no item delimiter (truncated?)");
}

void Parser::element(DicomElement& e, const Header& h, uint64_t& pos, uint64_t end, bool explicit_vr, int depth) {
  e.tag = h.tag;
  e.vr = h.vr;
  const bool un = h.vr == "UN";
  const uint64_t start = pos + h.size;
  if (h.length == kUndefined) {
    pos = start;
    if (h.tag == kDicomPixelData) return fragments(e, pos, end);
    if (h.vr != "SQ" && !un && !h.vr.empty())
      fail("element " + tag_text(h.tag) + " (" + h.vr + ") has an undefined length but is not a sequence");
    return sequence(e, pos, end, explicit_vr && !un, depth);  // an undefined-length UN holds implicit VR
  }
  check_fits(pos, h, end);
  const uint64_t value_end = start + h.length;
  // A defined length whose value starts with an item is a sequence: in implicit VR, and as
  // a UN value (CP-246: a sequence written as UN, its contents implicit VR).
  const bool holds_items = (h.vr.empty() || un) && h.length >= 8 && h.tag != kDicomPixelData &&
                           (get(start, 2, big_) << 16 | get(start + 2, 2, big_)) == kItem;
  if (h.vr == "SQ" || holds_items) {
    pos = start;
    sequence(e, pos, value_end, explicit_vr && !un, depth);
    if (pos != value_end) fail("sequence " + tag_text(h.tag) + " does not end at its length");
    return;
  }
  e.value.assign(reinterpret_cast<const char*>(&b_[start]), h.length);
  pos = value_end;
}

// Items up to `end` (a defined length) or to the sequence delimiter.
void Parser::sequence(DicomElement& e, uint64_t& pos, uint64_t end, bool explicit_vr, int depth) {
  e.is_sequence = true;
  if (depth >= kMaxDepth) fail("sequence " + tag_text(e.tag) + " nested " + std::to_string(depth) + " deep (at most " +
                               std::to_string(kMaxDepth) + ")");
  while (pos < end) {
    if (end - pos < 8) fail("sequence " + tag_text(e.tag) + " ends inside an item header (truncated?)");
    const uint32_t tag = get(pos, 2, big_) << 16 | get(pos + 2, 2, big_);
    const uint32_t length = get(pos + 4, 4, big_);
    if (tag == kSequenceEnd) {
      if (length != 0) fail("sequence delimiter with length " + std::to_string(length) + " (PS3.5 7.5.2: 0)");
      pos += 8;
      return;
    }
    if (tag != kItem) fail("sequence " + tag_text(e.tag) + " holds " + tag_text(tag) + " where an item must be");
    e.items.emplace_back();
    pos += 8;
    if (length == kUndefined) {
      elements(e.items.back(), pos, end, explicit_vr, depth + 1, true);
      continue;
    }
    if (length > end - pos) fail("an item of sequence " + tag_text(e.tag) + " declares " + std::to_string(length) +
                                 " bytes, but only " + std::to_string(end - pos) + " are left (truncated or corrupt?)");
    uint64_t item_pos = pos;
    elements(e.items.back(), item_pos, pos + length, explicit_vr, depth + 1, false);
    pos += length;
  }
}

// Encapsulated pixel data (PS3.5 A.4): items of defined length, then the sequence delimiter.
void Parser::fragments(DicomElement& e, uint64_t& pos, uint64_t end) {
  e.encapsulated = true;
  for (;;) {
    if (end - pos < 8) fail("encapsulated pixel data without its sequence delimiter (truncated?)");
    const uint32_t tag = get(pos, 2, big_) << 16 | get(pos + 2, 2, big_);
    const uint32_t length = get(pos + 4, 4, big_);
    pos += 8;
    if (tag == kSequenceEnd) return;
    if (tag != kItem) fail("encapsulated pixel data holds " + tag_text(tag) + " where a fragment must be");
    if (length > end - pos) fail(byte_count_mismatch(length, end - pos, "pixel data"));
    e.fragments.emplace_back(reinterpret_cast<const char*>(&b_[pos]), length);
    pos += length;
  }
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

// The file meta group (always explicit VR little endian); returns where the data set starts.
uint64_t Parser::meta(DicomFile& f) {
  if (b_.size() < 132 || std::memcmp(&b_[128], "DICM", 4) != 0)
    fail("not a DICOM file (a series folder holds DICOM slices only)");
  uint64_t pos = 132;
  DicomItem group;
  while (b_.size() - pos >= 8 && get(pos, 2, false) == 0x0002) {
    const Header h = header(pos, b_.size(), true);
    if (h.length == kUndefined) fail("file meta element " + tag_text(h.tag) + " has an undefined length");
    group.elements.emplace_back();
    element(group.elements.back(), h, pos, b_.size(), true, kMaxDepth);
  }
  const DicomElement* syntax = group.find(0x00020010u);
  if (!syntax || trimmed(syntax->value).empty()) fail("no Transfer Syntax UID (0002,0010) in the file meta group");
  f.transfer_syntax = trimmed(syntax->value);
  if (const DicomElement* sop = group.find(0x00020002u)) f.meta_sop_class = trimmed(sop->value);
  return pos;
}

DicomFile Parser::run() {
  DicomFile f;
  uint64_t pos = meta(f);
  if (f.transfer_syntax == "1.2.840.10008.1.2.1.99") fail("a deflated data set (1.2.840.10008.1.2.1.99) is not supported");
  const bool explicit_vr = f.transfer_syntax != "1.2.840.10008.1.2";
  big_ = f.big_endian = f.transfer_syntax == "1.2.840.10008.1.2.2";
  elements(f.data_set, pos, b_.size(), explicit_vr, 0, false);
  return f;
}

}  // namespace

const DicomElement* DicomItem::find(uint32_t tag) const {
  for (const DicomElement& e : elements)
    if (e.tag == tag) return &e;
  return nullptr;
}

std::string dicom_text(const DicomElement& e) {
  std::string s = trimmed(e.value);
  size_t start = 0;
  while (start < s.size() && s[start] == ' ') ++start;
  return s.substr(start);
}

DicomFile parse_dicom_file(const std::string& path) {
  const uint64_t size = file_size_or_fail(path);
  check_fits_memory(path, size);
  return Parser(path, read_bytes(path, 0, size)).run();
}

}  // namespace dtvr
