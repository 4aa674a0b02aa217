#include "host/core/volume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "host/core/error.h"

namespace dtvr {

const char* voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return "uint8";
    case VoxelType::Int16: return "int16";
    case VoxelType::UInt16: return "uint16";
    case VoxelType::Float32: return "float32";
  }
  return "?";
}

size_t voxel_type_size(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return 1;
    case VoxelType::Int16:
    case VoxelType::UInt16: return 2;
    case VoxelType::Float32: return 4;
  }
  return 0;
}

std::optional<uint64_t> voxel_count_within(const glm::ivec3& dims, uint64_t limit) {
  uint64_t n = 1;
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 1 || uint64_t(dims[a]) > limit / n) return std::nullopt;
    n *= uint64_t(dims[a]);
  }
  return n;
}

double voxel_value(const uint8_t* p, VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return *p;
    case VoxelType::Int16: { int16_t x; std::memcpy(&x, p, 2); return x; }
    case VoxelType::UInt16: { uint16_t x; std::memcpy(&x, p, 2); return x; }
    case VoxelType::Float32: { float x; std::memcpy(&x, p, 4); return x; }
  }
  return 0.0;
}

static double value_at_index(const Volume& v, size_t idx) {
  return voxel_value(v.bytes.data() + idx * voxel_type_size(v.type), v.type);
}

// Widens [lo, hi] by the finite values of `count` voxels at `p`.
static void widen_by_finite(const uint8_t* p, size_t count, VoxelType type, double& lo, double& hi) {
  const size_t size = voxel_type_size(type);
  for (size_t i = 0; i < count; ++i) {
    const double x = voxel_value(p + i * size, type);
    if (!std::isfinite(x)) continue;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
}

void VoxelBox::widen_range(double& lo_value, double& hi_value) const {
  widen_by_finite(bytes.data(), voxel_count(), type, lo_value, hi_value);
}

VoxelBox Volume::read_box(const glm::ivec3& lo, const glm::ivec3& box_dims) const {
  VoxelBox box;
  box.lo = lo;
  box.dims = box_dims;
  box.type = type;
  if (box_dims.x < 1 || box_dims.y < 1 || box_dims.z < 1) throw Error("internal: empty voxel box");
  box.bytes.resize(box.voxel_count() * voxel_type_size(type));
  read_box_into(lo, box_dims, box.bytes.data());
  return box;
}

void Volume::read_box_into(const glm::ivec3& lo, const glm::ivec3& box_dims, uint8_t* out) const {
  for (int a = 0; a < 3; ++a)
    if (lo[a] < 0 || box_dims[a] < 1 || lo[a] + box_dims[a] > dims[a])
      throw Error("internal: voxel box outside the volume");
  if (!resident()) {
    if (!source) throw Error("internal: the volume has neither voxels nor a file to read them from");
    source->read_box(lo, box_dims, out);
    return;
  }
  const size_t row = size_t(box_dims.x) * voxel_type_size(type);
  for (int k = 0; k < box_dims.z; ++k)
    for (int j = 0; j < box_dims.y; ++j, out += row) {
      const size_t src = ((size_t(lo.z + k) * dims.y + (lo.y + j)) * dims.x + lo.x) * voxel_type_size(type);
      std::memcpy(out, bytes.data() + src, row);
    }
}

double Volume::value(int i, int j, int k) const {
  return value_at_index(*this, (size_t(k) * dims.y + j) * dims.x + i);
}

void Volume::min_max(double& lo, double& hi) const {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  if (resident()) widen_by_finite(bytes.data(), voxel_count(), type, lo, hi);
  else for_each_slab(*this, 0, dims.z, [&](const VoxelBox& slab) { slab.widen_range(lo, hi); });
  if (lo > hi) lo = hi = 0.0;  // no finite value at all
}

void for_each_slab(const Volume& v, int z0, int z1, const std::function<void(const VoxelBox&)>& fn) {
  const uint64_t slice = uint64_t(v.dims.x) * v.dims.y * voxel_type_size(v.type);
  const uint64_t max_bytes = uint64_t(64) << 20;
  // A stream decodes once for all the slabs, not once for each.
  if (!v.resident() && v.source && v.source->stream_slabs(z0, z1, max_bytes, fn)) return;
  const int step = int(std::max<uint64_t>(1, max_bytes / slice));
  for (int z = z0; z < z1; z += step) fn(v.read_box({0, 0, z}, {v.dims.x, v.dims.y, std::min(step, z1 - z)}));
}

bool Volume::inside(const glm::dvec3& p) const {
  const glm::dvec3 h = extent() * 0.5;
  return p.x >= -h.x && p.x <= h.x && p.y >= -h.y && p.y <= h.y && p.z >= -h.z && p.z <= h.z;
}

double Volume::sample(const glm::dvec3& p) const {
  // Continuous voxel coordinate u = p / s + n / 2 - 0.5; voxel centres are integers.
  const glm::dvec3 u = p / spacing + glm::dvec3(dims) * 0.5 - 0.5;
  int i0[3], i1[3];
  double f[3] = {};
  for (int a = 0; a < 3; ++a) {
    const double fl = std::floor(u[a]);
    f[a] = u[a] - fl;
    i0[a] = std::clamp(int(fl), 0, dims[a] - 1);
    i1[a] = std::clamp(int(fl) + 1, 0, dims[a] - 1);
  }
  auto v = [&](int x, int y, int z) { return value(x ? i1[0] : i0[0], y ? i1[1] : i0[1], z ? i1[2] : i0[2]); };
  const double c00 = v(0, 0, 0) * (1 - f[0]) + v(1, 0, 0) * f[0];
  const double c10 = v(0, 1, 0) * (1 - f[0]) + v(1, 1, 0) * f[0];
  const double c01 = v(0, 0, 1) * (1 - f[0]) + v(1, 0, 1) * f[0];
  const double c11 = v(0, 1, 1) * (1 - f[0]) + v(1, 1, 1) * f[0];
  const double c0 = c00 * (1 - f[1]) + c10 * f[1];
  const double c1 = c01 * (1 - f[1]) + c11 * f[1];
  return c0 * (1 - f[2]) + c1 * f[2];
}

double Volume::to_tf_coordinate(double value) const {
  if (range_hi == range_lo) return value <= range_lo ? 0.0 : 1.0;
  return std::clamp((value - range_lo) / (range_hi - range_lo), 0.0, 1.0);
}

}  // namespace dtvr
