// The distributed renderer's frame plan (host/slicing/frame_plan.h) on its own, with no
// device: every expectation below is derived by hand from the brick grid, the light and
// the view, so a plan that linked, ordered or placed a brick wrongly fails here.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <functional>
#include <set>
#include <utility>

#include "host/slicing/frame_plan.h"
#include "tests/test_scenes.h"
#include "tests/test_volumes.h"

using namespace dtvr;

namespace {

// A 24^3 volume of unit voxels ([-12, 12]^3) split into `counts` bricks, with an
// orthographic view along `view` and the light coming from `light`. A 64^2 light grid
// (make_scene's) has texels 24/64 = 0.375 wide; the light margin is 2.02 texels.
Scene scene_with_light_grid(const Volume& volume, const glm::dvec3& view, const glm::dvec3& light, int res) {
  Scene s = testing::make_scene(volume, view, light);
  s.quality.light_resolution = res;
  return s;
}

struct Split {
  Split(const glm::ivec3& counts, const glm::dvec3& view, const glm::dvec3& light, int light_resolution = 64)
      : volume(testing::float_volume({24, 24, 24}, glm::dvec3(1.0), [](int, int, int) { return 0.5; })),
        scene(scene_with_light_grid(volume, view, light, light_resolution)),
        frame(make_frame_setup(scene, volume)),
        bricks(make_bricks(volume, counts)) {}
  Split(const Split&) = delete;  // frame points at scene

  Volume volume;
  Scene scene;
  FrameSetup frame;
  std::vector<Brick> bricks;

  std::vector<char> all_visible() const { return std::vector<char>(bricks.size(), 1); }
  // Every brick on worker 0 of rank 0.
  BrickPlacement one_worker() const { return BrickPlacement{std::vector<int>(bricks.size(), 0), {0}}; }
  FramePlan plan() const { return make_frame_plan(frame, bricks, all_visible(), one_worker()); }
};

const glm::dvec3 kFromPlusX(1, 0, 0), kFromMinusX(-1, 0, 0);  // towards the light
const glm::dvec3 kViewFromMinusY(0, 1, 0);                    // camera forward

bool same_rect(const Rect& r, int x0, int y0, int w, int h) {
  return r.x0 == x0 && r.y0 == y0 && r.w == w && r.h == h;
}

using Links = std::set<std::pair<int, int>>;  // (sender, receiver)

// The plan's shadow-map messages; checks on the way that every message appears once on
// the sender's side and once on the receiver's, by increasing receiver and sender.
Links links_of(const FramePlan& plan) {
  Links sent, received;
  for (int a = 0; a < int(plan.bricks.size()); ++a) {
    int last = -1;
    for (const ShadowMapSend& s : plan.bricks[a].sends) {
      CHECK(s.receiver > last);
      last = s.receiver;
      sent.insert({a, s.receiver});
      const Rect& buffer = plan.bricks[s.receiver].light_rect;  // what the receiver's buffer holds
      CHECK(same_rect(s.region, buffer.x0, buffer.y0, buffer.w, buffer.h));
      CHECK(s.exclude == plan.bricks[s.receiver].light_box);
    }
    last = -1;
    for (int from : plan.bricks[a].senders) {
      CHECK(from > last);
      last = from;
      received.insert({from, a});
    }
  }
  CHECK(sent == received);
  return sent;
}

Links links_where(int n, const std::function<bool(int, int)>& rule) {
  Links l;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (a != b && rule(a, b)) l.insert({a, b});
  return l;
}

}  // namespace

TEST_CASE("frame plan: 2x1x1 with light from +x, each brick shades the other", "[plan]") {
  const Split s({2, 1, 1}, kViewFromMinusY, kFromPlusX);
  const FramePlan plan = s.plan();
  // Brick 1 (x > 0) lies before brick 0 along the light; brick 0 still sends to brick 1,
  // whose light sweep reaches the light margin into brick 0 (its light box).
  CHECK(links_of(plan) == Links{{0, 1}, {1, 0}});
  const double m = s.frame.light_margin;
  CHECK(m == Approx(2 * 0.375 * 1.01));
  const Box& to0 = plan.bricks[1].sends.at(0).exclude;  // brick 0's light box
  CHECK(to0 == Box{{-12, -12, -12}, {m, 12, 12}});
  const Box& to1 = plan.bricks[0].sends.at(0).exclude;
  CHECK(to1 == Box{{-m, -12, -12}, {12, 12, 12}});
  // Seen along x both bricks cover the whole 64^2 grid.
  CHECK(same_rect(plan.bricks[1].sends[0].region, 0, 0, 64, 64));
  CHECK(same_rect(plan.bricks[0].sends[0].region, 0, 0, 64, 64));
  CHECK(plan.hidden == 0);
  CHECK(plan.renders == std::vector<std::vector<int>>{{0, 1}});
  CHECK(plan.shadow_senders == std::vector<std::vector<int>>{{0, 1}});
}

TEST_CASE("frame plan: side by side across the light, maps cover the receiver's half", "[plan]") {
  const Split s({1, 2, 1}, kViewFromMinusY, kFromPlusX);
  const FramePlan plan = s.plan();
  CHECK(links_of(plan) == Links{{0, 1}, {1, 0}});
  // Light travelling -x: the grid's u is -z, v is -y, texels 0.375 wide. Brick 1 (y > 0)
  // has v in [-12, m] of the grid's [-12, 12]: texel rows 0 .. floor(34.02) plus one of
  // bilinear footprint; brick 0 rows from floor(29.98) - 1 = 28 to the end.
  CHECK(same_rect(plan.bricks[0].sends.at(0).region, 0, 0, 64, 36));
  CHECK(same_rect(plan.bricks[1].sends.at(0).region, 0, 28, 64, 36));
  const double m = s.frame.light_margin;
  CHECK(plan.bricks[0].sends[0].exclude == Box{{-12, -m, -12}, {12, 12, 12}});
}

TEST_CASE("frame plan: 4x1x1, a brick shades those after it along the light and its neighbour", "[plan]") {
  {
    const Split s({4, 1, 1}, kViewFromMinusY, kFromPlusX);  // light travels -x: 3, 2, 1, 0
    CHECK(links_of(s.plan()) == links_where(4, [](int a, int b) { return b < a || b == a + 1; }));
  }
  {
    const Split s({4, 1, 1}, kViewFromMinusY, kFromMinusX);  // light travels +x: 0, 1, 2, 3
    CHECK(links_of(s.plan()) == links_where(4, [](int a, int b) { return b > a || b == a - 1; }));
  }
}

TEST_CASE("frame plan: a coarse light grid's margin reaches past the neighbour", "[plan]") {
  // 6 texels of 4 voxels: the light box grows by 2.02 texels = 8.08 voxels, more than a
  // 6-voxel brick, so a brick also shades the second brick above it against the light.
  const Split s({4, 1, 1}, kViewFromMinusY, kFromPlusX, 6);
  CHECK(s.frame.light_margin == Approx(8.08));
  CHECK(links_of(s.plan()) == links_where(4, [](int a, int b) { return b < a || b <= a + 2; }));
}

TEST_CASE("frame plan: 3x3x1 with light from +x, only bricks in reach of the light", "[plan]") {
  const Split s({3, 3, 1}, kViewFromMinusY, kFromPlusX);
  // Brick (x, y) sends to (x', y') when a ray along -x can go from one to the other's
  // light box: a neighbouring row at most (the light box reaches into it), and no more
  // than one column against the light.
  auto x = [](int id) { return id % 3; };
  auto y = [](int id) { return id / 3; };
  CHECK(links_of(s.plan()) == links_where(9, [&](int a, int b) {
          return std::abs(y(a) - y(b)) <= 1 && x(b) <= x(a) + 1;
        }));
}

TEST_CASE("frame plan: 2x2x2 with light from +x, every brick shades every other", "[plan]") {
  const Split s({2, 2, 2}, kViewFromMinusY, kFromPlusX);
  // Each brick touches all others (at least at the centre), and each light box reaches
  // the light margin into all of them.
  CHECK(links_of(s.plan()) == links_where(8, [](int, int) { return true; }));
}

TEST_CASE("frame plan: eye order and compositing group", "[plan]") {
  SECTION("view from -y: the y = 0 layer first") {
    const Split s({2, 2, 2}, kViewFromMinusY, kFromPlusX);
    const FramePlan plan = s.plan();
    // Ids are x + 2y + 4z; ties keep the id order.
    CHECK(plan.eye_order == std::vector<int>{0, 1, 4, 5, 2, 3, 6, 7});
    CHECK(plan.bricks[2].eye_position == 4);
    CHECK(plan.bricks[4].eye_position == 2);
    CHECK(plan.group == std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7});
    CHECK(plan.root == 0);
    CHECK(plan.root_in_group == 0);
    CHECK(plan.root_rank == 0);
  }
  SECTION("view from +z: the z = 1 layer first") {
    const Split s({2, 2, 2}, glm::dvec3(0, 0, -1), kFromPlusX);
    CHECK(s.plan().eye_order == std::vector<int>{4, 5, 6, 7, 0, 1, 2, 3});
  }
  SECTION("the plain eye order of all bricks") {
    const Split s({1, 3, 1}, glm::dvec3(0, -1, 0), kFromPlusX);  // from +y
    CHECK(eye_order(s.bricks, s.frame) == std::vector<int>{2, 1, 0});
  }
}

TEST_CASE("frame plan: a brick the TF hides takes part in no pass", "[plan]") {
  const Split s({2, 2, 2}, kViewFromMinusY, kFromPlusX);
  std::vector<char> visible = s.all_visible();
  visible[5] = 0;
  const BrickPlacement placement{{0, 1, 0, 1, 0, 1, 0, 1}, {0, 0}};
  const FramePlan plan = make_frame_plan(s.frame, s.bricks, visible, placement);
  CHECK(plan.hidden == 1);
  CHECK_FALSE(plan.bricks[5].visible);
  CHECK(plan.bricks[5].sends.empty());
  CHECK(plan.bricks[5].senders.empty());
  CHECK(links_of(plan) == links_where(8, [](int a, int b) { return a != 5 && b != 5; }));
  CHECK(plan.bricks[5].eye_position == -1);
  CHECK(plan.eye_order == std::vector<int>{0, 1, 4, 2, 3, 6, 7});
  CHECK(plan.bricks[2].eye_position == 3);
  CHECK(plan.group == std::vector<int>{0, 1, 2, 3, 4, 6, 7});
  CHECK(plan.renders == std::vector<std::vector<int>>{{0, 2, 4, 6}, {1, 3, 7}});
  CHECK(plan.shadow_senders == plan.renders);
}

TEST_CASE("frame plan: visibility under the TF reads the ghost voxels", "[plan]") {
  // Zero (fully transparent under make_scene's TF) below x = 12, one from there on.
  const Volume v = testing::float_volume({24, 8, 8}, glm::dvec3(1.0), [](int i, int, int) { return i >= 12 ? 1.0 : 0.0; });
  const Scene scene = testing::make_scene(v, kViewFromMinusY, kFromPlusX);
  const std::vector<Brick> bricks = make_bricks(v, {4, 1, 1});  // voxels 0-5, 6-11, 12-17, 18-23
  // Brick 1 owns only zeros but samples near its face read voxel 12.
  CHECK(visible_bricks(bricks, v, scene.transfer_function, scene.quality.tf_table_size) ==
        std::vector<char>{0, 1, 1, 1});
}

TEST_CASE("frame plan: the compositing root is the first visible brick on rank 0", "[plan]") {
  const Split s({2, 2, 2}, kViewFromMinusY, kFromPlusX);
  std::vector<char> visible = s.all_visible();
  // Worker 0 on rank 1 holds the even bricks, worker 1 on rank 0 the odd ones.
  const BrickPlacement placement{{0, 1, 0, 1, 0, 1, 0, 1}, {1, 0}};
  SECTION("all visible") {
    const FramePlan plan = make_frame_plan(s.frame, s.bricks, visible, placement);
    CHECK(plan.root == 1);
    CHECK(plan.root_in_group == 1);
    CHECK(plan.root_rank == 0);
  }
  SECTION("brick 1 hidden") {
    visible[1] = 0;
    const FramePlan plan = make_frame_plan(s.frame, s.bricks, visible, placement);
    CHECK(plan.group == std::vector<int>{0, 2, 3, 4, 5, 6, 7});
    CHECK(plan.root == 3);
    CHECK(plan.root_in_group == 2);
    CHECK(plan.root_rank == 0);
  }
  SECTION("rank 0 only displays: the first brick's rank ends with the image") {
    const BrickPlacement no_rank0{{0, 1, 0, 1, 0, 1, 0, 1}, {2, 1}};
    visible[0] = 0;
    const FramePlan plan = make_frame_plan(s.frame, s.bricks, visible, no_rank0);
    CHECK(plan.root == 1);
    CHECK(plan.root_in_group == 0);
    CHECK(plan.root_rank == 1);
  }
  SECTION("nothing visible") {
    const FramePlan plan = make_frame_plan(s.frame, s.bricks, std::vector<char>(8, 0), placement);
    CHECK(plan.hidden == 8);
    CHECK(plan.group.empty());
    CHECK(plan.eye_order.empty());
    CHECK(plan.root == -1);
    CHECK(plan.root_rank == 0);
    CHECK(plan.renders == std::vector<std::vector<int>>{{}, {}});
  }
}

TEST_CASE("frame plan: several bricks per worker, each in id order", "[plan]") {
  const Split s({2, 2, 2}, kViewFromMinusY, kFromPlusX);
  const BrickPlacement placement{{2, 0, 1, 2, 0, 1, 2, 0}, {0, 1, 1}};
  const FramePlan plan = make_frame_plan(s.frame, s.bricks, s.all_visible(), placement);
  CHECK(plan.renders == std::vector<std::vector<int>>{{1, 4, 7}, {2, 5}, {0, 3, 6}});
  CHECK(plan.shadow_senders == plan.renders);  // in 2x2x2 every brick sends
  SECTION("a brick with nobody to shade renders but sends nothing") {
    std::vector<char> visible(8, 0);
    visible[5] = 1;
    const FramePlan alone = make_frame_plan(s.frame, s.bricks, visible, placement);
    CHECK(alone.renders == std::vector<std::vector<int>>{{}, {5}, {}});
    CHECK(alone.shadow_senders == std::vector<std::vector<int>>{{}, {}, {}});
    CHECK(alone.root == 5);
    CHECK(alone.root_rank == 1);
  }
}

namespace {

DeviceMemory three_bricks_of_100_bytes() {
  DeviceMemory m;
  m.voxel_bytes = {100, 100, 100, 0};  // brick 3 is another device's
  m.resident = {0, 0, 0, 0};
  return m;
}

std::vector<std::vector<int>> releases(const std::vector<ResidencyStep>& steps) {
  std::vector<std::vector<int>> r;
  for (const ResidencyStep& s : steps) r.push_back(s.release);
  return r;
}

std::vector<bool> uploads(const std::vector<ResidencyStep>& steps) {
  std::vector<bool> u;
  for (const ResidencyStep& s : steps) u.push_back(s.upload);
  return u;
}

}  // namespace

TEST_CASE("frame plan: residency under a memory cap, least recently used out", "[plan]") {
  const std::vector<int> bricks = {0, 1, 2};
  SECTION("two of three fit") {
    const ResidencyPlan p = plan_residency(bricks, bricks, three_bricks_of_100_bytes(), 250);
    // Pass 1: 0 and 1 fit, 2 pushes out 0; pass 2 then finds each brick just released.
    CHECK(releases(p.shadow_pass) == std::vector<std::vector<int>>{{}, {}, {0}});
    CHECK(releases(p.render_pass) == std::vector<std::vector<int>>{{1}, {2}, {0}});
    CHECK(uploads(p.shadow_pass) == std::vector<bool>{true, true, true});
    CHECK(uploads(p.render_pass) == std::vector<bool>{true, true, true});
    CHECK(p.after.lru == std::vector<int>{1, 2});
    CHECK(p.after.resident == std::vector<char>{0, 1, 1, 0});
    // The next frame starts from there: brick 0 comes first and pushes out 1, and so on
    // (a cyclic use order defeats least-recently-used; the cap still holds).
    const ResidencyPlan next = plan_residency(bricks, {}, p.after, 250);
    CHECK(releases(next.shadow_pass) == std::vector<std::vector<int>>{{1}, {2}, {0}});
  }
  SECTION("a resident brick stays and releases nothing") {
    DeviceMemory m = three_bricks_of_100_bytes();
    m.lru = {1, 2};
    m.resident = {0, 1, 1, 0};
    const ResidencyPlan p = plan_residency({2}, {1, 2}, m, 250);
    CHECK(releases(p.shadow_pass) == std::vector<std::vector<int>>{{}});
    CHECK(releases(p.render_pass) == std::vector<std::vector<int>>{{}, {}});
    CHECK(uploads(p.render_pass) == std::vector<bool>{false, false});
    CHECK(p.after.lru == std::vector<int>{1, 2});
  }
  SECTION("no cap: everything goes up once and stays") {
    const ResidencyPlan p = plan_residency({2, 0}, bricks, three_bricks_of_100_bytes(), 0);
    CHECK(releases(p.render_pass) == std::vector<std::vector<int>>{{}, {}, {}});
    CHECK(uploads(p.shadow_pass) == std::vector<bool>{true, true});
    CHECK(uploads(p.render_pass) == std::vector<bool>{false, true, false});
    CHECK(p.after.lru == std::vector<int>{0, 1, 2});
  }
  SECTION("a brick larger than the cap goes up alone") {
    const ResidencyPlan p = plan_residency({}, bricks, three_bricks_of_100_bytes(), 50);
    CHECK(releases(p.render_pass) == std::vector<std::vector<int>>{{}, {0}, {1}});
    CHECK(p.after.lru == std::vector<int>{2});
  }
  SECTION("a brick that lost its copy to a wider ghost layer still counts until released") {
    DeviceMemory m = three_bricks_of_100_bytes();
    m.lru = {0, 1};
    m.resident = {0, 1, 0, 0};
    const ResidencyPlan p = plan_residency({}, {2}, m, 250);
    CHECK(releases(p.render_pass) == std::vector<std::vector<int>>{{0}});
    CHECK(p.after.lru == std::vector<int>{1, 2});
  }
}

// Translucency with spread split exactly (FrameSetup::light_from_volume_start): no maps,
// and each brick's light sweep covers the volume up to its own last plane. Planes along
// the light (the view 11 degrees off it): light from +x travels -x, planes are x =
// const, swept from x = 12 down.
TEST_CASE("frame plan: with the light from the volume's start, no maps and upstream light boxes", "[plan]") {
  Split s({2, 1, 1}, glm::normalize(glm::dvec3(-1, 0.2, 0)), kFromPlusX);
  testing::turn_on_scattering(s.scene, 2.0);
  s.frame = make_frame_setup(s.scene, s.volume);
  REQUIRE(s.frame.slices.normal.x == Approx(-1.0));
  CHECK(links_of(s.plan()) == Links{{0, 1}, {1, 0}});  // maps, as without spread
  s.frame.light_from_volume_start = true;
  const FramePlan plan = s.plan();
  CHECK(links_of(plan).empty());
  const double m = s.frame.light_margin, spacing = s.frame.slices.spacing;
  // Brick 1 (x > 0) meets the light first: from x = 12 to its last plane, in [0, spacing).
  const Box& first = plan.bricks[1].light_box;
  CHECK(first.hi == glm::dvec3(12, 12, 12));
  CHECK(first.lo.y == -12);
  CHECK(first.lo.x >= -m - 1e-9);
  CHECK(first.lo.x <= spacing - m + 1e-9);
  // Brick 0 (x < 0) is last along the light: it sweeps the whole volume's light.
  CHECK(plan.bricks[0].light_box == Box{{-12, -12, -12}, {12, 12, 12}});
  CHECK(same_rect(plan.bricks[0].light_rect, 0, 0, 64, 64));
  // One brick alone keeps its box: the single brick's sweep.
  Split one({1, 1, 1}, glm::normalize(glm::dvec3(-1, 0.2, 0)), kFromPlusX);
  one.frame.light_from_volume_start = true;
  CHECK(one.plan().bricks[0].light_box == one.bricks[0].box);
}
