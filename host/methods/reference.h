// The high-accuracy reference integrator: a scalar, double-precision evaluation of the
// optical model of SPEC §2 (emission-absorption with single-scattered directional light
// and no scattering blur) through the sampling of SPEC §1 and the eye rays of SPEC §3.
// It is the ground truth the slicing renderer is measured against, so it is written for
// clarity and convergence, not speed: every eye ray is split into equal segments of at
// most `eye_step`, each segment's midpoint gives sigma, colour and light, which are held
// constant over the segment (exact for piecewise-constant media, second order for smooth
// ones), and every eye sample gets its own shadow ray, integrated by the same midpoint rule.
// With translucency on (SPEC §2b) each eye sample's light is T + S_c: T from its shadow ray
// as before, S_c from a field solved once per image on a light-aligned grid
// (scattered_light.h), so no code is shared with the slicer's light buffer.
#pragma once
#include <functional>

#include <glm/glm.hpp>

#include "host/core/camera.h"
#include "host/core/image.h"
#include "host/core/scene.h"
#include "host/core/volume.h"
#include "host/methods/scattered_light.h"

namespace dtvr {

struct ReferenceOptions {
  double eye_step = 0.0;    // world distance per eye-ray segment; <= 0: 0.25 * min spacing
  double light_step = 0.0;  // world distance per shadow-ray segment; <= 0: 0.25 * min spacing
  int threads = 0;          // worker threads over image rows; <= 0: hardware_concurrency
  // With scene.light.scattering on (SPEC §2b): the grid of the scattered light.
  ScatteredLightOptions scattering;
  // Called as rows are finished (rows done, rows in all), one call at a time though from
  // any worker thread; the caller shows progress with it (the reference prints nothing).
  std::function<void(int, int)> on_rows;
};

// The image of SPEC §2 for scene.image.width x scene.image.height pixels: float RGBA,
// premultiplied, linear, row 0 on top. Uses scene.transfer_function as it stands (call
// resolve_scene first for the reference_distance default). Throws dtvr::Error for a zero
// light direction, an empty or inconsistent volume, or a bad camera.
Image render_reference(const Scene& scene, const Volume& volume, const ReferenceOptions& opt);

// One eye ray: returns (C.rgb, A) of SPEC §2 for the ray r(t) = origin + t * direction,
// t >= 0 (direction need not be unit; the step is measured in world distance).
glm::dvec4 integrate_ray(const Scene& scene, const Volume& volume, const Ray& ray,
                         const ReferenceOptions& opt);

// T_light(p) of SPEC §2: transmittance from p towards the light (scene.light.direction,
// normalised here) to where that ray leaves the volume box. Points whose light path
// misses the box return 1. light_step <= 0 means 0.25 * min spacing.
double light_transmittance(const Scene& scene, const Volume& volume, const glm::dvec3& p,
                           double light_step);

// Difference of two images of the same size over all RGBA channels: RMS and maximum
// absolute difference. Throws dtvr::Error when the sizes differ.
struct ReferenceError {
  double rms = 0.0, max_abs = 0.0;
};
ReferenceError image_difference(const Image& a, const Image& b);

}  // namespace dtvr
