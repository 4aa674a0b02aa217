// Small float32 volumes built from a function of the voxel index, for unit tests.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/glm.hpp>

#include "host/core/volume.h"

namespace dtvr::testing {

// dims voxels with value f(i, j, k), x fastest; range 0..1 unless the caller sets it.
template <class F>
Volume float_volume(glm::ivec3 d, glm::dvec3 spacing, F f) {
  Volume v;
  v.dims = d;
  v.spacing = spacing;
  v.type = VoxelType::Float32;
  v.range_lo = 0.0;
  v.range_hi = 1.0;
  v.bytes.resize(size_t(d.x) * d.y * d.z * sizeof(float));
  size_t n = 0;
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i, ++n) {
        const float x = float(f(i, j, k));
        std::memcpy(v.bytes.data() + n * sizeof(float), &x, sizeof(float));
      }
  return v;
}

// A plate `thickness` voxels thick across z, centred in a w x w x depth volume, with a
// smooth in-plane pattern (values 0.6..1, 0 outside the plate): the thin slab that
// grazing views cut with few slices.
inline Volume thin_slab_volume(int w, int depth, int thickness) {
  const int k0 = (depth - thickness) / 2;
  return float_volume({w, w, depth}, glm::dvec3(1.0), [=](int i, int j, int k) {
    if (k < k0 || k >= k0 + thickness) return 0.0;
    return 0.8 + 0.2 * std::sin(6.2832 * i / w) * std::cos(6.2832 * j / w);
  });
}

// A radial field 1 - r / (n / 2) (clamped at 0), n^3 voxels: every TF value in (0, 1) is a
// spherical shell, and a TF spike of width w is a shell w * n / 2 voxels thick.
inline Volume radial_volume(int n) {
  return float_volume({n, n, n}, glm::dvec3(1.0), [=](int i, int j, int k) {
    const glm::dvec3 c = glm::dvec3(i, j, k) + 0.5 - 0.5 * n;
    return std::max(0.0, 1.0 - glm::length(c) / (0.5 * n));
  });
}

// A float32 volume with the voxels x in [x0, x1) set to 0 (and range_lo to 0): an empty
// region, which a TF that hides 0 leaves out (its bricks are skipped).
inline Volume zero_x_range(Volume v, int x0, int x1) {
  const float zero = 0.0f;
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = x0; i < x1; ++i)
        std::memcpy(&v.bytes[((size_t(k) * v.dims.y + j) * v.dims.x + i) * sizeof(float)], &zero, sizeof(float));
  v.range_lo = 0.0;
  return v;
}

}  // namespace dtvr::testing
