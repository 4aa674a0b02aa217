#include "host/slicing/shadow_message.h"

#include <algorithm>
#include <cstring>

#include "host/core/error.h"

namespace dtvr {

// A shadow map message: the rectangle (4 int32), then the transmittance (1 channel,
// empty = 1); with translucency a uint32 byte count of that part comes first and the
// scattered light b_rgb (3 channels, empty = 0) follows.
std::vector<uint8_t> pack_plane(const Plane& plane, const Rect& part, WireFormat format) {
  const size_t n = size_t(part.w) * part.h;
  const bool scattering = !plane.generated[0].empty();
  std::vector<float> values(n), generated(scattering ? n * 3 : 0);
  for (int j = 0; j < part.h; ++j) {
    const size_t from = size_t(part.y0 - plane.rect.y0 + j) * plane.rect.w + (part.x0 - plane.rect.x0);
    std::copy_n(&plane.values[from], part.w, &values[size_t(j) * part.w]);
    for (int i = 0; scattering && i < part.w; ++i)  // interleaved b_rgb, as the wire takes channels
      for (int c = 0; c < 3; ++c) generated[(size_t(j) * part.w + i) * 3 + c] = plane.generated[c][from + i];
  }
  const std::vector<uint8_t> body = encode_values(values.data(), values.size(), 1, 1.0f, format);
  std::vector<uint8_t> out(16);
  const int32_t header[4] = {part.x0, part.y0, part.w, part.h};
  std::memcpy(out.data(), header, 16);
  if (scattering) {
    const uint32_t body_bytes = uint32_t(body.size());
    out.resize(20);
    std::memcpy(out.data() + 16, &body_bytes, 4);
  }
  out.insert(out.end(), body.begin(), body.end());
  if (scattering) {
    const std::vector<uint8_t> s = encode_values(generated.data(), n, 3, 0.0f, format);
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

namespace {

// Compared in 64 bits: x0 + w of a corrupt message can overflow int.
bool inside(const Rect& r, const Rect& grid) {
  return r.w >= 0 && r.h >= 0 && r.x0 >= grid.x0 && r.y0 >= grid.y0 &&
         int64_t(r.x0) + r.w <= int64_t(grid.x0) + grid.w && int64_t(r.y0) + r.h <= int64_t(grid.y0) + grid.h;
}

}  // namespace

Plane unpack_plane(const std::vector<uint8_t>& bytes, WireFormat format, const Rect& grid, bool scattering) {
  const size_t head = scattering ? 20 : 16;
  if (bytes.size() < head) throw Error("shadow map message too short");
  int32_t h[4];
  std::memcpy(h, bytes.data(), 16);
  Plane p;
  p.rect = Rect{h[0], h[1], h[2], h[3]};
  if (!inside(p.rect, grid))
    throw Error("shadow map message: its rectangle (" + std::to_string(p.rect.x0) + ", " + std::to_string(p.rect.y0) +
                ") " + std::to_string(p.rect.w) + "x" + std::to_string(p.rect.h) + " lies outside the receiver's light grid");
  const size_t n = size_t(p.rect.w) * p.rect.h;
  size_t body = bytes.size() - head;
  if (scattering) {
    uint32_t b;
    std::memcpy(&b, bytes.data() + 16, 4);
    if (b > body) throw Error("shadow map message: its transmittance overruns the message");
    body = b;
  }
  p.values.resize(n);
  decode_values(bytes.data() + head, body, p.values.data(), n, 1, 1.0f, format, "shadow map message");
  if (!scattering) return p;
  std::vector<float> g(n * 3);
  decode_values(bytes.data() + head + body, bytes.size() - head - body, g.data(), n, 3, 0.0f, format,
                "shadow map message (scattered light)");
  for (int c = 0; c < 3; ++c) {
    p.generated[c].resize(n);
    for (size_t i = 0; i < n; ++i) p.generated[c][i] = g[i * 3 + c];
  }
  return p;
}

}  // namespace dtvr
