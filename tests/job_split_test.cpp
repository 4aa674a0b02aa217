// Tests of the job split that dtvr info reports (host/cli/job_split.h): the suggested
// brick grid for N ranks, and each rank's bricks, voxels and device bytes with ghosts.
#include <catch2/catch.hpp>

#include "host/cli/job_split.h"
#include "host/core/error.h"

using namespace dtvr;

namespace {

Volume cube_u8(const glm::ivec3& dims) {
  Volume v;
  v.dims = dims;
  v.bytes.assign(v.voxel_count(), 7);
  return v;
}

}  // namespace

TEST_CASE("job split: suggested bricks cut the longest axis by the largest factors", "[info]") {
  CHECK(suggest_bricks({256, 256, 128}, 4) == glm::ivec3(2, 2, 1));
  CHECK(suggest_bricks({256, 256, 128}, 8) == glm::ivec3(2, 2, 2));
  CHECK(suggest_bricks({100, 10, 10}, 6) == glm::ivec3(6, 1, 1));
  CHECK(suggest_bricks({181, 217, 181}, 3) == glm::ivec3(1, 3, 1));
  CHECK(suggest_bricks({64, 64, 64}, 1) == glm::ivec3(1, 1, 1));
  CHECK(suggest_bricks({4, 4, 4}, 7) == glm::ivec3(1, 1, 1));  // no axis has room for 7
}

TEST_CASE("job split: ranks get the bricks longest-first, device bytes with the ghost layer", "[info]") {
  const Volume v = cube_u8({16, 16, 16});
  const JobSplit split = split_job(v, {2, 1, 1}, 2);
  REQUIRE(split.ranks.size() == 2);
  for (const RankShare& share : split.ranks) {
    CHECK(share.bricks.size() == 1);
    CHECK(share.owned_voxels == 8 * 16 * 16);
    CHECK(share.device_bytes == 9 * 16 * 16);  // one ghost layer on the inner face
  }
  const JobSplit three = split_job(v, {1, 1, 3}, 2);
  CHECK(three.ranks[0].bricks.size() + three.ranks[1].bricks.size() == 3);
  CHECK(three.ranks[0].owned_voxels + three.ranks[1].owned_voxels == v.voxel_count());
  const JobSplit idle = split_job(v, {1, 1, 1}, 3);
  CHECK(idle.ranks[1].bricks.empty());
  CHECK(idle.ranks[2].device_bytes == 0);
  CHECK_THROWS_AS(split_job(v, {17, 1, 1}, 2), Error);
}

// The split of a job whose scene names none (mpirun -np N uses its N ranks).
TEST_CASE("job split: a scene without a split takes one for its workers", "[info]") {
  Scene s;
  CHECK(automatic_bricks(s, {256, 256, 128}, 4, false) == glm::ivec3(2, 2, 1));
  CHECK(automatic_bricks(s, {256, 256, 128}, 1, false) == glm::ivec3(1, 1, 1));  // one device: one brick
  s.distribution.given = true;  // named, [1, 1, 1] included: kept
  CHECK(automatic_bricks(s, {256, 256, 128}, 4, false) == glm::ivec3(1, 1, 1));
  s.distribution = Distribution{};
  s.light.scattering.given = true;
  s.light.scattering.albedo = 0.8;
  s.light.scattering.spread = 1.0;
  REQUIRE(s.light.scattering.on());
  CHECK(automatic_bricks(s, {256, 256, 128}, 4, false) == glm::ivec3(1, 1, 1));  // each brick would sweep from the start
  CHECK(automatic_bricks(s, {256, 256, 128}, 4, true) == glm::ivec3(2, 2, 1));   // --scattering-split local
}
