// How planes of pixels travel between bricks: framelet pieces in pass 3 (4 channels,
// premultiplied RGBA, "empty" = all zero) and shadow maps in pass 1 (1 channel of
// transmittance, "empty" = 1). A brick that covers a small part of the screen or of the
// light grid leaves most of a piece empty, so sending the piece whole makes the bytes
// follow the image size instead of the content.
//
//   Dense:    every value as float32 and nothing else (what was sent before, byte for
//             byte; partition.h's byte counts hold exactly).
//   Sparse:   run lengths of empty / non-empty values, then only the non-empty ones as
//             float32, like IceT's active-pixel encoding. Lossless; when the runs would
//             cost more than they save the piece goes dense instead (a flag in the
//             header), so it is never more than 16 bytes above Dense.
//   Sparse16: as Sparse, with the values stored as IEEE half (glm::packHalf: 11
//             significant bits, relative rounding error <= 2^-11). Lossy: for bandwidth-
//             bound links; docs/performance.md gives its bytes and its error.
//
// Run lengths are written by hand: no Debian library encodes "runs of a sentinel value
// in a float array" (zlib and friends compress bytes, and cost far more time per byte).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dtvr {

enum class WireFormat { Dense, Sparse, Sparse16 };
const char* wire_format_name(WireFormat f);      // "dense", "sparse", "sparse16"
WireFormat parse_wire_format(const std::string& name);  // throws dtvr::Error

// `count` values of `channels` floats each; a value is empty when all its channels
// equal `empty`. Sparse formats start with a 16-byte header that records count and
// channels, so decode can check both; both ends must use the same format.
std::vector<uint8_t> encode_values(const float* values, size_t count, int channels, float empty,
                                   WireFormat format);
// Decodes into `out` (count * channels floats; empty values are set to `empty`). Throws
// dtvr::Error naming `what` when the message is malformed or its count or channels
// differ from the expected ones.
void decode_values(const uint8_t* bytes, size_t size, float* out, size_t count, int channels,
                   float empty, WireFormat format, const std::string& what);

}  // namespace dtvr
