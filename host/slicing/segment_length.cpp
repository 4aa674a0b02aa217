#include "host/slicing/segment_length.h"

#include <algorithm>
#include <cmath>

namespace dtvr {

namespace {

// The eye ray's direction through image point (px, py) in [-1, 1]^2, not normalized.
glm::dvec3 eye_direction(const FrameParams& P, double px, double py) {
  const glm::dvec3 fwd(P.fwd[0], P.fwd[1], P.fwd[2]), right(P.right[0], P.right[1], P.right[2]),
      up(P.up[0], P.up[1], P.up[2]);
  return P.perspective ? fwd + px * P.tan_x * right + py * P.tan_y * up : fwd;
}

glm::dvec3 slice_normal(const FrameParams& P) {
  return glm::dvec3(P.slice_normal[0], P.slice_normal[1], P.slice_normal[2]);
}

}  // namespace

double segment_reach(const FrameSetup& f) {
  const FrameParams& P = f.params;
  const glm::dvec3 n = slice_normal(P);
  double reach = std::abs(double(P.light_step));
  for (double px : {-1.0, 0.0, 1.0})
    for (double py : {-1.0, 0.0, 1.0}) {
      const glm::dvec3 d = P.perspective ? glm::normalize(eye_direction(P, px, py)) : eye_direction(P, px, py);
      reach = std::max(reach, P.slice_spacing / std::max(std::abs(glm::dot(d, n)), 1e-3));
    }
  return reach;
}

double light_carry_reach(const FrameSetup& f) {
  if (!(f.params.light_half_step > 0)) return 0.0;
  // kernels/slice.cl: carried_extinction samples a quarter light step back; with
  // pre-integration an opaque segment's sub-samples light themselves through up to half.
  const bool sub_sampled = f.scene && f.scene->quality.sub_sampled();
  return (sub_sampled ? 0.5 : 0.25) * std::abs(double(f.params.light_step));
}

double longest_segment(const FrameSetup& f) {
  const FrameParams& P = f.params;
  const glm::dvec3 n = slice_normal(P);
  double longest = std::abs(double(P.light_step)), first = 0;
  for (double px : {-1.0, 1.0})
    for (double py : {-1.0, 1.0}) {
      const double c = glm::dot(glm::normalize(eye_direction(P, px, py)), n);
      if (first == 0) first = c;
      if (std::abs(c) < 1e-3 || c * first <= 0) return std::max(longest, glm::length(f.volume_box.hi - f.volume_box.lo));
      longest = std::max(longest, P.slice_spacing / std::abs(c));
    }
  return longest;
}

double preintegration_margin(const FrameSetup& f) { return longest_segment(f) * (1 + 1e-4) + 1e-9; }

}  // namespace dtvr
