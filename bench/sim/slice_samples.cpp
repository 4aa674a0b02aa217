#include "bench/sim/slice_samples.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace dtvr {

namespace {

// The span [lo, hi] of the convex hull of `p` on the line y = yc: every segment between
// two of its points that crosses the line (the hull's edges among them). False when none.
bool row_span(const std::vector<glm::dvec2>& p, double yc, double& lo, double& hi) {
  lo = 1e300, hi = -1e300;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i; j < p.size(); ++j) {
      const glm::dvec2 &a = p[i], &b = p[j];
      if ((a.y - yc) * (b.y - yc) > 0) continue;
      if (a.y == b.y) {  // along the line (or a point on it)
        lo = std::min({lo, a.x, b.x}), hi = std::max({hi, a.x, b.x});
        continue;
      }
      const double x = a.x + (yc - a.y) / (b.y - a.y) * (b.x - a.x);
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
  return lo <= hi;
}

// Cells [x0, x1] of row y inside any of `rects` (overlaps counted once) and with their
// centre in [lo, hi].
uint64_t row_cells(const std::vector<Rect>& rects, int y, double lo, double hi) {
  const int c0 = int(std::ceil(lo - 0.5)), c1 = int(std::floor(hi - 0.5));
  std::vector<std::pair<int, int>> runs;
  for (const Rect& r : rects)
    if (!r.empty() && y >= r.y0 && y < r.y0 + r.h) {
      const int a = std::max(c0, r.x0), b = std::min(c1, r.x0 + r.w - 1);
      if (a <= b) runs.emplace_back(a, b);
    }
  std::sort(runs.begin(), runs.end());
  uint64_t n = 0;
  int end = std::numeric_limits<int>::min() / 2;  // last cell counted
  for (const auto& [a, b] : runs) {
    if (b > end) n += uint64_t(b - std::max(a, end + 1) + 1);
    end = std::max(end, b);
  }
  return n;
}

// The line q + t p (t unbounded, as clip_slab in kernels/sampling.h) inside `box`: [t0, t1],
// false when it misses.
bool line_in_box(const glm::dvec3& q, const glm::dvec3& p, const Box& box, double& t0, double& t1) {
  t0 = -1e300, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(p[a]) < 1e-12) {
      if (q[a] < box.lo[a] || q[a] > box.hi[a]) return false;
      continue;
    }
    const double u = (box.lo[a] - q[a]) / p[a], v = (box.hi[a] - q[a]) / p[a];
    t0 = std::max(t0, std::min(u, v)), t1 = std::min(t1, std::max(u, v));
  }
  return t0 <= t1;
}

// Planes k of [k0, k1] whose position lies in [lo, hi).
uint64_t planes_in(const SliceSetup& s, int k0, int k1, double lo, double hi) {
  const int a = std::max(k0, int(std::ceil((lo - s.first) / s.spacing)));
  const int b = std::min(k1, int(std::ceil((hi - s.first) / s.spacing)) - 1);
  return a <= b ? uint64_t(b - a + 1) : 0;
}

// Pass-1 samples of the texel (i, j): planes of [k0, k1] whose sample on its light ray lies
// in `box` and before the ray enters a receiver whose map holds the texel.
uint64_t texel_shadow_samples(const FrameSetup& f, const Box& box, const std::vector<Rect>& maps,
                              const std::vector<Box>& receivers, int k0, int k1, int i, int j) {
  const LightGrid& g = f.light;
  const glm::dvec3 p = f.slices.light_dir, n = f.slices.normal;
  const glm::dvec3 q = (g.u0 + (i + 0.5) * g.du) * g.u + (g.v0 + (j + 0.5) * g.dv) * g.v;
  double a0, a1, b0, b1, before = -1e300;
  if (!line_in_box(q, p, box, a0, a1)) return 0;
  for (size_t k = 0; k < maps.size(); ++k) {
    const Rect& r = maps[k];
    if (i >= r.x0 && i < r.x0 + r.w && j >= r.y0 && j < r.y0 + r.h && line_in_box(q, p, receivers[k], b0, b1))
      before = std::max(before, b0);
  }
  const double qn = glm::dot(q, n), ln = glm::dot(p, n);  // position = qn + t ln, ln > 0
  if (before <= a0) return 0;
  return planes_in(f.slices, k0, k1, qn + a0 * ln, qn + std::min(a1, before) * ln);
}

}  // namespace

uint64_t shadow_samples(const FrameSetup& f, const Box& box, const std::vector<Rect>& maps,
                        const std::vector<Box>& receivers) {
  int k0, k1;
  slice_range(f.slices, box, k0, k1);
  Rect all;
  for (const Rect& r : maps) all = unite(all, r);
  uint64_t n = 0;
  for (int j = all.y0; j < all.y0 + all.h; ++j)
    for (int i = all.x0; i < all.x0 + all.w; ++i) n += texel_shadow_samples(f, box, maps, receivers, k0, k1, i, j);
  return n;
}

uint64_t cells_in_polygon(const std::vector<glm::dvec2>& polygon, const std::vector<Rect>& rects) {
  if (polygon.empty()) return 0;
  int y0 = 1 << 30, y1 = -(1 << 30);
  for (const Rect& r : rects)
    if (!r.empty()) y0 = std::min(y0, r.y0), y1 = std::max(y1, r.y0 + r.h);
  uint64_t n = 0;
  double lo, hi;
  for (int y = y0; y < y1; ++y)
    if (row_span(polygon, y + 0.5, lo, hi)) n += row_cells(rects, y, lo, hi);
  return n;
}

uint64_t eye_samples(const FrameSetup& f, const Box& box, double position, const Rect& rect) {
  if (rect.empty()) return 0;
  const std::vector<glm::dvec3> cut = slice_polygon(f.slices.normal, position, box);
  std::vector<glm::dvec2> cells(cut.size());
  for (size_t i = 0; i < cut.size(); ++i)
    if (!screen_cell(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height, cut[i], cells[i]))
      return uint64_t(rect.w) * uint64_t(rect.h);
  return cells_in_polygon(cells, {rect});
}

uint64_t light_samples(const FrameSetup& f, const Box& box, double position, const std::vector<Rect>& rects) {
  std::vector<glm::dvec2> cells;
  for (const glm::dvec3& q : slice_polygon(f.slices.normal, position, box)) cells.push_back(light_cell(f.light, q));
  return cells_in_polygon(cells, rects);
}

}  // namespace dtvr
