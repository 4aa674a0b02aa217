#include "host/cli/orbit_frame.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "host/core/camera.h"

namespace dtvr {

Scene orbit_frame(const Scene& scene, int i, int frames) {
  const CameraBasis b = make_camera_basis(scene.camera, scene.image.width, scene.image.height);
  const double t = frames > 0 ? double(i) / frames : 0.0;
  // Turning the volume by R equals turning eye, target, up and light by R^-1 about the
  // volume's centre (the origin).
  const glm::dmat4 r = glm::rotate(glm::dmat4(1), -2 * M_PI * t, b.up) *
                       glm::rotate(glm::dmat4(1), -M_PI * t, b.right);
  auto turn = [&](const glm::dvec3& v, double w) { return glm::dvec3(r * glm::dvec4(v, w)); };
  Scene s = scene;
  s.camera.eye = turn(scene.camera.eye, 1);
  s.camera.target = turn(scene.camera.target, 1);
  s.camera.up = turn(b.up, 0);
  s.light.direction = glm::normalize(turn(scene.light.direction, 0));
  return s;
}

}  // namespace dtvr
