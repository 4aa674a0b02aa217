// Where a volume's voxels come from when a rank does not hold them all (issue #13): a
// file that can hand out any box of voxels, so that each rank reads only its bricks and
// their ghost layers, and reads a brick again rather than keeping it in host memory.
//
// A Volume (volume.h) holds either every voxel in `bytes` (resident) or only its header
// and a VoxelSource. Readers that can seek (raw, raw-encoded NRRD, HDF5 hyperslabs)
// implement one; the others load resident volumes.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace dtvr {

enum class VoxelType;

// Voxels of the box [lo, lo + dims) of a volume: x fastest, then y, then z, in the
// volume's type and host byte order.
struct VoxelBox {
  glm::ivec3 lo{0}, dims{0};
  VoxelType type{};
  std::vector<uint8_t> bytes;

  size_t voxel_count() const { return size_t(dims.x) * dims.y * dims.z; }
  // Widens [lo, hi] to hold the box's finite values (start from lo = inf, hi = -inf:
  // they stay so when none is finite), so that the ranges of many boxes combine.
  void widen_range(double& lo, double& hi) const;
};

// Calls fn(T{}) with T the box's voxel type (uint8_t, int16_t, uint16_t or float), so
// that a loop over the voxels compiles once per type instead of switching per voxel.
// Read a voxel with voxel_at<T>.
template <class Fn>
void with_voxel_type(VoxelType type, Fn&& fn);
template <class T>
inline T voxel_at(const uint8_t* bytes, size_t index) {
  T x;
  __builtin_memcpy(&x, bytes + index * sizeof(T), sizeof(T));  // the bytes need not be aligned for T
  return x;
}

// A box of a volume's voxels by position only: [lo, lo + dims).
struct VoxelRegion {
  glm::ivec3 lo{0}, dims{0};
  bool contains(const VoxelRegion& r) const {
    return glm::all(glm::lessThanEqual(lo, r.lo)) && glm::all(glm::lessThanEqual(r.lo + r.dims, lo + dims));
  }
  size_t voxel_count() const { return size_t(dims.x) * dims.y * dims.z; }
};

class VoxelSource {
 public:
  virtual ~VoxelSource() = default;
  // The file, for messages ("path: what").
  virtual std::string name() const = 0;
  // Fills `out` (dims.x * dims.y * dims.z voxels of the volume's type, host byte order)
  // with the box [lo, lo + dims), which lies inside the volume. Safe to call from several
  // threads at once (one per device). Throws dtvr::Error naming the file on a read that
  // fails or comes up short (a file truncated since it was opened).
  virtual void read_box(const glm::ivec3& lo, const glm::ivec3& dims, uint8_t* out) const = 0;
  // A hint: the boxes this process is about to read (its bricks and their ghost layers,
  // known once they are placed). A source that can only read front to back (a gzip
  // stream) decodes once and keeps them; one that can seek ignores it. Not to be called
  // while another thread reads.
  virtual void prefetch(const std::vector<VoxelRegion>& boxes) const { (void)boxes; }
  // Whether the voxels can only be decoded from the start (a gzip stream): then a rank
  // keeps its own boxes decoded in host memory (prefetch), rather than reading them again.
  virtual bool streamed() const { return false; }
  // Bytes prefetch keeps in host memory now.
  virtual size_t kept_bytes() const { return 0; }
  // Calls fn with consecutive boxes of whole z slices from z0 to z1, each of at most
  // `max_bytes` (at least one slice), and returns true; or returns false
  // at once, when read_box a slab at a time serves as well (a source that can seek).
  // for_each_slab (volume.h) calls it: one decode for a stream, not one per slab.
  virtual bool stream_slabs(int z0, int z1, size_t max_bytes,
                            const std::function<void(const VoxelBox&)>& fn) const {
    (void)z0, (void)z1, (void)max_bytes, (void)fn;
    return false;
  }
};

}  // namespace dtvr
