#include "host/slicing/brick.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "host/core/error.h"
#include "host/core/transfer_function.h"

namespace dtvr {

std::vector<double> brick_costs(const std::vector<Brick>& bricks) {
  std::vector<double> cost;
  for (const Brick& b : bricks)
    cost.push_back(double(b.voxel_hi.x - b.voxel_lo.x) * (b.voxel_hi.y - b.voxel_lo.y) *
                   (b.voxel_hi.z - b.voxel_lo.z));
  return cost;
}

namespace {

// value_min and value_max of b's buffer range, read in place from `bytes`: a box of
// `dims` voxels at `lo` of the volume that holds that range (x fastest, a row at a time).
void value_range_in(const uint8_t* bytes, const glm::ivec3& lo, const glm::ivec3& dims, VoxelType type, Brick& b) {
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  const glm::ivec3 d = b.buf_origin - lo;
  for (int a = 0; a < 3; ++a)
    if (d[a] < 0 || d[a] + b.buf_dims[a] > dims[a]) throw Error("internal: a brick's range outside the voxels read");
  with_voxel_type(type, [&](auto t) {
    using T = decltype(t);
    for (int k = 0; k < b.buf_dims.z; ++k)
      for (int j = 0; j < b.buf_dims.y; ++j) {
        const size_t first = (size_t(d.z + k) * dims.y + size_t(d.y + j)) * dims.x + size_t(d.x);
        for (size_t n = first, end = first + size_t(b.buf_dims.x); n < end; ++n) {
          const double v = double(voxel_at<T>(bytes, n));
          vmin = std::min(vmin, v);  // NaN compares false: skipped, as in Volume::min_max
          vmax = std::max(vmax, v);
        }
      }
  });
  b.value_min = vmin;
  b.value_max = vmax;
}

}  // namespace

std::vector<Brick> make_bricks(const Volume& volume, const glm::ivec3& counts) {
  for (int a = 0; a < 3; ++a)
    if (counts[a] < 1 || counts[a] > volume.dims[a])
      throw Error("distribution.bricks: " + std::to_string(counts[a]) + " bricks along axis " +
                  std::to_string(a) + " but the volume has " + std::to_string(volume.dims[a]) +
                  " voxels there");
  const glm::dvec3 half = volume.extent() * 0.5;
  std::vector<Brick> bricks;
  for (int z = 0; z < counts.z; ++z)
    for (int y = 0; y < counts.y; ++y)
      for (int x = 0; x < counts.x; ++x) {
        Brick b;
        b.id = int(bricks.size());
        b.index = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          const int i = b.index[a], n = volume.dims[a];
          b.voxel_lo[a] = int(int64_t(i) * n / counts[a]);
          b.voxel_hi[a] = int(int64_t(i + 1) * n / counts[a]);
          b.box.lo[a] = b.voxel_lo[a] * volume.spacing[a] - half[a];
          b.box.hi[a] = b.voxel_hi[a] * volume.spacing[a] - half[a];
          b.hi_inclusive[a] = i == counts[a] - 1;
        }
        b = with_ghost(b, volume, 1);
        if (volume.resident()) value_range_in(volume.bytes.data(), glm::ivec3(0), volume.dims, volume.type, b);
        else b.value_min = -(b.value_max = std::numeric_limits<double>::infinity());  // not read yet: any value
        bricks.push_back(b);
      }
  return bricks;
}

void set_value_range(Brick& b, const VoxelBox& box) { value_range_in(box.bytes.data(), box.lo, box.dims, box.type, b); }

Brick with_ghost(const Brick& brick, const Volume& volume, int ghost) {
  Brick b = brick;
  for (int a = 0; a < 3; ++a) {
    b.buf_origin[a] = std::max(b.voxel_lo[a] - ghost, 0);
    b.buf_dims[a] = std::min(b.voxel_hi[a] + ghost, volume.dims[a]) - b.buf_origin[a];
  }
  return b;
}

Brick with_buffer_covering(const Brick& brick, const Volume& volume, const Box& region, int ghost) {
  Brick b = brick;
  const glm::dvec3 half = volume.extent() * 0.5;
  for (int a = 0; a < 3; ++a) {
    const double s = volume.spacing[a];
    const int lo = int(std::floor((region.lo[a] + half[a]) / s)) - ghost;
    const int hi = int(std::ceil((region.hi[a] + half[a]) / s)) + ghost;
    const int end = std::max(b.buf_origin[a] + b.buf_dims[a], std::min(hi, volume.dims[a]));
    b.buf_origin[a] = std::min(b.buf_origin[a], std::max(lo, 0));
    b.buf_dims[a] = end - b.buf_origin[a];
  }
  return b;
}

bool brick_visible(const Brick& b, const Volume& volume, const TransferFunction& tf, int table_size) {
  // NaN voxels compare false both ways: keep such a brick.
  if (!(b.value_min <= b.value_max)) return true;
  return tf.max_table_opacity(volume.to_tf_coordinate(b.value_min), volume.to_tf_coordinate(b.value_max),
                              table_size) > 0.0;
}

int ghost_for_margin(const Volume& volume, double margin) {
  const double s = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  return 1 + int(std::ceil(margin / s));
}

const char* device_voxel_type(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return "uchar";
    case VoxelType::UInt16: return "ushort";
    default: return "float";
  }
}

size_t device_voxel_size(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return 1;
    case VoxelType::UInt16: return 2;
    default: return 4;
  }
}

size_t brick_voxel_bytes(const Volume& v, const Brick& b) {
  return size_t(b.buf_dims.x) * b.buf_dims.y * b.buf_dims.z * device_voxel_size(v.type);
}

void read_brick_voxels(const Volume& v, const Brick& b, uint8_t* out) {
  const size_t out_size = device_voxel_size(v.type);
  if (out_size == voxel_type_size(v.type) && v.type != VoxelType::Int16) {
    v.read_box_into(b.buf_origin, b.buf_dims, out);
    return;
  }
  // Converted a z slice at a time, so that the file's type is never held whole beside it.
  VoxelBox slice{b.buf_origin, {b.buf_dims.x, b.buf_dims.y, 1}, v.type, {}};
  slice.bytes.resize(slice.voxel_count() * voxel_type_size(v.type));
  for (int k = 0; k < b.buf_dims.z; ++k, out += slice.voxel_count() * 4) {
    slice.lo.z = b.buf_origin.z + k;
    v.read_box_into(slice.lo, slice.dims, slice.bytes.data());
    device_voxels(slice, out);
  }
}

void device_voxels(const VoxelBox& box, uint8_t* out) {
  if (device_voxel_size(box.type) == voxel_type_size(box.type) && box.type != VoxelType::Int16) {
    std::memcpy(out, box.bytes.data(), box.bytes.size());
    return;
  }
  with_voxel_type(box.type, [&](auto t) {
    using T = decltype(t);
    for (size_t n = 0, count = box.voxel_count(); n < count; ++n, out += 4) {
      const float f = float(voxel_at<T>(box.bytes.data(), n));  // int16 and float32 exactly
      std::memcpy(out, &f, 4);
    }
  });
}

std::vector<uint8_t> brick_voxels(const Volume& v, const Brick& b) {
  std::vector<uint8_t> out(brick_voxel_bytes(v, b));
  read_brick_voxels(v, b, out.data());
  return out;
}

bool precedes_along(const Brick& a, const Brick& b, const glm::dvec3& dir) {
  if (a.id == b.id) return false;
  for (int axis = 0; axis < 3; ++axis) {
    const int d = a.index[axis] - b.index[axis];
    if (dir[axis] == 0.0 ? d != 0 : d * dir[axis] > 0) return false;
  }
  return true;
}

}  // namespace dtvr

namespace dtvr {
double visibility_key(const Brick& b, const glm::dvec3& eye) {
  double key = 0;
  for (int a = 0; a < 3; ++a) key += std::max({0.0, b.box.lo[a] - eye[a], eye[a] - b.box.hi[a]});
  return key;
}
}  // namespace dtvr
