// Fuzz target: messages from other ranks. The first byte picks the decoder and format:
//   bits 0-1: wire format (dense, sparse, sparse16; 3 reads as sparse16)
//   bit 2:    a shadow map (unpack_plane; bit 3: with scattered light), composed into a
//             receiver's light buffer as pass 2 does (compose_maps)
//   else:     a framelet piece (decode_values, as compositing.cpp receives one): bytes
//             1-2 the pixel count the receiver expects, byte 3 the channels (1-4)
// The rest is the message. A corrupt one must be a dtvr::Error; ASan catches any read
// past its end, UBSan any arithmetic that overflows on its rectangle.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "comm/wire_format.h"
#include "host/core/error.h"
#include "host/slicing/pass_results.h"
#include "host/slicing/shadow_message.h"

namespace {

constexpr dtvr::WireFormat kFormats[4] = {dtvr::WireFormat::Dense, dtvr::WireFormat::Sparse,
                                          dtvr::WireFormat::Sparse16, dtvr::WireFormat::Sparse16};
// The receiver's light grid and the part of it its light buffer covers.
constexpr dtvr::Rect kGrid{0, 0, 256, 256};
constexpr dtvr::Rect kBuffer{16, 8, 64, 48};

void shadow_map(const std::vector<uint8_t>& message, dtvr::WireFormat format, bool scattering) {
  const dtvr::Plane p = dtvr::unpack_plane(message, format, kGrid, scattering);
  const size_t n = size_t(p.rect.w) * size_t(p.rect.h);
  if (p.values.size() != n) std::abort();
  for (const auto& g : p.generated)
    if (g.size() != (scattering ? n : 0)) std::abort();
  std::vector<float> T, scattered[3];
  dtvr::compose_maps({p}, kBuffer, glm::dvec3(1.0, 2.0, 3.0), T, scattering ? scattered : nullptr);
}

void framelet_piece(const std::vector<uint8_t>& message, dtvr::WireFormat format, size_t count, int channels) {
  std::vector<float> out(count * size_t(channels));
  dtvr::decode_values(message.data(), message.size(), out.data(), count, channels, 0.0f, format, "piece");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const dtvr::WireFormat format = kFormats[data[0] & 3];
  try {
    if (data[0] & 4) {
      shadow_map(std::vector<uint8_t>(data + 1, data + size), format, data[0] & 8);
    } else {
      const size_t count = size_t(data[1]) | size_t(data[2]) << 8;
      framelet_piece(std::vector<uint8_t>(data + 4, data + size), format, count, 1 + data[3] % 4);
    }
  } catch (const dtvr::Error&) {
  }
  return 0;
}
