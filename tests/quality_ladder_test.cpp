// Progressive quality (host/view/quality_ladder.h): the level follows measured times.
#include <catch2/catch.hpp>

#include "host/io/scene_file.h"
#include "host/view/quality_ladder.h"

using namespace dtvr;

TEST_CASE("the ladder picks the best level that the measured costs fit in the budget", "[view][ladder]") {
  QualityLadder ladder(0.1);
  const auto& levels = ladder.levels();
  REQUIRE(levels.front().work() == 1.0);
  for (size_t i = 1; i < levels.size(); ++i) CHECK(levels[i].work() < levels[i - 1].work());

  SECTION("fast enough for full quality: full quality while dragging") {
    ladder.record(-1, 0.02);
    CHECK(ladder.choose() == 0);
  }
  SECTION("a full frame of 0.8 s: a level with about an eighth of the work or less") {
    ladder.record(-1, 0.8);
    const int level = ladder.choose();
    CHECK(levels[size_t(level)].work() <= 0.125 + 1e-12);
    CHECK(ladder.predicted(level) <= 0.1);
    CHECK(ladder.predicted(level - 1) > 0.1);
  }
  SECTION("a fixed cost per frame, seen in two levels, keeps the ladder from climbing too far") {
    ladder.record(-1, 1.05);     // 0.05 fixed + 1.0 per unit of work
    ladder.record(10, 0.05 + 1.0 * levels[10].work());
    const int level = ladder.choose();
    CHECK(0.05 + levels[size_t(level)].work() <= 0.1 + 1e-9);
    CHECK(ladder.predicted(level) == Approx(0.05 + levels[size_t(level)].work()).margin(1e-6));
  }
  SECTION("a level measured slower than predicted is left for a cheaper one") {
    ladder.record(-1, 0.8);
    const int first = ladder.choose();
    ladder.record(first, 0.3);
    ladder.record(first, 0.3);
    CHECK(ladder.choose() > first);
  }
  SECTION("a level left after one slow frame is tried again once that time is old") {
    const auto seconds = [&](int level) { return 0.7 * levels[size_t(level)].work(); };  // 0.7 s a full frame
    ladder.record(-1, seconds(0));
    const int first = ladder.choose();
    ladder.record(first, 1.0);  // a load spike
    int level = ladder.choose();
    REQUIRE(level > first);
    for (int frame = 0; frame < 100 && level != first; ++frame) {
      ladder.record(level, seconds(level));  // the machine is quiet again
      level = ladder.choose();
    }
    CHECK(level == first);
  }
  SECTION("nothing fits: the cheapest level") {
    ladder.record(-1, 1000.0);
    CHECK(ladder.choose() == int(levels.size()) - 1);
  }
}

TEST_CASE("a reduced scene scales image and light buffer and spreads the slices", "[view][ladder]") {
  Scene scene = default_scene();
  scene.quality.slice_spacing = 0.5;
  scene.quality.error_target = 0.01;
  const Scene r = reduced_scene(scene, {0.25, 2.0});
  CHECK(r.image.width == scene.image.width / 4);
  CHECK(r.image.height == scene.image.height / 4);
  CHECK(r.quality.light_resolution == scene.quality.light_resolution / 4);
  CHECK(r.quality.slice_spacing == 1.0);
  CHECK_FALSE(r.quality.slice_spacing_auto);
  CHECK(r.quality.error_target == 0.0);
  scene.image.width = 20;
  CHECK(reduced_scene(scene, {0.125, 4.0}).image.width == 16);  // never below 16 pixels
}
