// Tests of the reference integrator (host/reference.h) against closed forms of the
// SPEC §2 model, so each one fails if the integrator breaks: a homogeneous box lit
// along z (exact for any step), a light facing the eye (T_light varies along the ray),
// ambient 1, zero opacity, shadow-ray transmittance for axis and oblique lights, rays
// that start inside the box, thread independence, and second-order self-convergence on
// a smooth volume (which also reports the estimated error of the finest render).
#include <catch2/catch.hpp>

#include "tests/test_volumes.h"

#include <chrono>
#include <cmath>
#include <cstring>

#include "host/core/camera.h"
#include "host/core/error.h"
#include "host/methods/reference.h"

using namespace dtvr;

namespace {

template <class F>
Volume float_volume(glm::ivec3 d, F f) {
  return dtvr::testing::float_volume(d, glm::dvec3(1.0), f);
}

// 16^3 voxels of 1.0, spacing 1: the box is [-8, 8]^3.
Volume constant_volume() {
  return float_volume({16, 16, 16}, [](int, int, int) { return 1.0; });
}

const glm::dvec3 kRgb(1.0, 0.5, 0.25);
const double kA = 0.1;
const double kSigma = -std::log(1.0 - kA);  // reference_distance 1

// Constant TF, light from +z, orthographic view along +y of the whole box.
// Pixel centres sit at 0.75 * (i + 0.5) - 12: never on the box faces at +-8.
Scene homogeneous_scene() {
  Scene s;
  s.transfer_function.points = {{0, kRgb.r, kRgb.g, kRgb.b, kA}, {1, kRgb.r, kRgb.g, kRgb.b, kA}};
  s.transfer_function.reference_distance = 1.0;
  s.camera.projection = Projection::Orthographic;
  s.camera.eye = {0, -50, 0};
  s.camera.target = {0, 0, 0};
  s.camera.up = {0, 0, 1};
  s.camera.height = 24.0;
  s.light.direction = {0, 0, 1};
  s.light.color = {1, 1, 1};
  s.light.ambient = 0.0;
  s.image.width = 32;
  s.image.height = 32;
  return s;
}

// World x (column) or z (row, top = +z) of a pixel centre of the homogeneous scene.
double pixel_world(int i) { return 0.75 * (i + 0.5) - 12.0; }

bool close(double got, double want, double tol = 1e-6) {
  return std::abs(got - want) <= tol * std::max(1.0, std::abs(want));
}

}  // namespace

TEST_CASE("reference: homogeneous box lit along z matches the closed form", "[reference]") {
  const Volume vol = constant_volume();
  const Scene scene = homogeneous_scene();
  // Steps that divide nothing evenly: in a constant medium lit along z the midpoint
  // rule is exact, so the step must not matter.
  for (double step : {0.0, 0.7, 3.1}) {
    ReferenceOptions opt;
    opt.eye_step = step;
    opt.light_step = step == 0.0 ? 0.0 : step * 1.3;
    opt.threads = 2;
    const Image img = render_reference(scene, vol, opt);
    REQUIRE(img.width == 32);
    REQUIRE(img.height == 32);
    int hit = 0, bad = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const double wx = pixel_world(x), wz = -pixel_world(y);  // row 0 on top
        glm::dvec4 want(0.0);
        if (std::abs(wx) < 8 && std::abs(wz) < 8) {
          ++hit;
          const double L = 16.0, tl = std::exp(-kSigma * (8.0 - wz));
          want = glm::dvec4(kRgb * tl * (1.0 - std::exp(-kSigma * L)), 1.0 - std::exp(-kSigma * L));
        }
        const float* p = img.pixel(x, y);
        for (int c = 0; c < 4; ++c)
          if (!close(p[c], want[c])) {
            if (bad++ < 5) FAIL_CHECK("step " << step << " pixel (" << x << ", " << y << ") ch " << c
                                              << ": " << p[c] << " want " << want[c]);
          }
      }
    CHECK(hit == 22 * 22);
    CHECK(bad == 0);
  }
}

TEST_CASE("reference: ambient 1 removes the shadow", "[reference]") {
  const Volume vol = constant_volume();
  Scene lit = homogeneous_scene();
  lit.light.ambient = 1.0;
  lit.light.color = {0.5, 1.0, 2.0};
  const Scene shadowed = homogeneous_scene();
  ReferenceOptions opt;
  opt.threads = 2;
  const Image a1 = render_reference(lit, vol, opt);
  const Image a0 = render_reference(shadowed, vol, opt);
  const double A = 1.0 - std::exp(-kSigma * 16.0);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const bool in = std::abs(pixel_world(x)) < 8 && std::abs(pixel_world(y)) < 8;
      const float* p = a1.pixel(x, y);
      const float* q = a0.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        const double want = in ? kRgb[c] * lit.light.color[c] * A : 0.0;
        CHECK(close(p[c], want));
      }
      CHECK(close(p[3], in ? A : 0.0));
      CHECK(p[3] == Approx(q[3]));  // the light changes colour, never opacity
      // Every hit pixel is below the box top, so shadowed under ambient 0 (colour 1 there).
      if (in) CHECK(p[1] / lit.light.color[1] > q[1] * (1 + 1e-3));
    }
}

TEST_CASE("reference: partial ambient mixes lit and shadowed", "[reference]") {
  const Volume vol = constant_volume();
  Scene s = homogeneous_scene();
  s.light.ambient = 0.3;
  const Ray ray{{1.0, -50.0, -2.0}, {0, 1, 0}};
  const glm::dvec4 v = integrate_ray(s, vol, ray, ReferenceOptions{});
  const double A = 1.0 - std::exp(-kSigma * 16.0);
  const double E = 0.3 + 0.7 * std::exp(-kSigma * 10.0);
  for (int c = 0; c < 3; ++c) CHECK(close(v[c], kRgb[c] * E * A, 1e-12));
  CHECK(close(v.a, A, 1e-12));
}

TEST_CASE("reference: zero opacity gives an exactly zero image", "[reference]") {
  const Volume vol = float_volume({10, 10, 10}, [](int i, int j, int k) { return (i + j + k) / 27.0; });
  Scene s = homogeneous_scene();
  s.transfer_function.points = {{0, 1, 1, 1, 0}, {0.5, 0.3, 0.2, 1, 0}, {1, 5, 5, 5, 0}};
  s.camera.projection = Projection::Perspective;
  s.camera.eye = {3, -30, 4};
  s.camera.fov_y_deg = 30;
  s.light.direction = glm::normalize(glm::dvec3(1, -1, 1));
  const Image img = render_reference(s, vol, ReferenceOptions{});
  for (float f : img.rgba) REQUIRE(f == 0.0f);
}

TEST_CASE("reference: light transmittance is exp(-sigma * distance to the box exit)",
          "[reference]") {
  const Volume vol = constant_volume();
  Scene s = homogeneous_scene();
  const glm::dvec3 p(1, 2, -3);
  for (double step : {0.0, 0.3, 5.0}) {
    s.light.direction = {0, 0, 1};
    CHECK(close(light_transmittance(s, vol, p, step), std::exp(-kSigma * 11.0), 1e-12));
    s.light.direction = {-1, 0, 0};
    CHECK(close(light_transmittance(s, vol, p, step), std::exp(-kSigma * 9.0), 1e-12));
    // Oblique: the ray leaves through y = 8 after (8 - 2) * sqrt(3); a non-unit
    // direction is normalised.
    s.light.direction = {2, 2, 2};
    CHECK(close(light_transmittance(s, vol, p, step), std::exp(-kSigma * 6.0 * std::sqrt(3.0)), 1e-12));
  }
  s.light.direction = {0, 0, 1};
  // Outside the box with nothing towards the light.
  CHECK(light_transmittance(s, vol, {0, 0, 20}, 0.0) == 1.0);
  CHECK(light_transmittance(s, vol, {20, 0, 0}, 0.0) == 1.0);
  CHECK(light_transmittance(s, vol, {0, 0, 8}, 0.0) == 1.0);  // on the exit face
  // Outside, but the light's path crosses the whole box.
  CHECK(close(light_transmittance(s, vol, {0, 0, -20}, 0.0), std::exp(-kSigma * 16.0), 1e-12));
  // A zero light direction is an error (SPEC §3).
  s.light.direction = {0, 0, 0};
  CHECK_THROWS_AS(light_transmittance(s, vol, p, 0.0), Error);
  CHECK_THROWS_AS(render_reference(s, vol, ReferenceOptions{}), Error);
}

TEST_CASE("reference: light facing the eye, T_light varying along the ray", "[reference]") {
  // Light towards the camera: T_light at depth s into the box is exp(-sigma s), so
  // C = rgb * integral_0^L sigma exp(-2 sigma s) ds = rgb * (1 - exp(-2 sigma L)) / 2.
  // The midpoint rule is no longer exact: its error must be small and second order.
  const Volume vol = constant_volume();
  Scene s = homogeneous_scene();
  s.light.direction = {0, -1, 0};
  const Ray ray{{3.0, -40.0, -2.0}, {0, 1, 0}};
  const double want = (1.0 - std::exp(-2.0 * kSigma * 16.0)) / 2.0;
  double err[2];
  for (int i = 0; i < 2; ++i) {
    ReferenceOptions opt;
    opt.eye_step = i == 0 ? 0.5 : 0.25;
    opt.light_step = 0.77;  // exact in a constant medium anyway
    const glm::dvec4 v = integrate_ray(s, vol, ray, opt);
    CHECK(v.a == Approx(1.0 - std::exp(-kSigma * 16.0)).epsilon(1e-12));
    err[i] = std::abs(v.r - want);
    CHECK(v.g == Approx(0.5 * v.r).epsilon(1e-12));
    CHECK(err[i] < 1e-3 * want);
  }
  CHECK(err[0] / err[1] == Approx(4.0).epsilon(0.05));
}

TEST_CASE("reference: rays count only t >= 0 and miss cleanly", "[reference]") {
  const Volume vol = constant_volume();
  Scene s = homogeneous_scene();
  s.light.ambient = 1.0;
  // From the centre of the box: only the 8 units ahead count.
  const glm::dvec4 in = integrate_ray(s, vol, {{0, 0, 0}, {0, 1, 0}}, ReferenceOptions{});
  CHECK(close(in.a, 1.0 - std::exp(-kSigma * 8.0), 1e-12));
  // A non-unit direction measures the same world path.
  const glm::dvec4 scaled = integrate_ray(s, vol, {{0, 0, 0}, {0, 5, 0}}, ReferenceOptions{});
  CHECK(close(scaled.a, in.a, 1e-12));
  // Pointing away from the box, and passing beside it.
  CHECK(integrate_ray(s, vol, {{0, 20, 0}, {0, 1, 0}}, ReferenceOptions{}) == glm::dvec4(0.0));
  CHECK(integrate_ray(s, vol, {{9, -20, 0}, {0, 1, 0}}, ReferenceOptions{}) == glm::dvec4(0.0));
}

namespace {

// A smooth blob: a Gaussian in a 12^3 volume, viewed in perspective, lit obliquely.
Volume blob_volume() {
  return float_volume({12, 12, 12}, [](int i, int j, int k) {
    const glm::dvec3 c = glm::dvec3(i, j, k) + 0.5 - 6.0 - glm::dvec3(0.7, -0.4, 0.3);
    return std::exp(-glm::dot(c, c) / (2.0 * 3.0 * 3.0));
  });
}

Scene blob_scene() {
  Scene s;
  s.transfer_function.points = {{0.0, 0.2, 0.4, 1.0, 0.0}, {1.0, 1.0, 0.8, 0.5, 0.6}};
  s.transfer_function.reference_distance = 1.0;
  s.camera.projection = Projection::Perspective;
  s.camera.eye = {8, -35, 10};
  s.camera.target = {0, 0, 0};
  s.camera.up = {0, 0, 1};
  s.camera.fov_y_deg = 22;
  s.light.direction = glm::normalize(glm::dvec3(0.6, -0.3, 0.75));
  s.light.ambient = 0.1;
  s.image.width = 24;
  s.image.height = 24;
  return s;
}

}  // namespace

TEST_CASE("reference: second-order self-convergence on a smooth volume", "[reference]") {
  const Volume vol = blob_volume();
  const Scene s = blob_scene();
  Image img[3];
  for (int i = 0; i < 3; ++i) {
    ReferenceOptions opt;
    opt.eye_step = opt.light_step = 0.5 / (1 << i);
    opt.threads = 2;
    img[i] = render_reference(s, vol, opt);
  }
  const ReferenceError d1 = image_difference(img[0], img[1]);
  const ReferenceError d2 = image_difference(img[1], img[2]);
  // Richardson: with error ~ c h^2, the finest image's error is about d2 / 3.
  WARN("self-convergence: rms |I(h)-I(h/2)| = " << d1.rms << ", |I(h/2)-I(h/4)| = " << d2.rms
       << ", ratio " << d1.rms / d2.rms << "; estimated rms error at h = 0.125: " << d2.rms / 3
       << " (max " << d2.max_abs / 3 << ")");
  REQUIRE(d1.rms > 1e-6);  // the scene is not trivially exact
  CHECK(d1.rms / d2.rms > 2.5);
  CHECK(d1.max_abs / d2.max_abs > 2.5);
  // Something is visible: the blob covers the image centre.
  CHECK(img[2].pixel(12, 12)[3] > 0.3f);
}

TEST_CASE("reference: rows rendered by any number of threads agree with integrate_ray",
          "[reference]") {
  const Volume vol = blob_volume();
  Scene s = blob_scene();
  s.image.width = 13;
  s.image.height = 9;
  ReferenceOptions opt;
  opt.eye_step = opt.light_step = 0.4;
  opt.threads = 1;
  const Image one = render_reference(s, vol, opt);
  opt.threads = 3;
  const Image three = render_reference(s, vol, opt);
  CHECK(one.rgba == three.rgba);
  const CameraBasis b = make_camera_basis(s.camera, 13, 9);
  for (int y : {0, 4, 8})
    for (int x : {0, 6, 12}) {
      const glm::dvec4 v = integrate_ray(s, vol, eye_ray(s.camera, b, 13, 9, x, y), opt);
      for (int c = 0; c < 4; ++c) CHECK(one.pixel(x, y)[c] == float(v[c]));
    }
  // Steps are world distances: a non-unit direction integrates the same path.
  const Ray r = eye_ray(s.camera, b, 13, 9, 6, 4);
  const glm::dvec4 unit = integrate_ray(s, vol, r, opt);
  const glm::dvec4 scaled = integrate_ray(s, vol, {r.origin, 3.5 * r.direction}, opt);
  REQUIRE(unit.a > 0.1);
  for (int c = 0; c < 4; ++c) CHECK(scaled[c] == Approx(unit[c]).epsilon(1e-12));
}

TEST_CASE("image_difference: RMS and max over all RGBA channels", "[reference]") {
  Image a(2, 1), b(2, 1);
  b.pixel(0, 0)[1] = 0.5f;
  b.pixel(1, 0)[3] = -0.25f;
  const ReferenceError e = image_difference(a, b);
  CHECK(e.max_abs == Approx(0.5));
  CHECK(e.rms == Approx(std::sqrt((0.25 + 0.0625) / 8.0)));
  const ReferenceError z = image_difference(b, b);
  CHECK(z.rms == 0.0);
  CHECK(z.max_abs == 0.0);
  CHECK_THROWS_AS(image_difference(a, Image(1, 2)), Error);
}

TEST_CASE("reference: timing of a 64x64 image of a 32^3 volume", "[.][perf][reference]") {
  // Hidden benchmark ([.]): run with `dtvr_tests "[perf]"`.
  const Volume vol = float_volume({32, 32, 32}, [](int i, int j, int k) {
    const glm::dvec3 c = glm::dvec3(i, j, k) + 0.5 - 16.0;
    return std::exp(-glm::dot(c, c) / (2.0 * 8.0 * 8.0));
  });
  Scene s = blob_scene();
  s.camera.eye = {20, -80, 25};
  s.camera.fov_y_deg = 30;
  s.image.width = s.image.height = 64;
  ReferenceOptions opt;
  opt.eye_step = opt.light_step = 0.25;
  opt.threads = 2;
  const auto t0 = std::chrono::steady_clock::now();
  const Image img = render_reference(s, vol, opt);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WARN("64x64, 32^3, steps 0.25, 2 threads: " << sec << " s");
  CHECK(img.pixel(32, 32)[3] > 0.0f);
}
