// Tests of tf_histogram: every voxel with a value lands in the bin of its TF coordinate,
// for integer types (counted by value) and float32 (mapped per voxel).
#include "host/core/histogram.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <vector>

#include "host/core/error.h"
#include "tests/test_volumes.h"

using dtvr::Volume;
using dtvr::VoxelType;

namespace {

// A row of voxels with the given values, mapped to the TF by [lo, hi].
template <class T>
Volume row_volume(VoxelType type, const std::vector<T>& values, double lo, double hi) {
  Volume v;
  v.dims = glm::ivec3(int(values.size()), 1, 1);
  v.type = type;
  v.range_lo = lo;
  v.range_hi = hi;
  v.bytes.resize(values.size() * sizeof(T));
  std::memcpy(v.bytes.data(), values.data(), v.bytes.size());
  return v;
}

uint64_t total(const std::vector<uint64_t>& counts) {
  return std::accumulate(counts.begin(), counts.end(), uint64_t(0));
}

}  // namespace

TEST_CASE("tf_histogram counts uint8 voxels by TF coordinate", "[scene_json][histogram]") {
  const std::vector<uint8_t> values = {0, 10, 127, 128, 200, 255, 255, 64};
  const Volume full = row_volume(VoxelType::UInt8, values, 0, 255);
  // x = v / 255 in quarters; 255 (x = 1) goes in the last bin.
  CHECK(dtvr::tf_histogram(full, 4) == std::vector<uint64_t>{2, 2, 1, 3});
  const Volume narrow = row_volume(VoxelType::UInt8, values, 100, 200);
  CHECK(dtvr::tf_histogram(narrow, 4) == std::vector<uint64_t>{3, 2, 0, 3});
  CHECK(dtvr::tf_histogram(narrow, 1) == std::vector<uint64_t>{8});
  CHECK(total(dtvr::tf_histogram(full, 7)) == full.voxel_count());
}

TEST_CASE("tf_histogram counts signed and unsigned 16-bit voxels", "[scene_json][histogram]") {
  const Volume s16 =
      row_volume<int16_t>(VoxelType::Int16, {-32768, -100, 0, 99, 100, 32767}, -100, 100);
  CHECK(dtvr::tf_histogram(s16, 2) == std::vector<uint64_t>{2, 4});
  const Volume u16 = row_volume<uint16_t>(VoxelType::UInt16, {0, 1000, 65535, 30000}, 0, 65535);
  CHECK(dtvr::tf_histogram(u16, 3) == std::vector<uint64_t>{2, 1, 1});
}

TEST_CASE("tf_histogram maps float32 voxels through the range", "[scene_json][histogram]") {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> values = {-2, -1, -0.5f, 0, 0.49f, 0.5f, 1, 3, nan};
  const Volume v = row_volume(VoxelType::Float32, values, -1, 1);
  // x = (v + 1) / 2: 0, 0, 0.25, 0.5, 0.745, 0.75, 1, 1; NaN is not counted.
  const auto counts = dtvr::tf_histogram(v, 4);
  CHECK(counts == std::vector<uint64_t>{2, 1, 2, 3});
  CHECK(total(counts) == v.voxel_count() - 1);
  // A flat range puts everything above it at x = 1.
  CHECK(dtvr::tf_histogram(row_volume(VoxelType::Float32, values, 0, 0), 2) ==
        std::vector<uint64_t>{4, 4});
}

TEST_CASE("tf_histogram agrees with to_tf_coordinate on a volume", "[scene_json][histogram]") {
  const Volume v = dtvr::testing::radial_volume(16);
  const int bins = 10;
  std::vector<uint64_t> expected(bins, 0);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i)
        ++expected[std::min(int(v.to_tf_coordinate(v.value(i, j, k)) * bins), bins - 1)];
  CHECK(dtvr::tf_histogram(v, bins) == expected);
  CHECK_THROWS_AS(dtvr::tf_histogram(v, 0), dtvr::Error);
}
