// A check of a DICOM file's element lengths before GDCM parses it (host/io/dicom_series.h).
// GDCM 3.0 allocates (and zeroes) each value by the length its header declares before it
// reads the value, so a 1 KB file whose length field says 0x9d9d9d9d made it take 2.6 GB
// before it found the file too short (found by tests/fuzz, docs/reliability.md).
#pragma once
#include <string>

namespace dtvr {

// Walks the file's data elements as GDCM reads them (the preamble and "DICM", the file
// meta group in explicit VR little endian, then the data set in the transfer syntax it
// names: explicit or implicit VR, little or big endian; sequences and items entered,
// the fragments of encapsulated pixel data skipped) and throws a one-line dtvr::Error
// naming the file and the element when a declared length runs past the end of the file.
// False for a file without the preamble's "DICM" (not a DICOM file as PS3.10 defines
// it; GDCM would guess its encoding, and the fuzzer found guesses that differ from
// any this walk could make).
// What it cannot follow (a deflated data set) it leaves to GDCM; a header cut short ends
// the walk too, since GDCM allocates nothing for it.
bool check_dicom_element_lengths(const std::string& path);

}  // namespace dtvr
