// Scene builders shared by the device tests and the benchmarks: small generated volumes
// and view/light configurations that cover every octant and the known failure cases of
// half-angle slicing (the 90-degree switch, backlight, a perspective eye near the volume).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "procedural.h"
#include "reference.h"
#include "renderer.h"
#include "scene.h"

namespace dtvr::testing {

// A scene around `volume` (not yet resolved): orthographic camera looking along
// `view_dir` at the origin, light from `light_dir`, w x h pixels.
inline Scene make_scene(const Volume& volume, const glm::dvec3& view_dir, const glm::dvec3& light_dir,
                        int w = 48, int h = 48) {
  Scene s;
  s.volume.procedural = "in-memory";
  const double radius = 0.5 * glm::length(volume.extent());
  const glm::dvec3 f = glm::normalize(view_dir);
  s.camera.projection = Projection::Orthographic;
  s.camera.eye = -f * (3.0 * radius);
  s.camera.target = glm::dvec3(0);
  s.camera.up = std::abs(f.z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
  s.camera.height = 2.1 * radius;
  s.light.direction = glm::normalize(light_dir);
  s.light.ambient = 0.0;
  s.image.width = w;
  s.image.height = h;
  s.transfer_function.points = {{0.0, 0.2, 0.4, 1.0, 0.0},
                                {0.3, 1.0, 0.6, 0.3, 0.08},
                                {1.0, 1.0, 1.0, 0.9, 0.35}};
  s.quality.early_termination = false;
  s.quality.light_resolution = 64;
  s.quality.slice_spacing = 0.5;
  resolve_scene(s, volume);
  return s;
}

inline void make_perspective(Scene& s, double distance, double fov_deg) {
  const glm::dvec3 f = glm::normalize(s.camera.target - s.camera.eye);
  s.camera.projection = Projection::Perspective;
  s.camera.eye = -f * distance;
  s.camera.fov_y_deg = fov_deg;
}

// A unit vector at `angle_deg` from `axis`, rotated towards `towards`.
inline glm::dvec3 at_angle(const glm::dvec3& axis, const glm::dvec3& towards, double angle_deg) {
  const glm::dvec3 a = glm::normalize(axis);
  const glm::dvec3 b = glm::normalize(towards - glm::dot(towards, a) * a);
  const double t = angle_deg * M_PI / 180.0;
  return std::cos(t) * a + std::sin(t) * b;
}

struct ViewLight {
  std::string name;
  glm::dvec3 view, light;  // view: camera forward; light: towards the light
  bool perspective = false;
  double distance = 0, fov = 0;  // perspective eye distance (in volume radii) and fov
};

// The configurations the convergence tests sweep: every octant of the view, the light
// in front of, beside and behind the volume, 89 and 91 degrees on either side of the
// back-to-front / front-to-back switch, and perspective eyes far and close.
inline std::vector<ViewLight> view_light_cases() {
  const glm::dvec3 v(0.3, 1.0, -0.2);
  return {
      {"headlight", v, -v + glm::dvec3(0.1, 0, 0.1)},
      {"side light 60deg", v, at_angle(-v, glm::dvec3(0, 0, 1), 60)},
      {"light at 89deg", v, at_angle(v, glm::dvec3(0.2, 0, 1), 89)},
      {"light at 91deg", v, at_angle(v, glm::dvec3(0.2, 0, 1), 91)},
      {"backlit", v, v + glm::dvec3(0.1, -0.1, 0.2)},
      {"octant -x-y-z", glm::dvec3(-1, -0.7, -0.5), glm::dvec3(0.4, -1, 0.6)},
      {"octant +x-y+z", glm::dvec3(0.8, -1, 0.6), glm::dvec3(-1, -0.3, 0.8)},
      {"perspective far", v, at_angle(-v, glm::dvec3(1, 0, 0), 45), true, 4.0, 35},
      {"perspective close", v, at_angle(-v, glm::dvec3(0, 0, 1), 70), true, 1.6, 70},
  };
}

inline Scene make_case_scene(const Volume& volume, const ViewLight& c, int w = 48, int h = 48) {
  Scene s = make_scene(volume, c.view, c.light, w, h);
  if (c.perspective) make_perspective(s, c.distance * 0.5 * glm::length(volume.extent()), c.fov);
  return s;
}

inline Image render_slicing(Scene s, const Volume& volume, double spacing, int light_res,
                            const std::string& device = "") {
  s.quality.slice_spacing = spacing;
  s.quality.light_resolution = light_res;
  RenderOptions o;
  o.distributed.devices = device;
  return render(s, volume, o).image;
}

}  // namespace dtvr::testing
