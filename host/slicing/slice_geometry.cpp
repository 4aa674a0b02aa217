#include "host/slicing/slice_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dtvr {

std::vector<glm::dvec3> box_corners(const Box& b) {
  std::vector<glm::dvec3> c;
  for (int i = 0; i < 8; ++i)
    c.emplace_back(i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z);
  return c;
}

Box grow_box(const Box& b, double margin, const Box& clip) {
  return Box{glm::max(b.lo - margin, clip.lo), glm::min(b.hi + margin, clip.hi)};
}

bool operator==(const Box& a, const Box& b) { return a.lo == b.lo && a.hi == b.hi; }

Box intersect_boxes(const Box& a, const Box& b) { return Box{glm::max(a.lo, b.lo), glm::min(a.hi, b.hi)}; }

bool box_empty(const Box& b) { return b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z; }

bool ray_can_pass(const Box& from, const Box& to, const glm::dvec3& dir) {
  const glm::dvec3 lo = to.lo - from.hi, hi = to.hi - from.lo;
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0) {
      if (lo[a] > 0.0 || hi[a] < 0.0) return false;
      continue;
    }
    double ta = lo[a] / dir[a], tb = hi[a] / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

Box upstream_bounds(const Box& to, const glm::dvec3& dir, double margin, const Box& clip) {
  const double inf = std::numeric_limits<double>::infinity();
  Box b{to.lo - margin, to.hi + margin};
  for (int a = 0; a < 3; ++a) {
    if (dir[a] > 0.0) b.lo[a] = -inf;
    if (dir[a] < 0.0) b.hi[a] = inf;
  }
  return intersect_boxes(b, clip);
}

static void extent_along(const glm::dvec3& n, const Box& box, double& lo, double& hi) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (const glm::dvec3& c : box_corners(box)) {
    const double s = glm::dot(n, c);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
}

SliceSetup make_slice_setup(const glm::dvec3& view_dir, const glm::dvec3& light_direction,
                            const Box& volume_box, double spacing, SliceOrientation orientation) {
  SliceSetup s;
  s.view_dir = glm::normalize(view_dir);
  s.light_dir = -glm::normalize(light_direction);
  s.front_to_back = glm::dot(s.view_dir, s.light_dir) >= 0.0;
  // Either choice keeps the angle between s and both d (or -d) and p at most 45 degrees,
  // so neither the eye nor the light ray's step exceeds spacing * sqrt(2).
  s.normal = glm::normalize(s.front_to_back ? s.view_dir + s.light_dir : s.light_dir - s.view_dir);
  s.spacing = spacing;
  const double cos_view = std::abs(glm::dot(s.view_dir, s.light_dir));
  if (orientation == SliceOrientation::AlongLight && cos_view >= kAlongLightMinCos) {
    const double cos_half = std::abs(glm::dot(s.view_dir, s.normal));
    s.normal = s.light_dir;
    s.spacing = spacing * std::min(cos_view / cos_half, 1.0);
  }
  spacing = s.spacing;
  double lo, hi;
  extent_along(s.normal, volume_box, lo, hi);
  // Planes centred on the box's extent, at the exact requested spacing, covering it.
  s.count = std::max(1, int(std::ceil((hi - lo) / spacing - 1e-9)));
  s.first = 0.5 * (lo + hi) - 0.5 * (s.count - 1) * spacing;
  return s;
}

void slice_range(const SliceSetup& s, const Box& box, int& k0, int& k1) {
  double lo, hi;
  extent_along(s.normal, box, lo, hi);
  k0 = std::max(0, int(std::ceil((lo - s.first) / s.spacing - 1e-9)));
  k1 = std::min(s.count - 1, int(std::floor((hi - s.first) / s.spacing + 1e-9)));
}

std::vector<glm::dvec3> slice_polygon(const glm::dvec3& n, double position, const Box& box) {
  static const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                   {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const std::vector<glm::dvec3> c = box_corners(box);
  std::vector<glm::dvec3> out;
  for (const auto& e : edges) {
    const double a = glm::dot(n, c[e[0]]) - position, b = glm::dot(n, c[e[1]]) - position;
    if ((a <= 0 && b >= 0) || (a >= 0 && b <= 0)) {
      const double t = a == b ? 0.0 : a / (a - b);
      out.push_back(c[e[0]] + t * (c[e[1]] - c[e[0]]));
    }
  }
  return out;
}

LightGrid make_light_grid(const glm::dvec3& light_dir, const Box& volume_box, int res) {
  LightGrid g;
  const glm::dvec3 p = glm::normalize(light_dir);
  // Any axis not parallel to p seeds the basis; the least aligned one is best conditioned.
  const glm::dvec3 a = std::abs(p.x) <= std::abs(p.y) && std::abs(p.x) <= std::abs(p.z)
                           ? glm::dvec3(1, 0, 0)
                           : (std::abs(p.y) <= std::abs(p.z) ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1));
  g.u = glm::normalize(glm::cross(p, a));
  g.v = glm::cross(p, g.u);
  double ulo, uhi, vlo, vhi;
  extent_along(g.u, volume_box, ulo, uhi);
  extent_along(g.v, volume_box, vlo, vhi);
  g.res_u = g.res_v = res;
  g.u0 = ulo;
  g.v0 = vlo;
  g.du = std::max(uhi - ulo, 1e-12) / res;
  g.dv = std::max(vhi - vlo, 1e-12) / res;
  return g;
}

Rect unite(const Rect& a, const Rect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  Rect r;
  r.x0 = std::min(a.x0, b.x0);
  r.y0 = std::min(a.y0, b.y0);
  r.w = std::max(a.x0 + a.w, b.x0 + b.w) - r.x0;
  r.h = std::max(a.y0 + a.h, b.y0 + b.h) - r.y0;
  return r;
}

Rect intersect(const Rect& a, const Rect& b) {
  Rect r;
  r.x0 = std::max(a.x0, b.x0);
  r.y0 = std::max(a.y0, b.y0);
  r.w = std::min(a.x0 + a.w, b.x0 + b.w) - r.x0;
  r.h = std::min(a.y0 + a.h, b.y0 + b.h) - r.y0;
  if (r.empty()) r.w = r.h = 0;
  return r;
}

// Bounding rectangle of fractional cell coordinates (cell centres at integer + 0.5... i.e.
// coordinate c lies in cell floor(c)), grown by `grow` cells, clipped to [0, w) x [0, h).
static Rect bound(const std::vector<glm::dvec2>& cells, int w, int h, int grow) {
  if (cells.empty()) return Rect{};
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (const glm::dvec2& c : cells) {
    xlo = std::min(xlo, c.x);
    xhi = std::max(xhi, c.x);
    ylo = std::min(ylo, c.y);
    yhi = std::max(yhi, c.y);
  }
  auto clampi = [](double v, int lo, int hi) { return int(std::clamp(v, double(lo), double(hi))); };
  Rect r;
  r.x0 = clampi(std::floor(xlo) - grow, 0, w);
  r.y0 = clampi(std::floor(ylo) - grow, 0, h);
  r.w = clampi(std::floor(xhi) + grow + 1, 0, w) - r.x0;
  r.h = clampi(std::floor(yhi) + grow + 1, 0, h) - r.y0;
  if (r.empty()) r.w = r.h = 0;
  return r;
}

bool screen_cell(const Camera& camera, const CameraBasis& b, int width, int height, const glm::dvec3& q,
                 glm::dvec2& cell) {
  const glm::dvec3 v = q - camera.eye;
  double px, py;
  if (b.perspective) {
    const double z = glm::dot(v, b.forward);
    if (z <= 1e-9 * std::max(1.0, glm::length(v))) return false;
    px = glm::dot(v, b.right) / (z * b.tan_half_fov * b.aspect);
    py = glm::dot(v, b.up) / (z * b.tan_half_fov);
  } else {
    px = glm::dot(v, b.right) / (b.aspect * camera.height / 2);
    py = glm::dot(v, b.up) / (camera.height / 2);
  }
  // Inverse of px = 2 (x + 0.5) / W - 1: pixel x has its centre at cell coordinate x + 0.5.
  cell = glm::dvec2((px + 1) * width / 2, (1 - py) * height / 2);
  return true;
}

Rect screen_rect(const Camera& camera, const CameraBasis& b, int width, int height,
                 const std::vector<glm::dvec3>& points) {
  std::vector<glm::dvec2> cells(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (!screen_cell(camera, b, width, height, points[i], cells[i])) return Rect{0, 0, width, height};
  return bound(cells, width, height, 1);
}

glm::dvec2 light_cell(const LightGrid& g, const glm::dvec3& q) {
  return glm::dvec2((glm::dot(q, g.u) - g.u0) / g.du, (glm::dot(q, g.v) - g.v0) / g.dv);
}

Rect light_rect(const LightGrid& g, const std::vector<glm::dvec3>& points) {
  std::vector<glm::dvec2> cells;
  for (const glm::dvec3& q : points) cells.push_back(light_cell(g, q));
  return bound(cells, g.res_u, g.res_v, 1);
}

}  // namespace dtvr
