// Pure-math tests of the half-angle slicing geometry (host/slicing.h) and the brick
// partition and ordering arithmetic (host/brick.h): no OpenCL device, no MPI.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "host/slicing/assignment.h"
#include "host/slicing/brick.h"
#include "host/core/error.h"
#include "kernels/dtvr_shared.h"
#include "host/slicing/slice_geometry.h"

using namespace dtvr;

namespace {
const Box kBox{{-10, -6, -4}, {10, 6, 4}};

std::vector<glm::dvec3> octant_directions() {
  std::vector<glm::dvec3> out;
  for (int i = 0; i < 8; ++i)
    out.push_back(glm::normalize(glm::dvec3(i & 1 ? 1 : -1, i & 2 ? 0.7 : -0.7, i & 4 ? 0.4 : -0.4)));
  for (int a = 0; a < 3; ++a)
    for (int s : {-1, 1}) {
      glm::dvec3 d(0);
      d[a] = s;
      out.push_back(d);
    }
  return out;
}
}  // namespace

TEST_CASE("half vector and slice order for every view/light octant", "[math][slicing]") {
  for (const glm::dvec3& view : octant_directions())
    for (const glm::dvec3& light : octant_directions()) {
      const SliceSetup s = make_slice_setup(view, light, kBox, 0.5);
      const glm::dvec3 p = -light;  // light travels away from the light
      INFO("view " << view.x << "," << view.y << "," << view.z << " light " << light.x << ","
                   << light.y << "," << light.z);
      REQUIRE(glm::length(s.normal) == Approx(1.0));
      CHECK(s.front_to_back == (glm::dot(view, p) >= 0));
      // The normal bisects the light's travel direction and the eye direction (front to
      // back) or its reverse (back to front).
      const glm::dvec3 e = s.front_to_back ? view : -view;
      CHECK(glm::dot(s.normal, e) == Approx(glm::dot(s.normal, p)).margin(1e-12));
      // Slices follow the light, and the eye front to back or back to front as chosen;
      // neither step is ever longer than spacing * sqrt(2).
      CHECK(glm::dot(s.normal, p) >= std::sqrt(0.5) - 1e-12);
      CHECK(glm::dot(s.normal, e) >= std::sqrt(0.5) - 1e-12);
      CHECK(s.light_step() <= 0.5 * std::sqrt(2.0) + 1e-12);
      // The planes cover the box at the exact spacing.
      double lo = 1e300, hi = -1e300;
      for (const glm::dvec3& c : box_corners(kBox)) {
        lo = std::min(lo, glm::dot(s.normal, c));
        hi = std::max(hi, glm::dot(s.normal, c));
      }
      CHECK(s.position(0) - lo <= 0.5 + 1e-9);
      CHECK(hi - s.position(s.count - 1) <= 0.5 + 1e-9);
      CHECK(s.position(0) >= lo - 1e-9);
      CHECK(s.position(s.count - 1) <= hi + 1e-9);
    }
}

TEST_CASE("light at 89 and 91 degrees to the view switch the compositing order", "[math][slicing]") {
  const glm::dvec3 view(0, 1, 0);
  auto light_at = [](double deg) {
    const double t = deg * M_PI / 180;
    return glm::dvec3(0, std::cos(t), std::sin(t));  // angle to the view direction
  };
  // Light direction points to the light: at 89 deg it is slightly in front (behind the
  // volume as seen by the eye), so light travels towards the eye: back to front.
  CHECK_FALSE(make_slice_setup(view, light_at(89), kBox, 1).front_to_back);
  CHECK(make_slice_setup(view, light_at(91), kBox, 1).front_to_back);
}

TEST_CASE("slice polygons lie on their plane inside the box, and the ranges of sub-boxes", "[math][slicing]") {
  const SliceSetup s = make_slice_setup({0.3, 1, -0.2}, {0.5, -0.2, 0.8}, kBox, 0.7);
  int k0, k1;
  slice_range(s, kBox, k0, k1);
  CHECK(k0 == 0);
  CHECK(k1 == s.count - 1);
  for (int k = 0; k < s.count; ++k) {
    const auto poly = slice_polygon(s.normal, s.position(k), kBox);
    CHECK(poly.size() >= 3);
    CHECK(poly.size() <= 12);
    for (const glm::dvec3& q : poly) {
      CHECK(glm::dot(q, s.normal) == Approx(s.position(k)).margin(1e-9));
      for (int a = 0; a < 3; ++a) CHECK((q[a] >= kBox.lo[a] - 1e-9 && q[a] <= kBox.hi[a] + 1e-9));
    }
  }
  const Box sub{{0, -6, -4}, {10, 0, 4}};
  slice_range(s, sub, k0, k1);
  for (int k = 0; k < s.count; ++k)
    CHECK(slice_polygon(s.normal, s.position(k), sub).empty() == (k < k0 || k > k1));
}

TEST_CASE("the light grid covers the box's projection along the light", "[math][slicing]") {
  for (const glm::dvec3& light : octant_directions()) {
    const LightGrid g = make_light_grid(-light, kBox, 64);
    CHECK(std::abs(glm::dot(g.u, light)) < 1e-12);
    CHECK(std::abs(glm::dot(g.v, light)) < 1e-12);
    CHECK(std::abs(glm::dot(g.u, g.v)) < 1e-12);
    for (const glm::dvec3& c : box_corners(kBox)) {
      const double u = (glm::dot(c, g.u) - g.u0) / g.du, v = (glm::dot(c, g.v) - g.v0) / g.dv;
      CHECK((u >= -1e-9 && u <= 64 + 1e-9 && v >= -1e-9 && v <= 64 + 1e-9));
    }
    const Rect r = light_rect(g, box_corners(kBox));
    CHECK((r.x0 == 0 && r.y0 == 0 && r.w == 64 && r.h == 64));
  }
}

TEST_CASE("bricks partition the volume with sizes within one voxel and one ghost layer", "[math][bricks]") {
  Volume v;
  v.dims = {17, 10, 5};
  v.spacing = {1, 2, 0.5};
  for (const glm::ivec3 counts : {glm::ivec3(1, 1, 1), glm::ivec3(2, 1, 1), glm::ivec3(1, 3, 1),
                                  glm::ivec3(2, 2, 1), glm::ivec3(2, 2, 2), glm::ivec3(5, 1, 1),
                                  glm::ivec3(17, 10, 5)}) {
    const std::vector<Brick> bricks = make_bricks(v, counts);
    REQUIRE(bricks.size() == size_t(counts.x * counts.y * counts.z));
    std::vector<int> owner(v.voxel_count(), 0);
    for (const Brick& b : bricks) {
      for (int a = 0; a < 3; ++a) {
        const int size = b.voxel_hi[a] - b.voxel_lo[a];
        CHECK(size >= v.dims[a] / counts[a]);
        CHECK(size <= v.dims[a] / counts[a] + 1);
        CHECK(b.buf_origin[a] == std::max(0, b.voxel_lo[a] - 1));
        CHECK(b.buf_origin[a] + b.buf_dims[a] == std::min(v.dims[a], b.voxel_hi[a] + 1));
        CHECK(b.box.lo[a] == Approx(b.voxel_lo[a] * v.spacing[a] - v.dims[a] * v.spacing[a] / 2));
        CHECK(b.hi_inclusive[a] == (b.voxel_hi[a] == v.dims[a]));
      }
      for (int k = b.voxel_lo.z; k < b.voxel_hi.z; ++k)
        for (int j = b.voxel_lo.y; j < b.voxel_hi.y; ++j)
          for (int i = b.voxel_lo.x; i < b.voxel_hi.x; ++i) ++owner[(size_t(k) * 10 + j) * 17 + i];
    }
    CHECK(std::all_of(owner.begin(), owner.end(), [](int n) { return n == 1; }));
  }
  CHECK_THROWS_AS(make_bricks(v, {1, 1, 6}), Error);
  CHECK_THROWS_AS(make_bricks(v, {0, 1, 1}), Error);
}

// Marches rays through a brick grid and checks that the order in which each ray meets
// the bricks agrees with the visibility key (eye) and with precedes_along (light).
TEST_CASE("brick visibility order agrees with the order rays cross them", "[math][bricks]") {
  Volume v;
  v.dims = {12, 9, 7};
  const std::vector<Brick> bricks = make_bricks(v, {3, 3, 2});
  auto brick_at = [&](const glm::dvec3& p) {
    for (const Brick& b : bricks)
      if (glm::all(glm::greaterThanEqual(p, b.box.lo)) && glm::all(glm::lessThan(p, b.box.hi))) return b.id;
    return -1;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const glm::dvec3 eye = glm::dvec3(u(rng), u(rng), u(rng)) * 20.0;
    const glm::dvec3 target = glm::dvec3(u(rng) * 6, u(rng) * 4.5, u(rng) * 3.5);  // inside
    const glm::dvec3 dir = glm::normalize(target - eye);
    int last = -1;
    for (double t = 0; t < 60; t += 0.01) {
      const int id = brick_at(eye + t * dir);
      if (id < 0 || id == last) continue;
      if (last >= 0) {
        CHECK(visibility_key(bricks[last], eye) <= visibility_key(bricks[id], eye) + 1e-9);
        CHECK(precedes_along(bricks[last], bricks[id], dir));
        CHECK_FALSE(precedes_along(bricks[id], bricks[last], dir));
        ++checked;
      }
      last = id;
    }
  }
  CHECK(checked > 300);
}

TEST_CASE("FrameParams has the same layout as the kernels assume", "[math]") {
  // Only 4-byte members: the OpenCL struct has no padding either, so sizes match.
  CHECK(sizeof(FrameParams) % 4 == 0);
  CHECK(offsetof(FrameParams, eye) == 0);
  CHECK(offsetof(FrameParams, fwd) == 12);
  CHECK(sizeof(FrameParams) == 4 * (offsetof(FrameParams, pad_) / 4 + 1));
}

TEST_CASE("bricks go to workers by speed: a device twice as fast gets twice the work", "[math][bricks]") {
  const std::vector<double> cost(12, 1.0);
  const std::vector<int> w = assign_by_speed(cost, {1.0, 2.0});
  CHECK(std::count(w.begin(), w.end(), 1) == 8);
  CHECK(std::count(w.begin(), w.end(), 0) == 4);
  CHECK(makespan(cost, {1.0, 2.0}, w) == Approx(4.0));
  // Uneven bricks: longest first keeps the finishing times close.
  const std::vector<double> uneven = {5, 4, 3, 3, 2, 2, 1};
  const std::vector<int> u = assign_by_speed(uneven, {1.0, 1.0, 1.0});
  CHECK(makespan(uneven, {1.0, 1.0, 1.0}, u) <= 7.0);
  CHECK_THROWS_AS(assign_by_speed(cost, {}), Error);
  CHECK_THROWS_AS(assign_by_speed(cost, {1.0, 0.0}), Error);
}

TEST_CASE("rectangles unite to their bounding rectangle, and empty ones count for nothing", "[slicing]") {
  const Rect a{2, 3, 4, 5}, b{10, 1, 2, 2}, empty{50, 50, 0, 3};
  const Rect u = unite(a, b);
  CHECK(u.x0 == 2);
  CHECK(u.y0 == 1);
  CHECK(u.w == 10);  // x 2..12
  CHECK(u.h == 7);   // y 1..8
  const Rect ua = unite(a, empty), ub = unite(empty, a);
  CHECK((ua.x0 == a.x0 && ua.y0 == a.y0 && ua.w == a.w && ua.h == a.h));
  CHECK((ub.x0 == a.x0 && ub.y0 == a.y0 && ub.w == a.w && ub.h == a.h));
  CHECK(unite(empty, Rect{}).empty());
}

// Pass 1's clip (BrickRenderer::pass1_region): every point from which a ray along the
// light reaches the receiver's box lies in upstream_bounds, and against the light's
// travel the bound is the thin slab where the boxes overlap.
TEST_CASE("upstream bounds hold every point whose ray along the light reaches the box", "[math][slicing]") {
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 40.0);
  for (int trial = 0; trial < 200; ++trial) {
    glm::dvec3 a(pos(rng), pos(rng), pos(rng)), b(pos(rng), pos(rng), pos(rng));
    const Box to{glm::min(a, b), glm::max(a, b)};
    glm::dvec3 dir(u(rng), u(rng), u(rng));
    if (trial % 4 == 0) dir[trial % 3] = 0.0;  // a light in an axis plane
    const Box clip{glm::dvec3(0.0), glm::dvec3(40.0)};
    const Box bound = upstream_bounds(to, dir, 0.0, clip);
    for (int k = 0; k < 50; ++k) {
      const glm::dvec3 p(pos(rng), pos(rng), pos(rng));
      if (!ray_can_pass(Box{p, p}, to, dir)) continue;
      INFO("trial " << trial << " point " << p.x << "," << p.y << "," << p.z);
      CHECK(glm::all(glm::greaterThanEqual(p, bound.lo)));
      CHECK(glm::all(glm::lessThanEqual(p, bound.hi)));
    }
  }
  // Light along +x; the receiver [0, 20] x [0, 30]^2 reaches 2 voxels into the brick
  // [18, 40] x [0, 30]^2 downstream of it: only x in [18, 20] (+ margin) can reach it.
  const Box slab = upstream_bounds(Box{glm::dvec3(0), glm::dvec3(20, 30, 30)}, glm::dvec3(1, 0, 0), 0.5,
                                   Box{glm::dvec3(18, 0, 0), glm::dvec3(40, 30, 30)});
  CHECK(slab.lo.x == 18.0);
  CHECK(slab.hi.x == 20.5);
  CHECK(slab.lo.y == 0.0);
  CHECK(slab.hi.y == 30.0);
  // Downstream of the brick the receiver is reached from all of it.
  const Box whole = upstream_bounds(Box{glm::dvec3(18, 0, 0), glm::dvec3(40, 30, 30)}, glm::dvec3(1, 0, 0), 0.5,
                                    Box{glm::dvec3(0), glm::dvec3(20, 30, 30)});
  CHECK(whole.lo.x == 0.0);
  CHECK(whole.hi.x == 20.0);
}
