#include "host/core/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "host/core/error.h"

namespace dtvr {

CameraBasis make_camera_basis(const Camera& camera, int width, int height) {
  CameraBasis b;
  glm::dvec3 view = camera.target - camera.eye;
  if (glm::length(view) == 0.0) throw Error("camera: eye and target coincide");
  b.forward = glm::normalize(view);
  glm::dvec3 side = glm::cross(b.forward, camera.up);
  if (glm::length(side) < 1e-9 * std::max(1.0, glm::length(camera.up)))
    throw Error("camera.up: parallel to the view direction");
  b.right = glm::normalize(side);
  b.up = glm::cross(b.right, b.forward);
  b.aspect = double(width) / double(height);
  b.perspective = camera.projection == Projection::Perspective;
  b.tan_half_fov = std::tan(camera.fov_y_deg * M_PI / 360.0);
  return b;
}

Ray eye_ray(const Camera& camera, const CameraBasis& b, int width, int height, double x, double y) {
  const double px = 2.0 * (x + 0.5) / width - 1.0;
  const double py = 1.0 - 2.0 * (y + 0.5) / height;
  Ray ray;
  if (b.perspective) {
    ray.origin = camera.eye;
    ray.direction = glm::normalize(b.forward + px * b.tan_half_fov * b.aspect * b.right +
                                   py * b.tan_half_fov * b.up);
  } else {
    ray.origin = camera.eye + (px * b.aspect * b.right + py * b.up) * (camera.height / 2.0);
    ray.direction = b.forward;
  }
  return ray;
}

bool clip_ray_to_box(const Ray& ray, const glm::dvec3& lo, const glm::dvec3& hi, double& t0,
                     double& t1) {
  t0 = 0.0;
  t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a], d = ray.direction[a];
    if (d == 0.0) {
      if (o < lo[a] || o > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o) / d, tb = (hi[a] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

}  // namespace dtvr
