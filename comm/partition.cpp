// Partition arithmetic of the compositing strategies (see partition.h).
#include "comm/partition.h"

#include <algorithm>

#include "host/core/error.h"

namespace dtvr {

static constexpr uint64_t kPixelBytes = 4 * sizeof(float);  // interleaved RGBA

RowRange strip_rows(int height, int n, int k) {
  // 64-bit products: k * H overflows int for large images split many ways.
  RowRange r;
  r.begin = int(int64_t(k) * height / n);
  r.end = int(int64_t(k + 1) * height / n);
  return r;
}

PixelRange strip_pixels(int width, int height, int n, int k) {
  const RowRange rows = strip_rows(height, n, k);
  return PixelRange{size_t(rows.begin) * size_t(width), size_t(rows.count()) * size_t(width)};
}

PixelRect whole_image(int width, int height) { return PixelRect{0, 0, width, height}; }

PixelRect intersect(const PixelRect& a, const PixelRect& b) {
  const PixelRect r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
  return r.empty() ? PixelRect{} : r;
}

PixelRect bounding(const PixelRect& a, const PixelRect& b) {
  if (a.empty()) return b.empty() ? PixelRect{} : b;
  if (b.empty()) return a;
  return PixelRect{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

PixelRect strip_rect(int width, int height, int n, int k) {
  const RowRange rows = strip_rows(height, n, k);
  const PixelRect r{0, rows.begin, width, rows.end};
  return r.empty() ? PixelRect{} : r;
}

PixelRange clip_to_rows(PixelRange r, int width, const PixelRect& rows) {
  if (rows.empty()) return PixelRange{r.begin, 0};
  const size_t lo = std::max(r.begin, size_t(rows.y0) * size_t(width));
  const size_t hi = std::min(r.end(), size_t(rows.y1) * size_t(width));
  return hi > lo ? PixelRange{lo, hi - lo} : PixelRange{r.begin, 0};
}

int largest_power_of_two_at_most(int n) {
  if (n < 1) throw Error("largest_power_of_two_at_most: n = " + std::to_string(n));
  int m = 1;
  while (m <= n / 2) m *= 2;
  return m;
}

int fold_count(int n) { return n - largest_power_of_two_at_most(n); }

int swap_virtual_position(int pos, int n) {
  const int e = fold_count(n);
  if (pos < 2 * e) return pos % 2 ? -1 : pos / 2;
  return pos - e;
}

int swap_position(int v, int n) {
  const int e = fold_count(n);
  return v < e ? 2 * v : v + e;
}

PixelRange lower_half(PixelRange r) { return PixelRange{r.begin, r.count / 2}; }
PixelRange upper_half(PixelRange r) { return PixelRange{r.begin + r.count / 2, r.count - r.count / 2}; }

PixelRange swap_region(size_t pixels, int m, int v, int rounds) {
  PixelRange r{0, pixels};
  for (int i = 0; i < rounds && (1 << i) < m; ++i) r = (v >> i) & 1 ? upper_half(r) : lower_half(r);
  return r;
}

uint64_t header_bytes(int n) { return 28ull * uint64_t(n) * uint64_t(n - 1); }

int pipeline_final_position(int k, int n) { return (k + n - 1) % n; }

// Bytes of the gather: every finished strip not already on the root goes there.
static uint64_t gather_bytes(int width, int height, int n, int root_position,
                             int (*final_position)(int, int)) {
  uint64_t bytes = 0;
  for (int k = 0; k < n; ++k)
    if (final_position(k, n) != root_position)
      bytes += strip_pixels(width, height, n, k).count * kPixelBytes;
  return bytes;
}

uint64_t pipeline_bytes(int width, int height, int n, int root_position) {
  uint64_t bytes = header_bytes(n);
  for (int k = 0; k < n; ++k) {
    const uint64_t s = strip_pixels(width, height, n, k).count * kPixelBytes;
    bytes += (k == 0 ? uint64_t(n - 1) : uint64_t(n + k - 2)) * s;
  }
  return bytes + gather_bytes(width, height, n, root_position, pipeline_final_position);
}

uint64_t direct_send_bytes(int width, int height, int n, int root_rank) {
  uint64_t bytes = header_bytes(n);
  for (int k = 0; k < n; ++k) bytes += uint64_t(n - 1) * strip_pixels(width, height, n, k).count * kPixelBytes;
  if (n <= kAllToAllHeadersUpTo) return bytes + gather_bytes(width, height, n, root_rank, [](int k, int) { return k; });
  // The tree gather: strip k, finished on rank k, climbs popcount((k - root) mod n) hops.
  for (int k = 0; k < n; ++k)
    bytes += uint64_t(__builtin_popcount(unsigned((k - root_rank + n) % n))) *
             strip_pixels(width, height, n, k).count * kPixelBytes;
  return bytes;
}

uint64_t root_bytes(int width, int height, int n) {
  const uint64_t layer = uint64_t(width) * uint64_t(height) * kPixelBytes;
  return uint64_t(n - 1) * (28 + layer + 1);
}

}  // namespace dtvr
