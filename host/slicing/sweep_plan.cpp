#include "host/slicing/sweep_plan.h"

#include <algorithm>

namespace dtvr {

namespace {

// The planes a sweep visits, [k0, k1], and its first eye plane e0.
struct PlaneRange {
  int k0, k1, e0;
};

PlaneRange plane_range(const FrameSetup& f, const SweepRegions& s) {
  PlaneRange p;
  int e1;
  slice_range(f.slices, s.light, p.k0, p.k1);
  slice_range(f.slices, s.eye, p.e0, e1);
  if (s.eye_pass) {
    p.k0 = std::min(p.k0, p.e0);
    p.k1 = e1;
  }
  return p;
}

Rect eye_rect(const FrameSetup& f, const std::vector<glm::dvec3>& points) {
  return screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height, points);
}

// Per plane of `p`, the union of the rectangles (`rect_of` a cell's part in `region`) of
// the visible cells the plane meets.
template <class RectOf>
std::vector<Rect> cell_rects(const FrameSetup& f, const std::vector<Box>& cells, const Box& region,
                             const PlaneRange& p, RectOf rect_of) {
  std::vector<Rect> rects(size_t(p.k1 - p.k0 + 1), Rect{});
  for (const Box& cell : cells) {
    const Box part = intersect_boxes(cell, region);
    if (box_empty(part)) continue;
    int a, b;
    slice_range(f.slices, part, a, b);
    a = std::max(a, p.k0), b = std::min(b, p.k1);
    if (a > b) continue;
    const Rect r = rect_of(box_corners(part));
    for (int k = a; k <= b; ++k) rects[k - p.k0] = unite(rects[k - p.k0], r);
  }
  return rects;
}

// The rectangle of `region`'s cut by plane k (empty when it misses), within `bounds`
// and, with cell rectangles, within plane k's.
template <class RectOf>
Rect plane_rect(const FrameSetup& f, const Box& region, int k, const Rect& bounds,
                const std::vector<Rect>& cells, const PlaneRange& p, RectOf rect_of) {
  const std::vector<glm::dvec3> polygon = slice_polygon(f.slices.normal, f.slices.position(k), region);
  if (polygon.empty()) return Rect{};
  const Rect r = intersect(rect_of(polygon), bounds);
  return cells.empty() ? r : intersect(r, cells[k - p.k0]);
}

}  // namespace

std::vector<SliceLaunch> plan_sweep(const FrameSetup& f, const SweepRegions& s) {
  if (box_empty(s.light) || (s.eye_pass && box_empty(s.eye))) return {};
  const PlaneRange p = plane_range(f, s);
  if (p.k1 < p.k0) return {};
  auto to_screen = [&](const std::vector<glm::dvec3>& points) { return eye_rect(f, points); };
  auto to_light = [&](const std::vector<glm::dvec3>& points) { return light_rect(f.light, points); };
  std::vector<Rect> cell_eye, cell_light;
  if (s.visible_cells) {
    if (s.eye_pass) cell_eye = cell_rects(f, *s.visible_cells, s.eye, p, to_screen);
    cell_light = cell_rects(f, *s.visible_cells, s.light, p, to_light);
  }
  std::vector<SliceLaunch> launches;
  for (int k = p.k0; k <= p.k1; ++k) {
    SliceLaunch l;
    l.position = float(f.slices.position(k));
    if (s.eye_pass && k >= p.e0) l.eye = plane_rect(f, s.eye, k, s.frame, cell_eye, p, to_screen);
    if (!(s.eye_pass && k == p.k1)) l.light = plane_rect(f, s.light, k, s.lrect, cell_light, p, to_light);
    launches.push_back(l);
  }
  return launches;
}

}  // namespace dtvr
