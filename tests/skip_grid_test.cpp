// Empty-space skipping's cell grid (host/slicing/skip_grid.h) on small generated
// volumes: which cells a TF hides and shows, the one-voxel border a trilinear sample
// reads, the cells' world boxes, the margin pre-integration grows them by, and the grid
// after the brick's buffer grew.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "host/slicing/skip_grid.h"
#include "tests/test_volumes.h"

using namespace dtvr;
using dtvr::testing::float_volume;

namespace {

// Opacity 0 up to x = 0.5, rising to 1 at x = 1.
TransferFunction upper_half_tf() {
  TransferFunction tf;
  tf.points = {{0.0, 1, 1, 1, 0.0}, {0.5, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 1.0}};
  return tf;
}

// 16^3 voxels (two cells per axis) of 0, with 1 at voxel `at`.
Volume one_voxel(glm::ivec3 at, glm::dvec3 spacing = glm::dvec3(1.0)) {
  return float_volume({16, 16, 16}, spacing, [=](int i, int j, int k) { return glm::ivec3(i, j, k) == at ? 1.0 : 0.0; });
}

Brick whole(const Volume& v) { return make_bricks(v, glm::ivec3(1))[0]; }

size_t visible_count(const Volume& v) { return SkipGrid(v, whole(v), upper_half_tf(), 256).visible_cells().size(); }

}  // namespace

TEST_CASE("skip grid: cell ranges include the one-voxel border on each side", "[skip]") {
  const Volume v = float_volume({16, 8, 8}, glm::dvec3(1.0), [](int i, int, int) { return i / 15.0; });
  const SkipGrid g(v, whole(v), upper_half_tf(), 256);
  REQUIRE(g.cells() == glm::ivec3(2, 1, 1));
  // Cell 0 owns voxels 0..7 and reads voxel 8 too; cell 1 owns 8..15 and reads voxel 7.
  CHECK(g.value_min({0, 0, 0}) == 0.0f);
  CHECK(g.value_max({0, 0, 0}) == float(8 / 15.0));
  CHECK(g.value_min({1, 0, 0}) == float(7 / 15.0));
  CHECK(g.value_max({1, 0, 0}) == 1.0f);
}

TEST_CASE("skip grid: a TF hides the cells that no sample reaching its support reads", "[skip]") {
  // Voxels 0..6 are read by cell 0 only, 7 and 8 by both, 9..15 by cell 1 only.
  CHECK(visible_count(one_voxel({3, 3, 3})) == 1);
  CHECK(visible_count(one_voxel({6, 3, 3})) == 1);
  CHECK(visible_count(one_voxel({7, 3, 3})) == 2);
  CHECK(visible_count(one_voxel({8, 3, 3})) == 2);
  CHECK(visible_count(one_voxel({9, 3, 3})) == 1);
  CHECK(visible_count(one_voxel({7, 7, 7})) == 8);  // on the border of every cell
  CHECK(visible_count(float_volume({16, 16, 16}, glm::dvec3(1.0), [](int, int, int) { return 0.0; })) == 0);
}

TEST_CASE("skip grid: visible cells' world boxes end half a voxel past their border voxel", "[skip]") {
  // Spacing 2 along x: voxel centre u is at world (u + 0.5) * 2 - 16.
  const Volume v = one_voxel({3, 3, 3}, glm::dvec3(2, 1, 1));
  const SkipGrid g(v, whole(v), upper_half_tf(), 256);
  REQUIRE(g.visible_cells().size() == 1);
  const Box& cell = g.visible_cells()[0];
  // Cell 0 covers u up to 7 (a sample there reads voxels 7 and 8, both its own or border),
  // and reaches out to everything clamped onto the buffer's low faces.
  CHECK(cell.hi.x == Approx(-1.0));
  CHECK(cell.hi.y == Approx(-0.5));
  CHECK(cell.lo.x <= -1e299);
  CHECK(g.visible_region().hi == cell.hi);
  CHECK(g.visible_region().lo == cell.lo);

  // The cell beyond voxel 8 starts where cell 0 ends, and reaches out on its high side.
  const Volume w = one_voxel({12, 12, 12});
  const SkipGrid h(w, whole(w), upper_half_tf(), 256);
  REQUIRE(h.visible_cells().size() == 1);
  CHECK(h.visible_cells()[0].lo == glm::dvec3(-0.5));
  CHECK(h.visible_cells()[0].hi.z >= 1e299);
}

TEST_CASE("skip grid: the margin grows every visible cell and the region, and shrinks back", "[skip]") {
  const Volume v = one_voxel({12, 3, 3});  // cell (1, 0, 0)
  SkipGrid g(v, whole(v), upper_half_tf(), 256);
  REQUIRE(g.visible_cells().size() == 1);
  g.set_margin(2.5);
  REQUIRE(g.visible_cells().size() == 1);
  CHECK(g.visible_cells()[0].lo.x == Approx(-3.0));
  CHECK(g.visible_cells()[0].hi.y == Approx(2.0));
  CHECK(g.visible_region().lo.x == Approx(-3.0));
  CHECK(g.visible_region().hi.z == Approx(2.0));
  g.set_margin(0.0);
  CHECK(g.visible_cells()[0].lo.x == Approx(-0.5));
  CHECK(g.visible_region().hi.y == Approx(-0.5));
}

TEST_CASE("skip grid: visibility follows what the TF table interpolates, and a new TF", "[skip]") {
  // Every voxel 0.5; the TF is 0 up to 0.6. A 256-entry table keeps 0.5 at 0; a 2-entry
  // table interpolates between x = 0 and x = 1 and gives 0.5 some opacity.
  TransferFunction tf;
  tf.points = {{0.0, 1, 1, 1, 0.0}, {0.6, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 1.0}};
  const Volume v = float_volume({16, 8, 8}, glm::dvec3(1.0), [](int, int, int) { return 0.5; });
  SkipGrid g(v, whole(v), tf, 256);
  CHECK(g.visible_cells().empty());
  CHECK(box_empty(g.visible_region()));
  g.set_transfer_function(tf, 2);
  CHECK(g.visible_cells().size() == 2);
  tf.points = {{0.0, 1, 1, 1, 0.1}, {1.0, 1, 1, 1, 0.1}};
  g.set_transfer_function(tf, 256);
  CHECK(g.visible_cells().size() == 2);
}

TEST_CASE("skip grid: a cell with no number in it is kept", "[skip]") {
  // Voxels x >= 7 NaN: cell 1 reads nothing else; cell 0 reads zeros beside them.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Volume v = float_volume({16, 8, 8}, glm::dvec3(1.0), [=](int i, int, int) { return i >= 7 ? nan : 0.0f; });
  const SkipGrid g(v, whole(v), upper_half_tf(), 256);
  CHECK(g.value_max({0, 0, 0}) == 0.0f);
  CHECK(!(g.value_min({1, 0, 0}) <= g.value_max({1, 0, 0})));
  REQUIRE(g.visible_cells().size() == 1);
  CHECK(g.visible_cells()[0].lo.x == Approx(-0.5));
}

TEST_CASE("skip grid: cells tile the brick's buffer, ghost voxels included, and retile", "[skip]") {
  Volume v = float_volume({32, 16, 16}, glm::dvec3(1.0), [](int i, int, int) { return double(i); });
  v.range_hi = 31.0;
  const Volume& cv = v;
  const Brick b = make_bricks(cv, {2, 1, 1})[1];  // owns x 16..31, buffer from 15
  REQUIRE(b.buf_origin.x == 15);
  TransferFunction tf;  // shows values above 0.65 * 31 = 20.15
  tf.points = {{0.0, 1, 1, 1, 0.0}, {0.65, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 1.0}};
  SkipGrid g(cv, b, tf, 256);
  CHECK(g.cells() == glm::ivec3(3, 2, 2));  // 17 buffer voxels along x
  CHECK(g.value_min({0, 0, 0}) == 15.0f);
  CHECK(g.value_max({0, 0, 0}) == 23.0f);
  CHECK(g.value_min({2, 0, 0}) == 30.0f);
  // Every cell reads a value above 20.15 (cell 0 up to 23).
  CHECK(g.visible_cells().size() == 12);
  const Brick grown = with_ghost(b, cv, 5);
  REQUIRE(grown.buf_origin.x == 11);
  g.retile(grown);
  CHECK(g.cells() == glm::ivec3(3, 2, 2));  // 21 voxels
  CHECK(g.value_min({0, 0, 0}) == 11.0f);
  CHECK(g.value_max({0, 0, 0}) == 19.0f);
  // Cell 0 now reads 11..19 only, all under the TF's support: hidden.
  CHECK(g.visible_cells().size() == 8);
}
