// Checks of a compressed DICOM frame's own header against the slice, before GDCM's
// decoders see it (host/io/dicom_canonical.h): GDCM 3.0.21 asserts inside its codecs on
// some corrupt headers (a libjpeg warning while reading the JPEG header is `assert(0)`),
// so dtvr reads the header itself. These are the few fields of each format's header
// (ITU T.81 B.2, T.87 C.2.2, T.800 A.5.1, PS3.5 G.3.1); the data after them is left to
// the decoders, which report corrupt data as a failure rather than asserting.
#pragma once
#include <string>

namespace dtvr {

struct FrameShape {
  int rows = 0, columns = 0, bits_allocated = 0;
};

// The first fragment of the frame in `syntax`, as GDCM should see it: a JPEG (processes
// 1, 2-4, 14) header has its APPn and COM segments removed (they carry nothing a
// greyscale decode uses, and their version fields are what libjpeg warns about).
// Throws a one-line dtvr::Error naming `path` when the header is not that of one
// component of rows x columns (JPEG, JPEG-LS, a JPEG 2000 codestream) or an RLE header
// does not hold one segment per byte of a sample with offsets inside the fragment.
std::string checked_first_fragment(const std::string& fragment, const std::string& syntax, const FrameShape& shape,
                                   const std::string& path);

}  // namespace dtvr
