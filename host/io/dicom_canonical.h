// The elements of a slice that dtvr reads, checked and rewritten as a clean DICOM file
// for GDCM (host/io/dicom_series.h). GDCM's image reader, ImageHelper and pixel decoders
// keep their meaning (which tag holds the spacing for which SOP class, when a rescale
// applies, how unused high bits are cleared, how each transfer syntax decodes), but they
// only ever see a file dtvr wrote from values it checked: the assertions GDCM 3.0.21
// keeps in release builds (docs/reliability.md) hold for such a file.
#pragma once
#include <string>

#include "host/io/dicom_parse.h"

namespace dtvr {

// The clean file: preamble, a meta group dtvr writes, then, in Explicit VR Little Endian
// (or the file's encapsulated transfer syntax), the pixel module (samples, rows, columns,
// bits, pixel representation, photometric interpretation), the geometry (Image Position
// and Orientation, the pixel spacing tags), rescale, SOP class and modality, Philips' MR
// rescale, and the pixel data when `with_pixels`. Numbers are written back as parsed.
// Throws a one-line dtvr::Error naming `path` for a value GDCM would assert on or dtvr
// cannot read: several samples a pixel, several frames, bits that do not fit, no rows or
// pixel data, pixel data cut short, a transfer syntax dtvr does not decode, a compressed
// frame whose header disagrees with the slice, functional groups (enhanced images).
std::string canonical_dicom(const DicomFile& f, const std::string& path, bool with_pixels);

}  // namespace dtvr
