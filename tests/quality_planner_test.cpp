// quality.error_target (host/quality_planner.h): the error model's fit, and the pilot's
// choice checked against the reference integrator.
#include <catch2/catch.hpp>

#include <cmath>

#include "host/io/scene_file.h"
#include "host/methods/quality_planner.h"
#include "tests/test_scenes.h"

using namespace dtvr;
using namespace dtvr::testing;

namespace {

// RMS differences of pilots whose error images have norms c x_k^p and pairwise
// correlation rho (x_k = 8, 4, 2, 1 times x3).
struct Synthetic {
  double d0, d1, d01;
};
Synthetic synthetic(double c, double p, double rho, double x3) {
  auto e = [&](double x) { return c * std::pow(x, p); };
  auto dist = [&](double a, double b) { return std::sqrt(a * a + b * b - 2 * rho * a * b); };
  const double e0 = e(8 * x3), e1 = e(4 * x3), e3 = e(x3);
  return {dist(e0, e3), dist(e1, e3), dist(e0, e1)};
}

}  // namespace

TEST_CASE("error model: the power law is recovered from pilot differences", "[planner]") {
  for (double p : {0.5, 1.0, 2.0})
    for (double rho : {1.0, 0.5, 0.0}) {
      INFO("order " << p << ", correlation " << rho);
      const double x3 = 0.25, c = 0.02;
      const Synthetic s = synthetic(c, p, rho, x3);
      const PowerLaw law = fit_power_law(4 * x3, s.d0, s.d1, s.d01);
      const double truth1 = c * std::pow(4 * x3, p);
      // Exact for errors that only scale; for decorrelated errors the cosine of the
      // differences stands in for rho, which costs a little where the order is low.
      const double tolerance = rho == 1.0 ? 1e-6 : (p >= 1 ? 0.15 : 0.35);
      CHECK(std::abs(law.error_at_x1 / truth1 - 1) <= tolerance);
      CHECK(std::abs(law.order - p) <= (rho == 1.0 ? 1e-6 : 0.3));
      // Extrapolated to a setting finer than every pilot.
      CHECK(law.at(x3 / 2) == Approx(c * std::pow(x3 / 2, p)).epsilon(rho == 1.0 ? 1e-5 : 0.6));
      // Plain Richardson between neighbours (rho = 1 assumed) would be off by this much;
      // the fit must do better wherever the errors are decorrelated.
      if (rho == 0.0 && p >= 1) {
        const double richardson = s.d1 / (std::pow(2.0, p) * std::pow(2.0, p) - 1) * std::pow(4.0, p);
        CHECK(std::abs(law.error_at_x1 - truth1) < std::abs(richardson - truth1));
      }
    }
  // A setting that changes nothing has no error.
  CHECK(fit_power_law(1.0, 0.0, 0.0, 0.0).at(0.5) == 0.0);
}

TEST_CASE("error target: the pilot's choice meets the target against the integral", "[planner][device]") {
  Volume volume = make_procedural("blobs", {24, 24, 24});
  volume.min_max(volume.range_lo, volume.range_hi);
  const ViewLight vl = view_light_cases()[1];
  Scene scene = make_case_scene(volume, vl, 40, 40);
  scene.quality.slice_spacing = 0;  // auto
  resolve_scene(scene, volume);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = 0.1;
  const Image reference = render_reference(scene, volume, ro);
  RenderOptions o;
  o.distributed.calibrate = false;
  double previous_cost = 0;
  for (double target : {0.02, 0.005}) {
    INFO("target " << target);
    Scene s = scene;
    s.quality.error_target = target;
    const QualityChoice c = choose_quality(s, volume, o);
    REQUIRE(c.target_met);
    CHECK(c.predicted_rms <= target);
    s.quality.slice_spacing = c.slice_spacing;
    s.quality.light_resolution = c.light_resolution;
    const double error = image_difference(render(s, volume, o).image, reference).rms;
    INFO("spacing " << c.slice_spacing << ", light " << c.light_resolution << ", predicted "
                    << c.predicted_rms << ", measured " << error);
    CHECK(error <= target);
    // A tighter target never buys cheaper settings.
    const double cost = (1.0 / c.slice_spacing) * (40.0 * 40 + double(c.light_resolution) * c.light_resolution);
    CHECK(cost >= previous_cost);
    previous_cost = cost;
  }
  // Settings the scene fixes stay fixed.
  Scene fixed = scene;
  fixed.quality.error_target = 0.005;
  fixed.quality.light_resolution = 100;
  fixed.quality.light_resolution_given = true;
  CHECK(choose_quality(fixed, volume, o).light_resolution == 100);
  // Out of reach: the most accurate candidate, reported as such.
  Scene hopeless = scene;
  hopeless.quality.error_target = 1e-9;
  const QualityChoice h = choose_quality(hopeless, volume, o);
  CHECK_FALSE(h.target_met);
  CHECK(h.slice_spacing == Approx(0.125));
}
