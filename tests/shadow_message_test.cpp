// The shadow-map message of pass 1 (host/slicing/shadow_message.h): a round trip in every
// wire format, and the malformed messages another rank could send, each a dtvr::Error.
#include <catch2/catch.hpp>

#include <cstring>

#include "host/core/error.h"
#include "host/slicing/shadow_message.h"

using namespace dtvr;

namespace {

constexpr Rect kGrid{0, 0, 64, 64};

Plane sample_plane() {
  Plane p;
  p.rect = {20, 10, 6, 4};
  p.values.assign(24, 1.0f);
  p.values[3] = 0.25f;
  return p;
}

// A message whose rectangle is replaced by `rect` (the first 16 bytes).
std::vector<uint8_t> with_rect(std::vector<uint8_t> message, const Rect& rect) {
  const int32_t h[4] = {rect.x0, rect.y0, rect.w, rect.h};
  std::memcpy(message.data(), h, sizeof h);
  return message;
}

}  // namespace

TEST_CASE("shadow maps survive the wire in every format", "[shadow_message]") {
  for (WireFormat f : {WireFormat::Dense, WireFormat::Sparse, WireFormat::Sparse16}) {
    const Plane p = sample_plane();
    const Plane q = unpack_plane(pack_plane(p, p.rect, f), f, kGrid);
    CHECK(q.rect.x0 == 20);
    CHECK(q.rect.h == 4);
    CHECK(q.values == p.values);
  }
}

// Found by fuzz_wire (docs/reliability.md): a 40-byte sparse message claiming a
// 65536 x 65535 rectangle made the receiver allocate 16 GiB before the decoder looked at
// the message, and a rectangle at x0 = 2^31 - 8 overflowed int in compose_maps'
// intersection. A rectangle must lie in the receiver's light grid.
TEST_CASE("a shadow map outside the receiver's light grid is an error", "[shadow_message][fuzz]") {
  const Plane p = sample_plane();
  const std::vector<uint8_t> sparse = pack_plane(p, p.rect, WireFormat::Sparse);
  for (const Rect& bad : {Rect{0, 0, 65536, 65535}, Rect{2147483640, 0, 6, 4}, Rect{-4, 0, 6, 4},
                          Rect{60, 10, 6, 4}, Rect{20, 61, 6, 4}, Rect{0, 0, -1, 4}})
    REQUIRE_THROWS_WITH(unpack_plane(with_rect(sparse, bad), WireFormat::Sparse, kGrid),
                        Catch::Contains("outside the receiver's light grid"));
  CHECK_NOTHROW(unpack_plane(with_rect(sparse, Rect{58, 60, 6, 4}), WireFormat::Sparse, kGrid));
}
