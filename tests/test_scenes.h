// Scene builders shared by the device tests and the benchmarks: small generated volumes
// and view/light configurations that cover every octant and the known failure cases of
// half-angle slicing (the 90-degree switch, backlight, a perspective eye near the volume).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "host/io/procedural.h"
#include "host/io/scene_file.h"
#include "host/methods/reference.h"
#include "host/methods/render.h"
#include "host/core/scene.h"
#include "tests/test_volumes.h"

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

// The procedural "blobs" volume, n^3 voxels, with its data range.
inline Volume blob_volume(int n) {
  Volume v = make_procedural("blobs", {n, n, n});
  v.min_max(v.range_lo, v.range_hi);
  return v;
}

// Translucency (SPEC §2b) on, with its default albedo and attenuations and `spread`.
inline void turn_on_scattering(Scene& s, double spread) {
  s.light.scattering.given = true;
  s.light.scattering.albedo = 0.8;
  s.light.scattering.indirect_attenuation = {0.3, 0.5, 0.8};
  s.light.scattering.spread = spread;
  s.light.scattering.spread_given = true;
}

// `s` rendered with `options` at every vector width: 1 (what GPUs run), 4, 8 and 16.
inline std::array<Image, 4> render_every_width(const Scene& s, const Volume& volume, RenderOptions options) {
  std::array<Image, 4> images;
  const int widths[4] = {1, 4, 8, 16};
  for (int i = 0; i < 4; ++i) {
    options.distributed.brick.vector_width = widths[i];
    images[i] = render(s, volume, options).image;
  }
  return images;
}

inline Image render_slicing(Scene s, const Volume& volume, double spacing, int light_res,
                            const std::string& device = "") {
  s.quality.slice_spacing = spacing;
  s.quality.light_resolution = light_res;
  RenderOptions o;
  o.distributed.devices = device;
  return render(s, volume, o).image;
}

// --- The cases where half-angle slicing is known to fail (tests/stability_cases_test.cpp
// asserts bounds on them, `dtvr-bench stability` sweeps them) ---

// The view of the 90-degree switch test (tests/stability_test.cpp) and the direction the
// light turns towards.
inline glm::dvec3 stability_view() { return {0.3, 1.0, -0.2}; }
inline glm::dvec3 stability_turn() { return {0.2, 0.0, 1.0}; }

inline Volume stability_blobs(int n) { return blob_volume(n); }

// light.direction at `deg` from the view direction: 0 puts the light behind the volume,
// facing the eye (the light travels against the view, p = -d), 180 behind the viewer
// (p = d), 90 is the back-to-front / front-to-back switch.
inline Scene light_angle_scene(const Volume& volume, double deg, int size) {
  return make_scene(volume, stability_view(), at_angle(stability_view(), stability_turn(), deg), size, size);
}

// A thin plate across z (thin_slab_volume) seen orthographically at `deg` from its
// normal, lit from above; the view is zoomed onto the plate's projected band so that
// the rays that graze it fill the image.
inline Scene grazing_slab_scene(const Volume& slab, int thickness, double deg, int size) {
  const double t = deg * M_PI / 180.0, phi = 20.0 * M_PI / 180.0;
  const glm::dvec3 d(std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), -std::cos(t));
  Scene s = make_scene(slab, d, glm::dvec3(0.3, -0.2, 1.0), size, size);
  const glm::dvec3 up = glm::normalize(glm::dvec3(0, 0, 1) - d.z * d);  // the camera's up
  const glm::dvec3 e = slab.extent();
  s.camera.height = 1.05 * (std::abs(up.x) * e.x + std::abs(up.y) * e.y + std::abs(up.z) * thickness);
  s.light.ambient = 0.2;
  return s;
}

// Opacity 1 (SPEC §2 clamps it to 1 - 1e-6) above TF value 0.45, ramping up from 0.25:
// with reference_distance 1 voxel a sample 0.5 voxel apart has alpha 0.999; smaller
// reference distances push sigma up to where exp(-sigma * step) underflows.
inline void set_near_opaque_tf(Scene& s, double reference_distance) {
  s.transfer_function.points = {{0.0, 1.0, 0.9, 0.7, 0.0}, {0.25, 1.0, 0.9, 0.7, 0.0},
                                {0.45, 1.0, 0.6, 0.3, 1.0}, {1.0, 0.9, 0.9, 1.0, 1.0}};
  s.transfer_function.reference_distance = reference_distance;
}

// The default TF's shape with opacity scaled to at most `a_max` per voxel.
inline void set_near_transparent_tf(Scene& s, double a_max) {
  s.transfer_function.points = {{0.0, 0.2, 0.4, 1.0, 0.0}, {0.3, 1.0, 0.6, 0.3, 0.25 * a_max},
                                {1.0, 1.0, 1.0, 0.9, a_max}};
}

// Opacity `a` in a triangle of full width `width` around TF value `center`, 0 elsewhere.
inline void set_spike_tf(Scene& s, double center, double width, double a) {
  s.transfer_function.points = {{0.0, 1.0, 1.0, 1.0, 0.0},
                                {center - 0.5 * width, 1.0, 1.0, 1.0, 0.0},
                                {center, 1.0, 0.8, 0.5, a},
                                {center + 0.5 * width, 1.0, 1.0, 1.0, 0.0},
                                {1.0, 1.0, 1.0, 1.0, 0.0}};
}

// Perspective eye on the view axis `gap` box diagonals outside the box surface, fov `fov`.
inline void make_close_eye(Scene& s, const Volume& volume, double gap, double fov) {
  const glm::dvec3 f = glm::normalize(s.camera.target - s.camera.eye), half = 0.5 * volume.extent();
  double to_surface = 1e300;  // from the centre along -f to the box surface
  for (int a = 0; a < 3; ++a)
    if (f[a] != 0.0) to_surface = std::min(to_surface, half[a] / std::abs(f[a]));
  make_perspective(s, to_surface + gap * glm::length(volume.extent()), fov);
}

// Perspective eye inside the box at `offset` from its centre, looking along the view.
inline void make_inside_eye(Scene& s, const glm::dvec3& offset, double fov) {
  const glm::dvec3 f = glm::normalize(s.camera.target - s.camera.eye);
  s.camera.projection = Projection::Perspective;
  s.camera.eye = offset;
  s.camera.target = offset + f;
  s.camera.fov_y_deg = fov;
}

inline bool all_finite(const Image& image) {
  for (float v : image.rgba)
    if (!std::isfinite(v)) return false;
  return true;
}

// RMS difference over RGBA relative to the RMS of `reference` (for dim images, whose
// absolute errors say little).
inline double relative_rms(const Image& image, const Image& reference) {
  double ref2 = 0.0;
  for (float v : reference.rgba) ref2 += double(v) * v;
  const double ref_rms = std::sqrt(ref2 / double(std::max<size_t>(1, reference.rgba.size())));
  return image_difference(image, reference).rms / std::max(ref_rms, 1e-300);
}

// Mean square of the 5-point discrete Laplacian over interior pixels and RGBA: the
// image's energy at the highest frequencies, where slice-aliasing stripes show.
inline double high_frequency_energy(const Image& im) {
  double sum = 0.0;
  size_t n = 0;
  for (int y = 1; y + 1 < im.height; ++y)
    for (int x = 1; x + 1 < im.width; ++x)
      for (int c = 0; c < 4; ++c, ++n) {
        const double l = 4.0 * im.pixel(x, y)[c] - im.pixel(x - 1, y)[c] - im.pixel(x + 1, y)[c] -
                         im.pixel(x, y - 1)[c] - im.pixel(x, y + 1)[c];
        sum += l * l;
      }
  return n ? sum / double(n) : 0.0;
}

}  // namespace dtvr::testing
