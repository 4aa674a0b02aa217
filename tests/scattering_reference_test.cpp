// Tests of the reference's translucency (SPEC §2b; host/methods/scattered_light.h)
// against closed forms, so each fails if the solver breaks:
//  - a homogeneous box lit along z with no spread: S_c = albedo / (1 - k_c) *
//    (e^{-k_c tau} - e^{-tau}) at optical depth tau, per channel (k = 1 included);
//  - behind a slit in an opaque mask, the scattered light's sideways variance grows by
//    spread^2 * E[tau - tau'] (the heat equation's 2 D dq with D = spread^2 sigma / 2),
//    where tau' is the depth the light was scattered at;
//  - without spread T + S_c <= 1; albedo 0 renders the shadows-only image bit for bit;
//    the solver converges as its grid is refined, for an oblique light too.
#include <catch2/catch.hpp>

#include <cmath>

#include "host/core/error.h"
#include "host/io/procedural.h"
#include "host/io/scene_file.h"
#include "host/methods/reference.h"
#include "host/methods/scattered_light.h"
#include "tests/test_volumes.h"

using namespace dtvr;

namespace {

constexpr double kA = 0.1;  // opacity per unit distance of the homogeneous medium
const double kSigma = -std::log(1.0 - kA);

Scene scattering_scene(const glm::dvec3& k, double spread) {
  Scene s;
  s.transfer_function.points = {{0, 1, 1, 1, kA}, {1, 1, 1, 1, kA}};
  s.transfer_function.reference_distance = 1.0;
  s.light.direction = {0, 0, 1};
  s.light.scattering.given = true;
  s.light.scattering.albedo = 0.7;
  s.light.scattering.indirect_attenuation = k;
  s.light.scattering.spread = spread;
  s.light.scattering.spread_given = true;
  return s;
}

double closed_form_s(double albedo, double k, double tau) {
  if (k == 1.0) return albedo * tau * std::exp(-tau);
  return albedo / (1.0 - k) * (std::exp(-k * tau) - std::exp(-tau));
}

// Mean and variance over x of S_r along a line at height z, y = 0.
void lateral_moments(const ScatteredLightField& f, double z, double half_width, double& mass,
                     double& mean, double& variance) {
  double m0 = 0, m1 = 0, m2 = 0;
  const double dx = 0.05;
  for (double x = -half_width; x <= half_width; x += dx) {
    const double s = f.at({x, 0.0, z}).r;
    m0 += s;
    m1 += s * x;
    m2 += s * x * x;
  }
  mass = m0 * dx;
  mean = m1 / m0;
  variance = m2 / m0 - mean * mean;
}

}  // namespace

TEST_CASE("scattering reference: homogeneous box without spread matches the closed form",
          "[reference][scattering]") {
  const Volume vol = testing::float_volume({16, 16, 16}, glm::dvec3(1.0), [](int, int, int) { return 1.0; });
  const glm::dvec3 k(0.3, 0.6, 1.0);
  const Scene scene = scattering_scene(k, 0.0);
  ScatteredLightOptions opt;
  opt.step = 0.25;
  const ScatteredLightField field(scene, vol, opt);
  CHECK(field.max_substeps() == 0);
  // On the grid's planes (every 0.25 from the entry at z = 8) the march is exact but for
  // float storage; between planes, linear interpolation adds at most h^2 / 8 |S''|.
  double worst_on_plane = 0, worst_between = 0;
  for (double z : {7.75, 7.9, 5.0, 1.25, 1.3, -3.75, -3.7, -7.75, -7.9}) {
    const double tau = kSigma * (8.0 - z);  // the light enters at z = +8
    const bool on_plane = std::abs(std::remainder(z, 0.25)) < 1e-9;
    const glm::dvec3 s = field.at({1.1, -2.3, z});
    for (int c = 0; c < 3; ++c) {
      const double err = std::abs(s[c] - closed_form_s(0.7, k[c], tau));
      (on_plane ? worst_on_plane : worst_between) = std::max(on_plane ? worst_on_plane : worst_between, err);
    }
  }
  const double bound = 0.25 * 0.25 / 8 * kSigma * kSigma * 0.7 * 2.0;  // |S''| <= albedo (1 + k) sigma^2
  INFO("largest error on planes " << worst_on_plane << ", between " << worst_between << " (bound " << bound << ")");
  CHECK(worst_on_plane < 1e-6);
  CHECK(worst_between < bound);
  // Before the light enters S is 0; after it leaves, S keeps its exit value.
  CHECK(field.at({0, 0, 20.0}).r == 0.0);
  CHECK(field.at({0, 0, -20.0}).r == Approx(field.at({0, 0, -8.0}).r).epsilon(1e-9));
}

TEST_CASE("scattering reference: sideways variance grows by spread^2 per optical depth",
          "[reference][scattering]") {
  // 48 x 48 x 40 voxels: an opaque mask (z >= 12) with an empty slit |x| < 2 across all
  // of y, the homogeneous medium below it (z < 12). Wide in x and y, so that the spread
  // light stays clear of the box's sides, where it would leave the medium.
  const glm::ivec3 d(48, 48, 40);
  const Volume vol = testing::float_volume(d, glm::dvec3(1.0), [&](int i, int, int k) {
    const double x = i + 0.5 - 0.5 * d.x;
    if (k < 32) return 0.5;              // the medium
    return std::abs(x) < 2.0 ? 0.0 : 1.0;  // the slit, the mask
  });
  Scene scene = scattering_scene(glm::dvec3(1.0), 1.5);
  // Value 0 is empty, 0.5 the medium (a = kA), 1 the mask (a = 0.95: tau 24 over 8 voxels).
  scene.transfer_function.points = {{0, 1, 1, 1, 0}, {0.5, 1, 1, 1, kA}, {1, 1, 1, 1, 0.95}};
  ScatteredLightOptions opt;
  opt.step = 0.25;
  const ScatteredLightField field(scene, vol, opt);
  CHECK(field.max_substeps() > 1);
  // Between two depths z1 > z2 of the uniform medium below (optical depth D between
  // them), with k = 1, what was at z1 is spread (variance + spread^2 D) and attenuated
  // (e^{-D}), and what is scattered in between has mass albedo M_T D e^{-D} (M_T: the
  // direct light's mass at z1, from the reference's own shadow rays) and, having been
  // scattered at depths uniformly weighted over D, variance V_T + spread^2 D / 2.
  const double s = 1.5, z1 = 4.0, z2 = -14.0, D = kSigma * (z1 - z2);
  double mass1, mean1, var1, mass2, mean2, var2;
  lateral_moments(field, z1, 23.5, mass1, mean1, var1);
  lateral_moments(field, z2, 23.5, mass2, mean2, var2);
  double mt = 0, mt2 = 0;
  for (double x = -23.5; x <= 23.5; x += 0.05) {
    const double t = light_transmittance(scene, vol, {x, 0.0, z1}, 0.05);
    mt += t * 0.05;
    mt2 += t * x * x * 0.05;
  }
  const double var_t = mt2 / mt;
  const double old_mass = mass1 * std::exp(-D), new_mass = 0.7 * mt * D * std::exp(-D);
  const double want_var = (old_mass * (var1 + s * s * D) + new_mass * (var_t + s * s * D / 2)) / (old_mass + new_mass);
  INFO("mass " << mass1 << " -> " << mass2 << " want " << old_mass + new_mass << "; variance " << var1 << " -> "
               << var2 << " want " << want_var);
  CHECK(std::abs(mean1) < 1e-6);
  CHECK(mass2 == Approx(old_mass + new_mass).epsilon(0.02));  // 3.5% at step 0.5, 1.2% at 0.25
  CHECK(var2 == Approx(want_var).epsilon(0.01));
  // and the spread did something: without it the variance would stay near var1
  CHECK(var2 - var1 > 0.5 * s * s * D / 2);
}

TEST_CASE("scattering reference: without spread T + S stays at or below 1", "[reference][scattering]") {
  Volume vol = make_procedural("blobs", {32, 32, 32});
  vol.min_max(vol.range_lo, vol.range_hi);
  Scene scene = scattering_scene(glm::dvec3(0.0, 0.5, 1.0), 0.0);
  scene.transfer_function.points = {{0, 1, 1, 1, 0}, {0.3, 1, 1, 1, 0.05}, {1, 1, 1, 1, 0.6}};
  scene.light.direction = glm::normalize(glm::dvec3(0.4, -0.3, 0.8));
  ScatteredLightOptions opt;
  opt.step = 0.5;
  const ScatteredLightField field(scene, vol, opt);
  double most = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec3 p(std::fmod(i * 7.31, 32.0) - 16.0, std::fmod(i * 3.77, 32.0) - 16.0,
                       std::fmod(i * 5.13, 32.0) - 16.0);
    const double t = light_transmittance(scene, vol, p, 0.1);
    const glm::dvec3 s = field.at(p);
    most = std::max({most, t + s.r, t + s.g, t + s.b});
    REQUIRE(s.r >= 0.0);
  }
  INFO("largest T + S " << most);
  CHECK(most <= 1.0 + 1e-3);
}

TEST_CASE("scattering reference: albedo 0 renders the shadows-only image bit for bit",
          "[reference][scattering]") {
  Volume vol = make_procedural("blobs", {24, 24, 24});
  vol.min_max(vol.range_lo, vol.range_hi);
  Scene plain = scattering_scene(glm::dvec3(0.3, 0.5, 0.8), 2.0);
  plain.light.scattering = Scattering{};
  plain.camera.eye = {20, -60, 15};
  plain.light.direction = glm::normalize(glm::dvec3(-0.5, 0.2, 0.8));
  plain.image.width = plain.image.height = 24;
  Scene zero = plain;
  zero.light.scattering.given = true;
  zero.light.scattering.albedo = 0.0;
  Scene on = zero;
  on.light.scattering.albedo = 0.8;
  const Image a = render_reference(plain, vol, {});
  const Image b = render_reference(zero, vol, {});
  const Image c = render_reference(on, vol, {});
  CHECK(a.rgba == b.rgba);
  // and the switch does something: scattering adds light
  CHECK(image_difference(a, c).max_abs > 1e-3);
}

TEST_CASE("scattering reference: the field converges as its grid is refined", "[reference][scattering]") {
  Volume vol = make_procedural("blobs", {24, 24, 24});
  vol.min_max(vol.range_lo, vol.range_hi);
  Scene scene = scattering_scene(glm::dvec3(0.3, 0.5, 0.8), 2.0);
  scene.transfer_function.points = {{0, 1, 1, 1, 0}, {0.3, 1, 1, 1, 0.1}, {1, 1, 1, 1, 0.5}};
  scene.light.direction = glm::normalize(glm::dvec3(0.5, -0.4, 0.75));  // oblique
  std::vector<ScatteredLightField> fields;
  for (double step : {1.0, 0.5, 0.25}) {
    ScatteredLightOptions opt;
    opt.step = step;
    fields.emplace_back(scene, vol, opt);
  }
  // Differences between successive grids at fixed points shrink: the coarse-medium and
  // medium-fine difference ratio is the convergence factor (4 for second order, 2 for first).
  double d01 = 0, d12 = 0;
  for (int i = 0; i < 500; ++i) {
    const glm::dvec3 p(std::fmod(i * 7.31, 20.0) - 10.0, std::fmod(i * 3.77, 20.0) - 10.0,
                       std::fmod(i * 5.13, 20.0) - 10.0);
    for (int c = 0; c < 3; ++c) {
      d01 = std::max(d01, std::abs(fields[0].at(p)[c] - fields[1].at(p)[c]));
      d12 = std::max(d12, std::abs(fields[1].at(p)[c] - fields[2].at(p)[c]));
    }
  }
  INFO("max differences " << d01 << " then " << d12);
  CHECK(d12 > 0.0);
  CHECK(d01 / d12 > 1.8);
}

TEST_CASE("scene: light.scattering keys, defaults and errors", "[scene][scattering]") {
  const auto parse = [](const std::string& light) {
    return parse_scene(nlohmann::json::parse(R"({"volume": {"procedural": "blobs", "dims": [8, 8, 8]},
      "transfer_function": {"points": [[0, 1, 1, 1, 0], [1, 1, 1, 1, 0.5]]},
      "camera": {"projection": "perspective", "eye": [0, -100, 0], "target": [0, 0, 0], "fov_y_deg": 30},
      "light": )" + light + R"(, "image": {"width": 8, "height": 8}})"), ".");
  };
  const Scene off = parse(R"({"direction": [0, 0, 1]})");
  CHECK_FALSE(off.light.scattering.on());
  Scene s = parse(R"({"direction": [0, 0, 1], "scattering": {}})");
  CHECK(s.light.scattering.on());
  CHECK(s.light.scattering.albedo == 0.8);
  CHECK(s.light.scattering.indirect_attenuation == glm::dvec3(0.3, 0.5, 0.8));
  Volume v;
  v.spacing = {0.5, 0.7, 0.9};
  resolve_scene(s, v);
  CHECK(s.light.scattering.spread == 1.0);  // 2 x the smallest spacing
  s = parse(R"({"direction": [0, 0, 1], "scattering": {"albedo": 0.5, "indirect_attenuation": [0.1, 0.2, 0.3], "spread": 0}})");
  resolve_scene(s, v);
  CHECK(s.light.scattering.spread == 0.0);
  CHECK(s.light.scattering.albedo == 0.5);
  CHECK_FALSE(parse(R"({"direction": [0, 0, 1], "scattering": {"albedo": 0}})").light.scattering.on());
  const auto error_of = [&](const std::string& light) {
    try {
      parse(light);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(error_of(R"({"direction": [0, 0, 1], "scattering": {"albedo": 1.5}})"),
             Catch::StartsWith("light.scattering.albedo:"));
  CHECK_THAT(error_of(R"({"direction": [0, 0, 1], "scattering": {"indirect_attenuation": [0.1, 2, 0.3]}})"),
             Catch::StartsWith("light.scattering.indirect_attenuation"));
  CHECK_THAT(error_of(R"({"direction": [0, 0, 1], "scattering": {"spread": -1}})"),
             Catch::StartsWith("light.scattering.spread:"));
  CHECK_THAT(error_of(R"({"direction": [0, 0, 1], "scattering": {"blur": 1}})"),
             Catch::StartsWith("light.scattering.blur: unknown key"));
  CHECK_THAT(error_of(R"({"direction": [0, 0, 1], "scattering": 3})"),
             Catch::StartsWith("light.scattering: expected an object"));
}
