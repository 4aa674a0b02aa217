// Linear light to 8-bit sRGB codes, the one curve of dtvr's 8-bit images (.png files,
// the viewer's PNG and JPEG frames). The formula costs a pow per channel, most of the
// time of a frame's encoding, so frames use a table that gives the formula's codes
// bit for bit, fast.
#pragma once
#include <cstdint>

namespace dtvr {

// IEC 61966-2-1's piecewise curve of `linear` clamped to [0, 1], rounded to 0..255;
// NaN gives 0.
uint8_t srgb8_by_formula(double linear);
// The same code as srgb8_by_formula for every double, by a table lookup and one
// comparison (tests/srgb8_test.cpp checks the two agree).
uint8_t srgb8(double linear);

}  // namespace dtvr
