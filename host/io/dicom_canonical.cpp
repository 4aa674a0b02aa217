// The clean file GDCM reads (host/io/dicom_canonical.h): the kept elements, each checked
// against what its dictionary VR allows, then written in Explicit VR Little Endian.
#include "host/io/dicom_canonical.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "host/core/error.h"
#include "host/io/dicom_codestream.h"
#include "host/io/file_bytes.h"

namespace dtvr {
namespace {

enum class Kind { Text, US, DS, IS };

// An element GDCM's image code reads, with its dictionary VR and value count.
struct Kept {
  uint32_t tag;
  const char* vr;
  Kind kind;
  int min_values, max_values;
  const char* name;
};

// Everything GDCM's ImageReader and ImageHelper consult for a single-frame greyscale slice
// of the classic SOP classes. Left out: overlays, palettes, the z spacing (dtvr takes it
// from the positions), the ultrasound regions and the NM detector sequence (their
// geometry then takes GDCM's defaults); functional groups are refused below.
constexpr Kept kKept[] = {
    {0x00080016u, "UI", Kind::Text, 1, 1, "SOP Class UID"},
    {0x00080060u, "CS", Kind::Text, 1, 1, "Modality"},
    {0x00181164u, "DS", Kind::DS, 1, 2, "Imager Pixel Spacing"},
    {0x00182010u, "DS", Kind::DS, 1, 2, "Nominal Scanned Pixel Spacing"},
    {0x00200032u, "DS", Kind::DS, 3, 3, "Image Position (Patient)"},
    {0x00200037u, "DS", Kind::DS, 6, 6, "Image Orientation (Patient)"},
    {0x00280002u, "US", Kind::US, 1, 1, "Samples per Pixel"},
    {0x00280004u, "CS", Kind::Text, 1, 1, "Photometric Interpretation"},
    {0x00280006u, "US", Kind::US, 1, 1, "Planar Configuration"},
    {0x00280008u, "IS", Kind::IS, 1, 1, "Number of Frames"},
    {0x00280010u, "US", Kind::US, 1, 1, "Rows"},
    {0x00280011u, "US", Kind::US, 1, 1, "Columns"},
    {0x00280030u, "DS", Kind::DS, 1, 2, "Pixel Spacing"},
    {0x00280034u, "IS", Kind::IS, 2, 2, "Pixel Aspect Ratio"},
    {0x00280100u, "US", Kind::US, 1, 1, "Bits Allocated"},
    {0x00280101u, "US", Kind::US, 1, 1, "Bits Stored"},
    {0x00280102u, "US", Kind::US, 1, 1, "High Bit"},
    {0x00280103u, "US", Kind::US, 1, 1, "Pixel Representation"},
    {0x00281052u, "DS", Kind::DS, 1, 1, "Rescale Intercept"},
    {0x00281053u, "DS", Kind::DS, 1, 1, "Rescale Slope"},
    {0x30020011u, "DS", Kind::DS, 1, 2, "Image Plane Pixel Spacing"},
    {0x3004000eu, "DS", Kind::DS, 1, 1, "Dose Grid Scaling"},
};

// In the functional groups (PS3.3 C.7.6.16), the macros GDCM reads, and their elements
// (kKept's; not Spacing Between Slices: dtvr takes the z spacing from the positions).
constexpr uint32_t kGrouped[] = {0x00200032u, 0x00200037u, 0x00280030u, 0x00281052u, 0x00281053u};
constexpr uint32_t kMacros[] = {0x00209113u, 0x00209116u, 0x00289110u, 0x00289145u};

// The SOP classes whose geometry GDCM reads from the functional groups (ImageHelper's
// lists): enhanced CT, MR and PET, their legacy-converted forms, multi-frame secondary
// capture, 3D X-ray, breast tomosynthesis, segmentation, ophthalmic tomography, IVOCT.
const char* const kFunctionalGroupClasses[] = {
    "1.2.840.10008.5.1.4.1.1.2.1",    "1.2.840.10008.5.1.4.1.1.2.2",     "1.2.840.10008.5.1.4.1.1.4.1",
    "1.2.840.10008.5.1.4.1.1.4.3",    "1.2.840.10008.5.1.4.1.1.4.4",     "1.2.840.10008.5.1.4.1.1.130",
    "1.2.840.10008.5.1.4.1.1.128.1",  "1.2.840.10008.5.1.4.1.1.77.1.5.4", "1.2.840.10008.5.1.4.1.1.7.1",
    "1.2.840.10008.5.1.4.1.1.7.2",    "1.2.840.10008.5.1.4.1.1.7.3",     "1.2.840.10008.5.1.4.1.1.7.4",
    "1.2.840.10008.5.1.4.1.1.13.1.1", "1.2.840.10008.5.1.4.1.1.13.1.2",  "1.2.840.10008.5.1.4.1.1.13.1.3",
    "1.2.840.10008.5.1.4.1.1.13.1.4", "1.2.840.10008.5.1.4.1.1.13.1.5",  "1.2.840.10008.5.1.4.1.1.66.4",
    "1.2.840.10008.5.1.4.1.1.14.1",   "1.2.840.10008.5.1.4.1.1.14.2",
};

const char* const kNative[] = {"1.2.840.10008.1.2", "1.2.840.10008.1.2.1", "1.2.840.10008.1.2.2"};
constexpr const char* kExplicitLittle = "1.2.840.10008.1.2.1";

std::string tag_name(const Kept& k) {
  char text[16];
  std::snprintf(text, sizeof text, "(%04x,%04x)", k.tag >> 16, k.tag & 0xffff);
  return std::string(k.name) + " " + text;
}

std::string le(uint32_t v, int bytes) {
  std::string s;
  for (int i = 0; i < bytes; ++i) s += char((v >> (8 * i)) & 0xff);
  return s;
}

// Explicit VR little endian, defined length.
void put(std::string& out, uint32_t tag, const std::string& vr, std::string value) {
  if (value.size() % 2) value += (vr == "UI" || vr == "OB") ? '\0' : ' ';
  out += le(tag >> 16, 2) + le(tag & 0xffff, 2) + vr;
  const bool long_form = vr == "OB" || vr == "OW" || vr == "UN" || vr == "SQ";
  out += long_form ? std::string(2, '\0') + le(uint32_t(value.size()), 4) : le(uint32_t(value.size()), 2);
  out += value;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts(1);
  for (char c : text) {
    if (c == '\\')
      parts.emplace_back();
    else
      parts.back() += c;
  }
  return parts;
}

// A DS or IS value read as GDCM reads it (a stream extraction, so "1A" is 1), refused
// when a value is not a number or not finite, or the count is not the dictionary's;
// written back with every digit a double holds.
std::string numbers(const DicomElement& e, const Kept& k, const std::string& path) {
  const std::vector<std::string> parts = split(dicom_text(e));
  if (int(parts.size()) < k.min_values || int(parts.size()) > k.max_values)
    fail_file(path, tag_name(k) + " has " + std::to_string(parts.size()) + " values, not " + std::to_string(k.max_values));
  std::string out;
  for (const std::string& p : parts) {
    std::istringstream in(p);
    double v = 0;
    long long n = 0;
    const bool ok = k.kind == Kind::IS ? bool(in >> n) && std::llabs(n) < (1ll << 31) : bool(in >> v) && std::isfinite(v);
    if (!ok) fail_file(path, tag_name(k) + " value '" + p + "' is not a " + (k.kind == Kind::IS ? "32-bit integer" : "finite number"));
    std::ostringstream s;
    s.precision(17);
    if (k.kind == Kind::IS)
      s << n;
    else
      s << v;
    out += (out.empty() ? "" : "\\") + s.str();
  }
  return out;
}

// The kept element's value in little-endian explicit form; "" to leave it out (empty).
std::string kept_value(const DicomElement& e, const Kept& k, bool big_endian, const std::string& path) {
  if (e.is_sequence || e.encapsulated) fail_file(path, tag_name(k) + " is a sequence, not a " + k.vr + " value");
  if (e.value.empty()) return "";
  if (k.kind != Kind::US && dicom_text(e).empty()) return "";
  if (k.kind == Kind::Text) return e.value;
  if (k.kind != Kind::US) return numbers(e, k, path);
  if (e.value.size() != 2)
    fail_file(path, tag_name(k) + " has " + std::to_string(e.value.size()) + " bytes, not one 2-byte US value");
  return big_endian ? std::string{e.value[1], e.value[0]} : e.value;
}

struct Slice {
  int samples = 1, rows = 0, columns = 0, allocated = 0, stored = 0, high = -1, representation = 0, frames = 1;
  bool orientation = false;  // a top-level Image Orientation GDCM takes
};

int us_of(const std::string& v) { return v.size() == 2 ? uint8_t(v[0]) | uint8_t(v[1]) << 8 : -1; }

// The checks that keep GDCM's PixelFormat and codecs within what they assert.
void check_pixel_module(const Slice& s, const std::string& path) {
  if (s.samples != 1) fail_file(path, std::to_string(s.samples) + " samples a pixel (colour): dtvr reads greyscale");
  if (s.frames > 1) fail_file(path, std::to_string(s.frames) + " frames in one file: dtvr reads a series of single-frame slices");
  if (s.rows < 1 || s.columns < 1) fail_file(path, "no Rows or Columns: not an image");
  if (s.stored > s.allocated)
    fail_file(path, "Bits Stored " + std::to_string(s.stored) + " exceeds Bits Allocated " + std::to_string(s.allocated));
  if (s.allocated != 8 && s.allocated != 16 && s.allocated != 32)
    fail_file(path, "Bits Allocated " + std::to_string(s.allocated) + " is not supported (8, 16 or 32 are)");
  if (s.stored < 1 || s.high != s.stored - 1)
    fail_file(path, "Bits Stored " + std::to_string(s.stored) + " and High Bit " + std::to_string(s.high) +
                        " disagree (PS3.5 8.1.1: High Bit is Bits Stored - 1)");
  if (s.representation != 0 && s.representation != 1)
    fail_file(path, "Pixel Representation " + std::to_string(s.representation) + " is neither 0 nor 1");
}

// The pixel data element, checked against the slice, in the clean file's form.
std::string pixel_data(const DicomFile& f, const DicomElement& e, const Slice& s, const std::string& path) {
  const bool native = std::find(std::begin(kNative), std::end(kNative), f.transfer_syntax) != std::end(kNative);
  if (native == e.encapsulated)
    fail_file(path, std::string("pixel data ") + (native ? "encapsulated" : "not encapsulated") + " in transfer syntax " +
                        f.transfer_syntax);
  std::string out;
  if (native) {
    const uint64_t expected = uint64_t(s.rows) * uint64_t(s.columns) * uint64_t(s.allocated / 8);
    if (e.value.size() < expected) fail_file(path, byte_count_mismatch(expected, e.value.size(), "pixel data"));
    std::string value = e.value.substr(0, expected);
    const size_t cell = size_t(s.allocated / 8);
    if (f.big_endian && cell > 1)
      for (size_t i = 0; i + cell <= value.size(); i += cell) std::reverse(value.begin() + long(i), value.begin() + long(i + cell));
    put(out, kDicomPixelData, s.allocated > 8 ? "OW" : "OB", value);
    return out;
  }
  if (e.fragments.size() < 2) fail_file(path, "encapsulated pixel data without a frame");
  const FrameShape shape{s.rows, s.columns, s.allocated};
  out += le(0x7fe0, 2) + le(0x0010, 2) + "OB" + std::string(2, '\0') + le(0xffffffffu, 4);
  for (size_t i = 0; i < e.fragments.size(); ++i) {
    std::string fragment = i == 1 ? checked_first_fragment(e.fragments[i], f.transfer_syntax, shape, path) : e.fragments[i];
    if (fragment.size() % 2) fragment += '\0';
    out += le(0xfffe, 2) + le(0xe000, 2) + le(uint32_t(fragment.size()), 4) + fragment;
  }
  return out + le(0xfffe, 2) + le(0xe0dd, 2) + le(0, 4);
}

void note(Slice& s, uint32_t tag, const std::string& v) {
  if (tag == 0x00280002u) s.samples = us_of(v);
  if (tag == 0x00280010u) s.rows = us_of(v);
  if (tag == 0x00280011u) s.columns = us_of(v);
  if (tag == 0x00280100u) s.allocated = us_of(v);
  if (tag == 0x00280101u) s.stored = us_of(v);
  if (tag == 0x00280102u) s.high = us_of(v);
  if (tag == 0x00280103u) s.representation = us_of(v);
  if (tag == 0x00280008u) s.frames = std::stoi(v);
}

// The file meta group: version, SOP class and transfer syntax, after its group length.
std::string meta_group(const std::string& sop_class, const std::string& syntax) {
  std::string group;
  put(group, 0x00020001u, "OB", std::string("\0\1", 2));
  if (!sop_class.empty()) put(group, 0x00020002u, "UI", sop_class);
  put(group, 0x00020010u, "UI", syntax);
  std::string out(128, '\0');
  out += "DICM";
  put(out, 0x00020000u, "UL", le(uint32_t(group.size()), 4));
  return out + group;
}

bool is_native(const std::string& syntax) {
  return std::find(std::begin(kNative), std::end(kNative), syntax) != std::end(kNative);
}

// Whether GDCM's DirectionCosines takes these six values once normalized (IsValid: unit
// vectors, dot product under 1e-3), with half its tolerance so that rounding cannot
// differ: ImageHelper asserts when an enhanced image's only orientation is not valid.
bool valid_cosines(const std::string& text) {
  double v[6] = {0, 0, 0, 0, 0, 0};
  std::istringstream in(text);
  for (double& x : v) {
    in >> x;
    in.ignore(1);
  }
  for (int a = 0; a < 6; a += 3) {
    const double n = std::sqrt(v[a] * v[a] + v[a + 1] * v[a + 1] + v[a + 2] * v[a + 2]);
    if (!(n > 0)) return false;
    for (int i = a; i < a + 3; ++i) v[i] /= n;
  }
  const double dot = v[0] * v[3] + v[1] * v[4] + v[2] * v[5];
  return std::fabs(dot) < 0.5e-3;
}

std::string item_of(const std::string& elements) { return le(0xfffe, 2) + le(0xe000, 2) + le(uint32_t(elements.size()), 4) + elements; }

// A functional groups sequence as GDCM should see it: its first item (dtvr reads single
// frames), in it the four macros GDCM reads, each its first item with the kept elements.
// A sequence or macro without items is left out, as GDCM asserts on an empty one.
std::string functional_groups(const DicomElement& groups, bool big_endian, const std::string& path, bool& orientation,
                              bool& spacing) {
  if (!groups.is_sequence || groups.items.empty()) return "";
  std::string macros;
  for (uint32_t tag : kMacros) {
    const DicomElement* macro = groups.items[0].find(tag);
    if (!macro || !macro->is_sequence || macro->items.empty()) continue;
    std::string elements;
    for (uint32_t grouped : kGrouped) {
      const Kept& k = *std::find_if(std::begin(kKept), std::end(kKept), [&](const Kept& x) { return x.tag == grouped; });
      const DicomElement* e = macro->items[0].find(k.tag);
      const std::string v = e ? kept_value(*e, k, big_endian, path) : "";
      if (v.empty()) continue;
      orientation = orientation || (tag == 0x00209116u && k.tag == 0x00200037u);
      spacing = spacing || (tag == 0x00289110u && k.tag == 0x00280030u);
      put(elements, k.tag, k.vr, v);
    }
    put(macros, tag, "SQ", item_of(elements));
  }
  std::string out;
  put(out, groups.tag, "SQ", item_of(macros));
  return out;
}

}  // namespace

std::string canonical_dicom(const DicomFile& f, const std::string& path, bool with_pixels) {
  const DicomItem& ds = f.data_set;
  std::string body;
  Slice s;
  std::string sop_class = f.meta_sop_class;
  for (const Kept& k : kKept) {
    const DicomElement* e = ds.find(k.tag);
    const std::string v = e ? kept_value(*e, k, f.big_endian, path) : "";
    if (v.empty()) continue;
    note(s, k.tag, v);
    if (k.tag == 0x00200037u) s.orientation = valid_cosines(v);
    if (k.tag == 0x00080016u) sop_class = dicom_text(*e);
    put(body, k.tag, k.vr, v);
  }
  check_pixel_module(s, path);
  // GDCM asserts on functional groups it finds incomplete; in other classes it ignores them.
  const bool grouped = std::find(std::begin(kFunctionalGroupClasses), std::end(kFunctionalGroupClasses), sop_class) !=
                       std::end(kFunctionalGroupClasses);
  if (grouped) {
    // ImageHelper asserts (ComputeZSpacingFromIPP) when such a class has a Pixel Spacing in
    // its functional groups but no orientation it takes.
    bool orientation = s.orientation, spacing = false;
    for (uint32_t tag : {0x52009229u, 0x52009230u})
      if (const DicomElement* g = ds.find(tag)) body += functional_groups(*g, f.big_endian, path, orientation, spacing);
    if (spacing && !orientation)
      fail_file(path, "no Image Orientation (Patient) (0020,0037) in an enhanced image (SOP class " + sop_class + ")");
  }
  const DicomElement* pixels = ds.find(kDicomPixelData);
  if (!pixels) fail_file(path, "no Pixel Data (7fe0,0010): not an image");
  const std::string pixel_element = pixel_data(f, *pixels, s, path);  // checked in both passes
  if (with_pixels) body += pixel_element;
  // The meta group keeps the file's own Media Storage SOP Class: GDCM weighs it against
  // the data set's SOP Class (MediaStorage::SetFromFile) as it did for the file.
  return meta_group(f.meta_sop_class, is_native(f.transfer_syntax) ? kExplicitLittle : f.transfer_syntax) + body;
}

}  // namespace dtvr
