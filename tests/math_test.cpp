// Pure-math unit tests (no OpenCL device): the eye rays and camera basis of SPEC §3,
// the transfer function, extinction and opacity correction of SPEC §2, and the volume
// sampling conventions of SPEC §1 (voxel centres, trilinear, clamp to edge, faces
// inside, TF coordinate mapping). Volumes are built by hand so every expected value is
// known exactly.
#include <catch2/catch.hpp>

#include "tests/test_volumes.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "host/core/camera.h"
#include "host/core/error.h"
#include "host/core/transfer_function.h"
#include "host/core/volume.h"

using namespace dtvr;

namespace {

constexpr double kEps = 1e-12;

bool near(const glm::dvec3& a, const glm::dvec3& b, double eps = kEps) {
  return glm::length(a - b) <= eps;
}

bool near4(const glm::dvec4& a, const glm::dvec4& b, double eps = kEps) {
  return std::abs(a.x - b.x) <= eps && std::abs(a.y - b.y) <= eps &&
         std::abs(a.z - b.z) <= eps && std::abs(a.w - b.w) <= eps;
}

Camera looking_along_y(Projection projection) {
  Camera c;
  c.projection = projection;
  c.eye = {0, -10, 0};
  c.target = {0, 0, 0};
  c.up = {0, 0, 1};
  c.fov_y_deg = 40.0;
  c.height = 2.0;
  return c;
}

// A float32 volume of dims d whose voxel (i, j, k) holds f(i, j, k).
using dtvr::testing::float_volume;

// Values without structure, so an interpolation that picks wrong neighbours shows.
double scrambled(int i, int j, int k) { return double((i * 7 + j * 13 + k * 29) % 17) + 0.25 * i; }

glm::dvec3 voxel_centre(const Volume& v, int i, int j, int k) {
  return (glm::dvec3(i, j, k) + 0.5) * v.spacing - glm::dvec3(v.dims) * v.spacing * 0.5;
}

}  // namespace

// ---------------------------------------------------------------- SPEC §3: camera

TEST_CASE("camera basis follows SPEC 3", "[math][camera]") {
  const Camera cam = looking_along_y(Projection::Perspective);
  const CameraBasis b = make_camera_basis(cam, 8, 4);
  CHECK(near(b.forward, {0, 1, 0}));
  CHECK(near(b.right, {1, 0, 0}));  // normalize(cross(f, up))
  CHECK(near(b.up, {0, 0, 1}));     // cross(r, f)
  CHECK(b.aspect == Approx(2.0));
  CHECK(b.perspective);
  CHECK(b.tan_half_fov == Approx(std::tan(20.0 * M_PI / 180.0)));

  // A tilted `up` is orthogonalised, not used as is.
  Camera tilted = cam;
  tilted.up = {0, 0.5, 2};
  const CameraBasis t = make_camera_basis(tilted, 8, 4);
  CHECK(near(t.up, {0, 0, 1}));
  CHECK(std::abs(glm::dot(t.up, t.forward)) < kEps);
}

TEST_CASE("camera basis rejects up parallel to the view and eye == target", "[math][camera]") {
  Camera cam = looking_along_y(Projection::Perspective);
  cam.up = {0, 3, 0};
  CHECK_THROWS_AS(make_camera_basis(cam, 4, 4), Error);
  cam.up = {0, -1, 0};  // anti-parallel too
  CHECK_THROWS_AS(make_camera_basis(cam, 4, 4), Error);
  cam.up = {0, 0, 0};
  CHECK_THROWS_AS(make_camera_basis(cam, 4, 4), Error);
  cam = looking_along_y(Projection::Perspective);
  cam.target = cam.eye;
  CHECK_THROWS_AS(make_camera_basis(cam, 4, 4), Error);
}

TEST_CASE("perspective rays of SPEC 3", "[math][camera]") {
  const Camera cam = looking_along_y(Projection::Perspective);
  const double tn = std::tan(20.0 * M_PI / 180.0);

  SECTION("centre pixel of an odd-size image points along f") {
    const int W = 5, H = 3;
    const CameraBasis b = make_camera_basis(cam, W, H);
    const Ray r = eye_ray(cam, b, W, H, 2, 1);
    CHECK(near(r.origin, cam.eye));
    CHECK(near(r.direction, {0, 1, 0}));
  }

  SECTION("corner pixels") {
    const int W = 8, H = 4;
    const double aspect = 2.0;
    const CameraBasis b = make_camera_basis(cam, W, H);
    // Top-left pixel (0, 0): px = 2 * 0.5 / 8 - 1, py = 1 - 2 * 0.5 / 4.
    const double px0 = -0.875, py0 = 0.75;
    const glm::dvec3 tl = glm::normalize(glm::dvec3(px0 * tn * aspect, 1, py0 * tn));
    const Ray r00 = eye_ray(cam, b, W, H, 0, 0);
    CHECK(near(r00.direction, tl));
    CHECK(glm::length(r00.direction) == Approx(1.0));
    // y = 0 is the top row: its ray points up (positive along u); x = 0 points left.
    CHECK(glm::dot(r00.direction, b.up) > 0);
    CHECK(glm::dot(r00.direction, b.right) < 0);
    // Bottom-right pixel mirrors it.
    const Ray r11 = eye_ray(cam, b, W, H, W - 1, H - 1);
    CHECK(near(r11.direction, glm::normalize(glm::dvec3(-px0 * tn * aspect, 1, -py0 * tn))));
    CHECK(glm::dot(r11.direction, b.up) < 0);
    // The image's outer edges (pixel coordinate -0.5) lie at tan(fov/2) vertically and
    // tan(fov/2) * aspect horizontally.
    const Ray edge = eye_ray(cam, b, W, H, -0.5, -0.5);
    CHECK(edge.direction.z / edge.direction.y == Approx(tn));
    CHECK(edge.direction.x / edge.direction.y == Approx(-tn * aspect));
  }
}

TEST_CASE("orthographic rays of SPEC 3", "[math][camera]") {
  Camera cam = looking_along_y(Projection::Orthographic);
  cam.height = 3.0;
  const int W = 8, H = 4;  // aspect 2: the view is 6 wide and 3 high
  const CameraBasis b = make_camera_basis(cam, W, H);
  CHECK_FALSE(b.perspective);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Ray r = eye_ray(cam, b, W, H, x, y);
      CHECK(near(r.direction, b.forward));
      const double px = 2.0 * (x + 0.5) / W - 1, py = 1 - 2.0 * (y + 0.5) / H;
      CHECK(near(r.origin, cam.eye + glm::dvec3(px * 2.0 * 1.5, 0, py * 1.5)));
    }
  // Outer edges: height * aspect wide, height high, top row up.
  const Ray tl = eye_ray(cam, b, W, H, -0.5, -0.5);
  const Ray br = eye_ray(cam, b, W, H, W - 0.5, H - 0.5);
  CHECK(near(tl.origin, cam.eye + glm::dvec3(-3.0, 0, 1.5)));
  CHECK(near(br.origin, cam.eye + glm::dvec3(3.0, 0, -1.5)));
  CHECK(glm::dot(eye_ray(cam, b, W, H, 0, 0).origin - cam.eye, b.up) > 0);
}

TEST_CASE("clip_ray_to_box keeps t >= 0 only", "[math][camera]") {
  const glm::dvec3 lo(-1, -2, -3), hi(1, 2, 3);
  double t0, t1;
  SECTION("through the box") {
    REQUIRE(clip_ray_to_box({{0, -10, 0}, {0, 1, 0}}, lo, hi, t0, t1));
    CHECK(t0 == Approx(8));
    CHECK(t1 == Approx(12));
  }
  SECTION("starting inside") {
    REQUIRE(clip_ray_to_box({{0, 1, 0}, {0, 1, 0}}, lo, hi, t0, t1));
    CHECK(t0 == 0.0);
    CHECK(t1 == Approx(1));
  }
  SECTION("box behind the origin") {
    CHECK_FALSE(clip_ray_to_box({{0, 10, 0}, {0, 1, 0}}, lo, hi, t0, t1));
  }
  SECTION("parallel to a slab, outside it") {
    CHECK_FALSE(clip_ray_to_box({{5, -10, 0}, {0, 1, 0}}, lo, hi, t0, t1));
  }
  SECTION("oblique") {
    const glm::dvec3 d = glm::normalize(glm::dvec3(1, 1, 1));
    REQUIRE(clip_ray_to_box({{0, 0, 0}, d}, lo, hi, t0, t1));
    CHECK(t0 == 0.0);
    CHECK(t1 == Approx(std::sqrt(3.0)));  // leaves through x = 1
  }
}

// ---------------------------------------------------------------- SPEC §2: transfer function

TEST_CASE("transfer function interpolates linearly between points", "[math][tf]") {
  TransferFunction tf;
  tf.points = {{0.2, 0, 0, 0, 0}, {0.6, 1, 0.5, 0, 0.4}, {1.0, 0, 1, 1, 0.8}};
  CHECK(near4(tf.evaluate(0.4), {0.5, 0.25, 0, 0.2}));
  CHECK(near4(tf.evaluate(0.7), {0.75, 0.625, 0.25, 0.5}));
  // Exactly at a point.
  CHECK(near4(tf.evaluate(0.2), {0, 0, 0, 0}));
  CHECK(near4(tf.evaluate(0.6), {1, 0.5, 0, 0.4}));
  CHECK(near4(tf.evaluate(1.0), {0, 1, 1, 0.8}));
  // Below the first / above the last point the end points hold.
  CHECK(near4(tf.evaluate(0.0), {0, 0, 0, 0}));
  CHECK(near4(tf.evaluate(0.1), {0, 0, 0, 0}));
  CHECK(near4(tf.evaluate(1.5), {0, 1, 1, 0.8}));

  TransferFunction one;
  one.points = {{0.5, 0.1, 0.2, 0.3, 0.4}};
  CHECK(near4(one.evaluate(0.0), {0.1, 0.2, 0.3, 0.4}));
  CHECK(near4(one.evaluate(0.5), {0.1, 0.2, 0.3, 0.4}));
  CHECK(near4(one.evaluate(1.0), {0.1, 0.2, 0.3, 0.4}));
}

TEST_CASE("transfer function steps: at equal x the later point holds", "[math][tf]") {
  TransferFunction tf;
  tf.points = {{0.0, 0, 0, 0, 0}, {0.5, 1, 0, 0, 0.2}, {0.5, 0, 0, 1, 0.9}, {1.0, 0, 0, 1, 0.9}};
  CHECK(near4(tf.evaluate(0.5), {0, 0, 1, 0.9}));
  CHECK(near4(tf.evaluate(0.25), {0.5, 0, 0, 0.1}));                     // left ramp
  CHECK(near4(tf.evaluate(0.5 - 1e-9), {1, 0, 0, 0.2}, 1e-8));          // just below the step
  CHECK(near4(tf.evaluate(0.75), {0, 0, 1, 0.9}));

  // A step at the first point: below it the first point holds, at it the second.
  TransferFunction first;
  first.points = {{0.3, 1, 1, 1, 0.1}, {0.3, 0, 1, 0, 0.5}, {1.0, 0, 1, 0, 0.5}};
  CHECK(near4(first.evaluate(0.1), {1, 1, 1, 0.1}));
  CHECK(near4(first.evaluate(0.3), {0, 1, 0, 0.5}));
  // A step at the last point: at and above it the last point holds.
  TransferFunction last;
  last.points = {{0.0, 0, 0, 0, 0}, {1.0, 1, 1, 1, 0.5}, {1.0, 2, 2, 2, 1.0}};
  CHECK(near4(last.evaluate(1.0), {2, 2, 2, 1.0}));
  CHECK(near4(last.evaluate(0.5), {0.5, 0.5, 0.5, 0.25}));
}

TEST_CASE("extinction sigma = -ln(1 - a) / reference_distance, capped at a = 1 - 1e-6",
          "[math][tf]") {
  CHECK(TransferFunction::sigma_from_opacity(0.0, 1.0) == 0.0);
  CHECK(TransferFunction::sigma_from_opacity(0.3, 2.0) == Approx(-std::log(0.7) / 2.0));
  CHECK(TransferFunction::sigma_from_opacity(0.5, 0.5) == Approx(2.0 * std::log(2.0)));
  const double cap = -std::log(1e-6);
  CHECK(TransferFunction::sigma_from_opacity(1.0, 1.0) == Approx(cap));
  CHECK(TransferFunction::sigma_from_opacity(1.0, 4.0) == Approx(cap / 4.0));
  CHECK(std::isfinite(TransferFunction::sigma_from_opacity(1.0, 1.0)));

  TransferFunction tf;
  tf.points = {{0.0, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 0.6}};
  tf.reference_distance = 2.5;
  CHECK(tf.sigma(0.5) == Approx(-std::log(1 - 0.3) / 2.5));
  CHECK(tf.sigma(0.0) == 0.0);
}

TEST_CASE("opacity correction alpha = 1 - (1 - a)^(d / ref)", "[math][tf]") {
  const double a = 0.37, ref = 1.5;
  CHECK(corrected_opacity(a, ref, ref) == Approx(a));
  CHECK(corrected_opacity(a, 2 * ref, ref) == Approx(1 - (1 - a) * (1 - a)));
  CHECK(corrected_opacity(a, 0.0, ref) == Approx(0.0).margin(1e-15));
  CHECK(corrected_opacity(0.0, 3.0, ref) == Approx(0.0).margin(1e-15));
  // Exactness of the correction: two samples of half the distance, composited
  // (1 - (1 - h)^2), equal one sample of the full distance, for any distance.
  for (double d : {0.1, 0.75, 1.5, 4.0}) {
    const double half = corrected_opacity(a, d / 2, ref);
    CHECK(1 - (1 - half) * (1 - half) == Approx(corrected_opacity(a, d, ref)).epsilon(1e-12));
    // ... and it is the slab opacity of the extinction coefficient.
    CHECK(corrected_opacity(a, d, ref) ==
          Approx(1 - std::exp(-TransferFunction::sigma_from_opacity(a, ref) * d)).epsilon(1e-12));
  }
  // a = 1 is capped like sigma, so a thin slab of an opaque TF is not fully opaque.
  CHECK(corrected_opacity(1.0, ref, ref) == Approx(1 - 1e-6).epsilon(1e-12));
  CHECK(corrected_opacity(1.0, ref / 2, ref) == Approx(1 - 1e-3).epsilon(1e-12));
}

TEST_CASE("make_transfer_table samples at x = i / (n - 1)", "[math][tf]") {
  TransferFunction tf;
  tf.points = {{0.0, 0, 0, 0, 0}, {0.5, 1, 0.5, 0.25, 0.4}, {1.0, 0.2, 1, 1, 1.0}};
  tf.reference_distance = 2.0;
  const int n = 5;
  const TransferTable t = make_transfer_table(tf, n);
  REQUIRE(t.sigma.size() == size_t(n));
  REQUIRE(t.r.size() == size_t(n));
  REQUIRE(t.g.size() == size_t(n));
  REQUIRE(t.b.size() == size_t(n));
  for (int i = 0; i < n; ++i) {
    const double x = i / double(n - 1);
    const glm::dvec4 c = tf.evaluate(x);
    CHECK(t.r[i] == float(c.r));
    CHECK(t.g[i] == float(c.g));
    CHECK(t.b[i] == float(c.b));
    CHECK(t.sigma[i] == float(tf.sigma(x)));
  }
  // Hand values at the nodes.
  CHECK(t.r[1] == Approx(0.5));  // x = 0.25: half-way up the first ramp
  CHECK(t.sigma[2] == Approx(-std::log(0.6) / 2.0));
  CHECK(t.sigma[4] == Approx(-std::log(1e-6) / 2.0));  // a = 1 capped
  const TransferTable single = make_transfer_table(tf, 1);
  REQUIRE(single.r.size() == 1);
  CHECK(single.sigma[0] == 0.0f);
}

// ---------------------------------------------------------------- SPEC §1: sampling

TEST_CASE("voxel values by type", "[math][volume]") {
  Volume v;
  v.dims = {2, 1, 1};
  v.type = VoxelType::Int16;
  const int16_t s[2] = {-1234, 567};
  v.bytes.resize(sizeof s);
  std::memcpy(v.bytes.data(), s, sizeof s);
  CHECK(v.value(0, 0, 0) == -1234);
  CHECK(v.value(1, 0, 0) == 567);
  v.type = VoxelType::UInt16;
  const uint16_t us[2] = {65535, 3};
  std::memcpy(v.bytes.data(), us, sizeof us);
  CHECK(v.value(0, 0, 0) == 65535);
  v.type = VoxelType::UInt8;
  v.bytes = {200, 7};
  CHECK(v.value(0, 0, 0) == 200);
  CHECK(v.value(1, 0, 0) == 7);
  CHECK(voxel_type_size(VoxelType::Float32) == 4);
  CHECK(voxel_type_size(VoxelType::Int16) == 2);
}

TEST_CASE("min_max ignores non-finite values", "[math][volume]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double vals[5] = {3.0, nan, -2.0, inf, 8.5};
  const Volume v = float_volume({5, 1, 1}, {1, 1, 1}, [&](int i, int, int) { return vals[i]; });
  double lo, hi;
  v.min_max(lo, hi);
  CHECK(lo == -2.0);
  CHECK(hi == 8.5);
}

TEST_CASE("sampling at voxel centres returns the voxel", "[math][volume]") {
  const Volume v = float_volume({4, 3, 2}, {1.0, 2.0, 0.5}, scrambled);
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 4; ++i) {
        const glm::dvec3 c = voxel_centre(v, i, j, k);
        REQUIRE(v.inside(c));
        CHECK(v.sample(c) == Approx(scrambled(i, j, k)).margin(1e-12));
      }
  // Voxel (0, 0, 0)'s centre is at half a spacing inside the corner.
  CHECK(near(voxel_centre(v, 0, 0, 0), {-1.5, -2.0, -0.25}));
}

TEST_CASE("trilinear interpolation between voxel centres", "[math][volume]") {
  const Volume v = float_volume({4, 3, 2}, {1.0, 2.0, 0.5}, scrambled);
  // Midway between two centres along each axis: the average.
  const glm::dvec3 a = voxel_centre(v, 1, 1, 0);
  CHECK(v.sample((a + voxel_centre(v, 2, 1, 0)) * 0.5) ==
        Approx(0.5 * (scrambled(1, 1, 0) + scrambled(2, 1, 0))));
  CHECK(v.sample((a + voxel_centre(v, 1, 2, 0)) * 0.5) ==
        Approx(0.5 * (scrambled(1, 1, 0) + scrambled(1, 2, 0))));
  CHECK(v.sample((a + voxel_centre(v, 1, 1, 1)) * 0.5) ==
        Approx(0.5 * (scrambled(1, 1, 0) + scrambled(1, 1, 1))));
  // A general interior point: fractions (0.25, 0.5, 0.75) from voxel (1, 0, 0).
  const glm::dvec3 p = a + glm::dvec3(0.25 * 1.0, -0.5 * 2.0, 0.75 * 0.5);
  const double fx = 0.25, fy = 0.5, fz = 0.75;
  double expect = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        expect += scrambled(1 + dx, dy, dz) * (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) *
                  (dz ? fz : 1 - fz);
  CHECK(v.sample(p) == Approx(expect).epsilon(1e-12));
}

TEST_CASE("sampling clamps to the edge between face and first voxel centre", "[math][volume]") {
  const Volume v = float_volume({4, 3, 2}, {1.0, 2.0, 0.5}, scrambled);
  // x = -1.8 lies between the -x face (-2) and voxel 0's centre (-1.5).
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 3; ++j) {
      glm::dvec3 p = voxel_centre(v, 0, j, k);
      p.x = -1.8;
      CHECK(v.sample(p) == Approx(scrambled(0, j, k)).margin(1e-12));
      p.x = 2.0;  // on the +x face
      CHECK(v.sample(p) == Approx(scrambled(3, j, k)).margin(1e-12));
    }
  // Box corners return the corner voxels.
  CHECK(v.sample({-2, -3, -0.5}) == Approx(scrambled(0, 0, 0)).margin(1e-12));
  CHECK(v.sample({2, 3, 0.5}) == Approx(scrambled(3, 2, 1)).margin(1e-12));
  // Clamp per axis, interpolate along the others: on the -y face, half-way in x.
  const glm::dvec3 q = (voxel_centre(v, 1, 0, 1) + voxel_centre(v, 2, 0, 1)) * 0.5 -
                       glm::dvec3(0, 0.9, 0);
  CHECK(v.sample(q) == Approx(0.5 * (scrambled(1, 0, 1) + scrambled(2, 0, 1))));
}

TEST_CASE("faces count as inside, outside the box is not", "[math][volume]") {
  const Volume v = float_volume({4, 3, 2}, {1.0, 2.0, 0.5}, scrambled);
  CHECK(near(v.extent(), {4, 6, 1}));
  CHECK(v.inside({0, 0, 0}));
  CHECK(v.inside({2, 0, 0}));
  CHECK(v.inside({-2, 0, 0}));
  CHECK(v.inside({0, 3, 0}));
  CHECK(v.inside({0, 0, -0.5}));
  CHECK(v.inside({2, -3, 0.5}));  // a corner
  const double e = 1e-9;
  CHECK_FALSE(v.inside({2 + e, 0, 0}));
  CHECK_FALSE(v.inside({0, -3 - e, 0}));
  CHECK_FALSE(v.inside({0, 0, 0.5 + e}));
  CHECK_FALSE(v.inside({10, 10, 10}));
}

TEST_CASE("TF coordinate x = clamp((v - lo) / (hi - lo), 0, 1)", "[math][volume]") {
  Volume v;
  v.range_lo = 10;
  v.range_hi = 20;
  CHECK(v.to_tf_coordinate(15) == Approx(0.5));
  CHECK(v.to_tf_coordinate(12.5) == Approx(0.25));
  CHECK(v.to_tf_coordinate(10) == 0.0);
  CHECK(v.to_tf_coordinate(20) == 1.0);
  CHECK(v.to_tf_coordinate(-100) == 0.0);
  CHECK(v.to_tf_coordinate(1e9) == 1.0);
  // hi == lo: 0 for values <= lo, 1 above.
  v.range_lo = v.range_hi = 7;
  CHECK(v.to_tf_coordinate(7) == 0.0);
  CHECK(v.to_tf_coordinate(6) == 0.0);
  CHECK(v.to_tf_coordinate(7.001) == 1.0);
}
