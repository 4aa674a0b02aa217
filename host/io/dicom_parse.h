// dtvr's own parser of a DICOM file's structure (PS3.10 file, PS3.5 encoding), used
// instead of GDCM's (host/io/dicom_series.h).
//
// Why not GDCM's reader: Debian's GDCM 3.0.21 is built with its assertions on, and its
// parser asserts on file contents (an item that does not end with its delimiter, a meta
// group whose lengths disagree, a value length it did not expect, ...): a corrupt slice
// ended dtvr with SIGABRT instead of an error line (65 of 98 inputs found by the fuzzer,
// docs/reliability.md). The structure of a DICOM file is small enough to check here:
// every length is checked against what holds it before anything is read or allocated,
// and anything malformed is a one-line dtvr::Error naming the file and the element.
// GDCM still does what it is good at: dicom_canonical.h rewrites the few elements dtvr
// needs as a clean file for GDCM's image reader and pixel decoders.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dtvr {

struct DicomItem;

// One data element. Sequences (SQ, or an implicit-VR or UN value that holds items) keep
// their items; encapsulated pixel data keeps its fragments (the Basic Offset Table first).
struct DicomElement {
  uint32_t tag = 0;  // group << 16 | element
  std::string vr;    // as in the file; "" for implicit VR
  std::string value;  // the value's bytes (in the data set's byte order); empty for a sequence
  std::vector<DicomItem> items;  // a sequence's items
  std::vector<std::string> fragments;  // encapsulated pixel data
  bool is_sequence = false, encapsulated = false;
};

struct DicomItem {
  std::vector<DicomElement> elements;  // in file order
  // The first element with `tag`, or nullptr.
  const DicomElement* find(uint32_t tag) const;
};

struct DicomFile {
  std::string transfer_syntax;  // (0002,0010), padding removed
  std::string meta_sop_class;   // (0002,0002), padding removed ("" when absent)
  bool big_endian = false;      // the data set's byte order (Explicit VR Big Endian)
  DicomItem data_set;
};

constexpr uint32_t kDicomPixelData = 0x7fe00010u;

// Parses `path`. Throws a one-line dtvr::Error naming the file: not a DICOM file (no
// "DICM" after the 128-byte preamble: PS3.10 section 7.1), no transfer syntax, a value
// longer than what holds it, a sequence or item not closed as PS3.5 section 7.5 says,
// sequences nested deeper than any image needs, a deflated data set.
DicomFile parse_dicom_file(const std::string& path);

// The value of a text element with its padding (spaces, NULs) removed.
std::string dicom_text(const DicomElement& e);

}  // namespace dtvr
