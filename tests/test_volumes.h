// Small float32 volumes built from a function of the voxel index, for unit tests.
#pragma once
#include <cstring>

#include <glm/glm.hpp>

#include "volume.h"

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

}  // namespace dtvr::testing
