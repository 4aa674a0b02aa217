// Half-angle slicing geometry (Kniss et al. 2002; the paper's §3), pure math on the host:
// the slice normal halfway between the eye and light directions, the order of slices,
// the global slice planes shared by all bricks, the light-buffer grid over the light
// plane, and the screen/light rectangles a slice or a brick projects to (so each kernel
// launch covers only the pixels and texels that can receive samples).
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "host/core/camera.h"

namespace dtvr {

struct Box {
  glm::dvec3 lo, hi;
};

struct SliceSetup {
  glm::dvec3 view_dir;     // d: the camera's forward direction
  glm::dvec3 light_dir;    // p: the direction light travels, -light.direction
  bool front_to_back = true;  // dot(d, p) >= 0: light from behind the viewer's side
  glm::dvec3 normal;       // s: normalize(d + p) front to back, normalize(p - d) back to front
  double spacing = 1.0;    // world distance between planes
  double first = 0.0;      // position of plane 0 along `normal`
  int count = 0;           // planes first + k * spacing, k = 0 .. count - 1, processed in order

  double position(int k) const { return first + k * spacing; }
  // Ray length one slice stands for along the light ray: spacing / dot(s, p).
  double light_step() const { return spacing / glm::dot(normal, light_dir); }
};

// How the planes are oriented.
//  - HalfAngle: halfway between the eye and the light (Kniss et al.), the default.
//  - AlongLight: perpendicular to the light, for translucency's sideways spread (SPEC
//    §2b), whose Laplacian is taken across the light at equal distance along it. On
//    planes tilted against the light (half-angle ones), neighbouring texels of the light
//    buffer stand at different distances along the light, and an explicit spread between
//    them is consistent with another equation (an oblique sweep of a parabolic one): the
//    error stops falling with refinement (tests/scattering_slicer_test.cpp measured
//    1-2e-3 RMS at 45-90 degrees). The eye then crosses the planes at the angle between
//    view and light, so the spacing shrinks by |cos| of it over the half-angle cosine
//    to keep the eye's samples as close as half-angle slicing keeps them. Beyond
//    kAlongLightMinCos (66 degrees from the light's axis) the eye would meet the planes
//    too obliquely (none at all at 90) and the planes stay half-angle ones.
enum class SliceOrientation { HalfAngle, AlongLight };
constexpr double kAlongLightMinCos = 0.4;  // at most 2.1x the half-angle planes

// Slices for the whole volume box (all bricks share these planes). Processing in
// increasing k follows the light; for the eye it is front to back when front_to_back.
SliceSetup make_slice_setup(const glm::dvec3& view_dir, const glm::dvec3& light_direction,
                            const Box& volume_box, double spacing,
                            SliceOrientation orientation = SliceOrientation::HalfAngle);
// Planes [k0, k1] (inclusive) that can meet `box`; k0 > k1 when none does.
void slice_range(const SliceSetup& s, const Box& box, int& k0, int& k1);

// The polygon where plane dot(normal, p) = position cuts the box (0, or 3 to 6 points,
// unordered; enough for bounding rectangles).
std::vector<glm::dvec3> slice_polygon(const glm::dvec3& normal, double position, const Box& box);
std::vector<glm::dvec3> box_corners(const Box& box);
// `box` grown by `margin` on every side, clipped to `clip`.
Box grow_box(const Box& box, double margin, const Box& clip);
bool operator==(const Box& a, const Box& b);
Box intersect_boxes(const Box& a, const Box& b);
bool box_empty(const Box& b);  // lo > hi on some axis
// Whether some ray travelling along `dir` passes through `from` and later through `to`
// (or they overlap): the ray t * dir, t > 0, meets the Minkowski difference to - from.
bool ray_can_pass(const Box& from, const Box& to, const glm::dvec3& dir);
// The bounding box of the points from which a ray travelling along `dir` reaches `to`
// (those of `to` included), grown by `margin` and clipped to `clip`: on an axis the ray
// climbs, everything below to.hi; where it falls, everything above to.lo.
Box upstream_bounds(const Box& to, const glm::dvec3& dir, double margin, const Box& clip);

struct LightGrid {
  glm::dvec3 u, v;         // orthonormal basis of the light plane (both orthogonal to p)
  double u0 = 0, v0 = 0;   // lower corner of the grid in (u, v)
  double du = 1, dv = 1;   // texel size
  int res_u = 1, res_v = 1;
};
// A res x res grid covering the volume box's projection along the light (SPEC §4).
LightGrid make_light_grid(const glm::dvec3& light_dir, const Box& volume_box, int res);

struct Rect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  bool empty() const { return w <= 0 || h <= 0; }
};
Rect intersect(const Rect& a, const Rect& b);
Rect unite(const Rect& a, const Rect& b);  // the bounding rectangle; empty ones count for nothing

// Where the eye ray through `q` meets the image, in pixel cells (pixel x's centre at
// x + 0.5, row y's at y + 0.5); false for a perspective point at or behind the eye plane.
bool screen_cell(const Camera& camera, const CameraBasis& basis, int width, int height, const glm::dvec3& q,
                 glm::dvec2& cell);
// Where the light ray through `q` meets the light grid, in texel cells (the same convention).
glm::dvec2 light_cell(const LightGrid& grid, const glm::dvec3& q);
// Pixels whose centres can see the points (their bounding rectangle, grown by one pixel,
// clipped to the image). Perspective points at or behind the eye plane give the image.
Rect screen_rect(const Camera& camera, const CameraBasis& basis, int width, int height,
                 const std::vector<glm::dvec3>& points);
// Light texels whose bilinear footprint can touch the points (grown by one texel).
Rect light_rect(const LightGrid& grid, const std::vector<glm::dvec3>& points);

}  // namespace dtvr
