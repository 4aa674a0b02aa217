// Tests of the built-in generated volumes (host/procedural.cpp): sizes and types, the head
// phantom's anatomy (skull shell, darker brain and ventricles, empty corners, mirror
// symmetry where only the skull and brain ellipsoids reach), and the error cases.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <catch2/catch.hpp>

#include "host/core/error.h"
#include "host/io/procedural.h"

using namespace dtvr;

namespace {

// The voxel whose centre is nearest to normalized coordinate x in [-1, 1] (the generators'
// mapping: x = 2 (i + 0.5) / n - 1).
int index_of(double x, int n) { return std::clamp(int(std::lround((x + 1.0) * n / 2.0 - 0.5)), 0, n - 1); }

double at(const Volume& v, double x, double y, double z) {
  return v.value(index_of(x, v.dims.x), index_of(y, v.dims.y), index_of(z, v.dims.z));
}

}  // namespace

TEST_CASE("procedural volumes respect dims and type", "[procedural]") {
  const glm::ivec3 dims(17, 9, 5);
  for (const std::string& name : procedural_names()) {
    CAPTURE(name);
    const Volume v = make_procedural(name, dims);
    CHECK(v.dims == dims);
    CHECK(v.spacing == glm::dvec3(1.0));
    const VoxelType expected = name == "blobs" ? VoxelType::Float32 : name == "ct_head" ? VoxelType::UInt16 : VoxelType::UInt8;
    CHECK(v.type == expected);
    CHECK(v.bytes.size() == v.voxel_count() * voxel_type_size(v.type));
  }
  const auto names = procedural_names();
  for (const char* expected : {"head_phantom", "sphere", "constant", "blobs", "ct_head"})
    CHECK(std::find(names.begin(), names.end(), expected) != names.end());
  // Even a single voxel is a valid volume.
  CHECK(make_procedural("head_phantom", glm::ivec3(1)).voxel_count() == 1);
}

TEST_CASE("head phantom looks like a head", "[procedural]") {
  const Volume v = make_procedural("head_phantom", glm::ivec3(128));
  const double centre = at(v, 0, 0, 0);
  // Skull: the shell between the outer ellipsoid (y semi-axis 0.92) and the brain (0.874).
  const double skull_y = (0.92 + 0.874) / 2;
  CHECK(at(v, 0, skull_y, 0) >= 240);
  CHECK(at(v, 0, -skull_y, 0) >= 240);
  CHECK(at(v, 0, 0, 0.89) >= 150);  // top of the skull: only 1.3 voxels thick here
  // Brain tissue at the centre, darker than bone.
  CHECK(centre >= 60);
  CHECK(centre <= 110);
  // The ventricles (ellipsoids c and d, at x = -+0.22, z = -0.25) are darker than the brain.
  CHECK(at(v, -0.22, 0, -0.25) < centre - 20);
  CHECK(at(v, 0.22, 0, -0.25) < centre - 20);
  // Ellipsoid e (y = 0.35) is brighter than the surrounding brain.
  CHECK(at(v, 0, 0.35, -0.25) > centre + 10);
  // Outside the head: the corners and the space around it are empty.
  for (int k : {0, 127})
    for (int j : {0, 127})
      for (int i : {0, 127}) CHECK(v.value(i, j, k) == 0);
  CHECK(at(v, 0.8, 0, 0) == 0);
  // Above z = 0.8 only the skull and brain ellipsoids reach, and they are symmetric in x.
  const int k = index_of(0.8, 128);
  int mismatches = 0;
  for (int j = 0; j < 128; ++j)
    for (int i = 0; i < 64; ++i) mismatches += v.value(i, j, k) != v.value(127 - i, j, k);
  CHECK(mismatches == 0);
  // Soft edges: crossing the outer surface passes through intermediate values, no jump
  // from 0 straight to bone.
  bool intermediate = false;
  for (int j = 127; j >= 64 && v.value(64, j, 64) < 200; --j) intermediate |= v.value(64, j, 64) > 0;
  CHECK(intermediate);
  // Densities stay in the 8-bit range with bone at the top.
  double lo, hi;
  v.min_max(lo, hi);
  CHECK(lo == 0);
  CHECK(hi >= 245);
}

TEST_CASE("sphere, constant and blobs", "[procedural]") {
  const Volume s = make_procedural("sphere", glm::ivec3(64));
  CHECK(at(s, 0, 0, 0) == 200);
  CHECK(s.value(0, 0, 0) == 0);
  CHECK(at(s, 0.8, 0, 0) == Approx(100).margin(30));
  CHECK(at(s, 0, 0, 0.5) == 200);
  CHECK(s.value(10, 20, 30) == s.value(63 - 10, 63 - 20, 63 - 30));

  const Volume c = make_procedural("constant", glm::ivec3(5, 6, 7));
  CHECK(std::all_of(c.bytes.begin(), c.bytes.end(), [](uint8_t b) { return b == 255; }));

  const Volume b = make_procedural("blobs", glm::ivec3(32, 24, 16));
  std::vector<float> values(b.voxel_count());
  std::memcpy(values.data(), b.bytes.data(), b.bytes.size());
  CHECK(std::all_of(values.begin(), values.end(), [](float x) { return std::isfinite(x) && x >= 0 && x <= 1; }));
  double lo, hi;
  b.min_max(lo, hi);
  CHECK(hi - lo > 0.3);  // real blobs, not a flat field
  CHECK(b.range_lo == lo);
  CHECK(b.range_hi == hi);
  // Deterministic: the same volume on every call.
  CHECK(make_procedural("blobs", glm::ivec3(32, 24, 16)).bytes == b.bytes);
}

TEST_CASE("CT head: Hounsfield values, sharp bone, cavities and noise", "[procedural]") {
  // Stored as HU + 1024: air 24, soft tissue ~1064, brain ~1059, cortical bone ~2624,
  // diploe ~1724, enamel ~3824; noise of 12 HU.
  const Volume v = make_procedural("ct_head", glm::ivec3(96, 96, 48));
  auto hu = [&](double x, double y, double z) { return at(v, x, y, z) - 1024.0; };
  CHECK(hu(0.95, 0.95, 0.95) == Approx(-1000).margin(50));  // air in the corner
  CHECK(hu(0, 0, 0.08) == Approx(35).margin(50));          // brain
  CHECK(hu(0, -0.83, 0) == Approx(40).margin(50));         // skin in front of the skull
  // The skull's side along x at the centre plane (its tables and diploe are one to two
  // voxels each at this size: partial volume mixes them).
  CHECK(hu(0.65, 0.02, 0.08) > 1000);
  CHECK(hu(0.03, -0.74, 0.3) < -500);  // the frontal sinus: air inside the bone
  CHECK(hu(0.0, -0.48, -0.6) > 2000);  // the front tooth
  // Sharp: from skin to bone within two voxels along x (no smooth ramp as the phantom's).
  const int j = index_of(0.02, 96), k = index_of(0.08, 48);
  int ramp = 0;
  for (int i = 48; i < 96; ++i) {
    const double h = v.value(i, j, k) - 1024.0;
    ramp += h > 300 && h < 1300;
  }
  CHECK(ramp <= 4);  // partial-volume voxels of both skull faces and the diploe's edges
  // Noise: neighbouring brain voxels differ, by about 12 HU * sqrt(2).
  double sum2 = 0;
  int n = 0;
  for (int i = 24; i < 36; ++i, ++n) {  // brain left of the ventricles
    const double d = v.value(i, 48, 26) - v.value(i + 1, 48, 26);
    sum2 += d * d;
  }
  CHECK(std::sqrt(sum2 / n) == Approx(12 * std::sqrt(2.0)).epsilon(0.5));
  CHECK(v.range_lo < 100);
  CHECK(v.range_hi > 3500);
  CHECK(make_procedural("ct_head", glm::ivec3(96, 96, 48)).bytes == v.bytes);  // deterministic
}

TEST_CASE("procedural errors", "[procedural]") {
  REQUIRE_THROWS_AS(make_procedural("teapot", glm::ivec3(8)), Error);
  // The message lists the valid names so the user can fix the scene.
  REQUIRE_THROWS_WITH(make_procedural("teapot", glm::ivec3(8)),
                      Catch::Contains("teapot") && Catch::Contains("head_phantom") && Catch::Contains("blobs"));
  REQUIRE_THROWS_AS(make_procedural("sphere", glm::ivec3(0, 8, 8)), Error);
  REQUIRE_THROWS_AS(make_procedural("sphere", glm::ivec3(8, -1, 8)), Error);
  // Refused before allocating 2^31 voxels.
  REQUIRE_THROWS_WITH(make_procedural("constant", glm::ivec3(2048, 1024, 1024)), Catch::Contains("2^30"));
}
