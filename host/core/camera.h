// Eye rays of SPEC §3: the camera basis and the ray through each pixel centre.
#pragma once
#include <glm/glm.hpp>

#include "host/core/scene.h"

namespace dtvr {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit
};

struct CameraBasis {
  glm::dvec3 forward, right, up;  // f, r, u of SPEC §3
  double aspect = 1.0;
  double tan_half_fov = 0.0;  // perspective
  bool perspective = true;
};

// Throws dtvr::Error when `up` is parallel to the view direction or eye == target.
CameraBasis make_camera_basis(const Camera& camera, int width, int height);
Ray eye_ray(const Camera& camera, const CameraBasis& basis, int width, int height, double x,
            double y);

// Ray/box intersection: the parametric interval [t0, t1] of the ray inside the
// axis-aligned box [lo, hi], clipped to t >= 0. Returns false when the ray misses.
bool clip_ray_to_box(const Ray& ray, const glm::dvec3& lo, const glm::dvec3& hi, double& t0,
                     double& t1);

}  // namespace dtvr
