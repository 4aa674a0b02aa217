// Integer volumes have few distinct values, so their voxels are counted by raw value in
// one tight pass and each value's TF coordinate is computed once; a 500^3 uint16 volume
// takes a fraction of a second. Float volumes map every voxel.
#include "host/core/histogram.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "host/core/error.h"

namespace dtvr {
namespace {

size_t bin_of(double x, int bins) {
  return std::min(size_t(x * bins), size_t(bins - 1));
}

// The voxels of one stretch of memory (a resident volume's, or a slab read from a file).
struct Voxels {
  const uint8_t* p;
  size_t n;
};

// Voxel counts indexed by value - min(T), for the integer voxel types.
template <class T>
void count_by_value(const Voxels& voxels, std::vector<uint64_t>& counts) {
  for (size_t i = 0; i < voxels.n; ++i) {
    ++counts[size_t(int64_t(voxel_at<T>(voxels.p, i)) - std::numeric_limits<T>::min())];
  }
}

template <class T>
void add_integer_voxels(const Volume& v, const Voxels& voxels, std::vector<uint64_t>& bins) {
  std::vector<uint64_t> counts(size_t(1) << (8 * sizeof(T)), 0);
  count_by_value<T>(voxels, counts);
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 0) continue;
    const double value = double(int64_t(i) + std::numeric_limits<T>::min());
    bins[bin_of(v.to_tf_coordinate(value), int(bins.size()))] += counts[i];
  }
}

void add_float_voxels(const Volume& v, const Voxels& voxels, std::vector<uint64_t>& bins) {
  for (size_t i = 0; i < voxels.n; ++i) {
    const float x = voxel_at<float>(voxels.p, i);
    if (std::isnan(x)) continue;
    ++bins[bin_of(v.to_tf_coordinate(x), int(bins.size()))];
  }
}

void add_voxels(const Volume& v, const Voxels& voxels, std::vector<uint64_t>& bins) {
  with_voxel_type(v.type, [&](auto type) {
    using T = decltype(type);
    if constexpr (std::is_floating_point_v<T>) add_float_voxels(v, voxels, bins);
    else add_integer_voxels<T>(v, voxels, bins);
  });
}

}  // namespace

std::vector<uint64_t> tf_histogram(const Volume& v, int bins) { return tf_histogram(v, bins, 0, v.dims.z); }

std::vector<uint64_t> tf_histogram(const Volume& v, int bins, int z0, int z1) {
  if (bins < 1) throw Error("tf_histogram: bins must be >= 1, not " + std::to_string(bins));
  if (z0 < 0 || z1 > v.dims.z || z0 > z1) throw Error("internal: tf_histogram slices outside the volume");
  std::vector<uint64_t> counts(size_t(bins), 0);
  if (v.resident()) {
    const size_t slice = size_t(v.dims.x) * v.dims.y;
    add_voxels(v, Voxels{v.bytes.data() + size_t(z0) * slice * voxel_type_size(v.type), size_t(z1 - z0) * slice},
               counts);
    return counts;
  }
  for_each_slab(v, z0, z1, [&](const VoxelBox& slab) {
    add_voxels(v, Voxels{slab.bytes.data(), slab.voxel_count()}, counts);
  });
  return counts;
}

}  // namespace dtvr
