// Voxels in a gzip stream (gzip-encoded NRRD and its detached data file): a stream can
// only be decoded front to back, so the boxes a rank will read (its bricks and their
// ghost layers, known once they are placed) are given beforehand (prefetch), decoded in
// one pass and kept, and read_box serves them from memory (issue #13). A box that was
// not kept (a brick that moved, a ghost that widened) is decoded again from the stream,
// not refused. Only the kept boxes are ever held: never the whole volume.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "host/core/volume.h"
#include "host/core/voxel_source.h"

namespace dtvr {

class GzipFileSource : public VoxelSource {
 public:
  // The stream starts at byte `offset` of `path` and decodes to `skip` bytes to ignore,
  // then the voxels (dims of `type`, x fastest, big- or little-endian). The deflate-ratio
  // guard (host/io/gzip.h) is checked here; the stream itself when it is decoded.
  GzipFileSource(const std::string& path, uint64_t offset, uint64_t skip, const glm::ivec3& dims, VoxelType type,
                 bool big_endian);

  std::string name() const override { return path_; }
  void read_box(const glm::ivec3& lo, const glm::ivec3& dims, uint8_t* out) const override;
  bool streamed() const override { return true; }
  void prefetch(const std::vector<VoxelRegion>& boxes) const override;
  size_t kept_bytes() const override;
  bool stream_slabs(int z0, int z1, size_t max_bytes, const std::function<void(const VoxelBox&)>& fn) const override;
  // Passes over the stream so far (prefetch, misses, slab scans): what tests count.
  int decodes() const { return decodes_; }

 private:
  struct Target {
    VoxelRegion box;
    uint8_t* out;  // box.voxel_count() voxels
  };
  using Sink = std::function<void(uint64_t at, const uint8_t* data, size_t n)>;
  // Decodes the voxel bytes [0, stop) in chunks to sink(at, data, n), `at` counted from
  // the first voxel; a decode to the last voxel also checks the stream's end.
  void decode(uint64_t stop, const Sink& sink) const;
  // One decode that fills every target (host byte order).
  void decode_into(const std::vector<Target>& targets) const;
  // The kept box holding `r`, or null.
  const VoxelBox* kept_box(const std::vector<VoxelBox>& kept, const VoxelRegion& r) const;

  std::string path_;
  uint64_t offset_, skip_;
  glm::ivec3 dims_;
  VoxelType type_;
  bool big_endian_;
  mutable std::mutex mutex_;
  mutable std::shared_ptr<const std::vector<VoxelBox>> kept_;  // replaced whole by prefetch
  mutable std::atomic<int> decodes_{0};
};

}  // namespace dtvr
