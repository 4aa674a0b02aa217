#include "host/io/gzip_file_source.h"

#include <algorithm>
#include <cstring>
#include <new>

#include "host/io/file_bytes.h"
#include "host/io/gzip.h"

namespace dtvr {

namespace {

// Decoded bytes handed on at a time.
constexpr size_t kDecodeChunk = size_t(4) << 20;

// Copies the rows of `to` (a box of `to_dims` voxels at `to_lo`) from `from`, a box that
// holds it; both x fastest, `size` bytes a voxel.
void copy_sub_box(const VoxelBox& from, const VoxelRegion& to, size_t size, uint8_t* out) {
  const size_t row = size_t(to.dims.x) * size;
  const glm::ivec3 d = to.lo - from.lo;
  for (int k = 0; k < to.dims.z; ++k)
    for (int j = 0; j < to.dims.y; ++j, out += row) {
      const size_t src = ((size_t(d.z + k) * from.dims.y + size_t(d.y + j)) * from.dims.x + size_t(d.x)) * size;
      std::memcpy(out, from.bytes.data() + src, row);
    }
}

}  // namespace

GzipFileSource::GzipFileSource(const std::string& path, uint64_t offset, uint64_t skip, const glm::ivec3& dims,
                               VoxelType type, bool big_endian)
    : path_(path), offset_(offset), skip_(skip), dims_(dims), type_(type), big_endian_(big_endian),
      kept_(std::make_shared<const std::vector<VoxelBox>>()) {
  const uint64_t size = file_size_or_fail(path);
  if (offset > size) fail_file(path, "ends before its voxel data");
  check_deflate_ratio(path, size - offset, skip + uint64_t(dims.x) * dims.y * dims.z * voxel_type_size(type));
}

void GzipFileSource::decode(uint64_t stop, const Sink& sink) const {
  ++decodes_;
  const uint64_t voxel_bytes = uint64_t(dims_.x) * dims_.y * dims_.z * voxel_type_size(type_);
  const uint64_t expected = skip_ + voxel_bytes;
  InflateReader reader(path_, file_feed(path_, offset_));
  std::vector<uint8_t> chunk(size_t(std::min<uint64_t>(kDecodeChunk, std::max<uint64_t>(expected, 1))));
  for (uint64_t left = skip_; left > 0;) {  // the bytes before the voxels ("byte skip")
    const uint64_t n = std::min<uint64_t>(left, chunk.size());
    reader.read(chunk.data(), n, expected);
    left -= n;
  }
  for (uint64_t at = 0; at < stop;) {
    const size_t n = size_t(std::min<uint64_t>(stop - at, chunk.size()));
    reader.read(chunk.data(), n, expected);
    sink(at, chunk.data(), n);
    at += n;
  }
  if (stop == voxel_bytes) reader.check_end(expected);
}

void GzipFileSource::decode_into(const std::vector<Target>& targets) const {
  if (targets.empty()) return;
  const uint64_t size = voxel_type_size(type_);
  // File byte of row r of target t; rows follow each other in the file.
  auto row_start = [&](const VoxelRegion& b, size_t r) {
    const uint64_t k = r / size_t(b.dims.y), j = r % size_t(b.dims.y);
    return ((uint64_t(b.lo.z) + k) * dims_.y + uint64_t(b.lo.y) + j) * dims_.x * size + uint64_t(b.lo.x) * size;
  };
  uint64_t stop = 0;
  for (const Target& t : targets) {
    const size_t rows = size_t(t.box.dims.y) * t.box.dims.z;
    stop = std::max(stop, row_start(t.box, rows - 1) + uint64_t(t.box.dims.x) * size);
  }
  std::vector<size_t> next_row(targets.size(), 0);  // per target: k * dims.y + j
  decode(stop, [&](uint64_t at, const uint8_t* data, size_t n) {
    const uint64_t end = at + n;
    for (size_t t = 0; t < targets.size(); ++t) {
      const VoxelRegion& b = targets[t].box;
      const uint64_t row_bytes = uint64_t(b.dims.x) * size;
      const size_t rows = size_t(b.dims.y) * b.dims.z;
      for (size_t& r = next_row[t]; r < rows; ++r) {
        const uint64_t s = row_start(b, r);
        if (s >= end) break;
        const uint64_t from = std::max(s, at), to = std::min(s + row_bytes, end);
        std::memcpy(targets[t].out + r * row_bytes + (from - s), data + (from - at), size_t(to - from));
        if (s + row_bytes > end) break;  // the row goes on in the next chunk
      }
    }
  });
  for (const Target& t : targets) to_host_order(t.out, t.box.voxel_count() * size, type_, big_endian_);
}

const VoxelBox* GzipFileSource::kept_box(const std::vector<VoxelBox>& kept, const VoxelRegion& r) const {
  for (const VoxelBox& b : kept)
    if (VoxelRegion{b.lo, b.dims}.contains(r)) return &b;
  return nullptr;
}

void GzipFileSource::read_box(const glm::ivec3& lo, const glm::ivec3& dims, uint8_t* out) const {
  std::shared_ptr<const std::vector<VoxelBox>> kept;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    kept = kept_;
  }
  const VoxelRegion wanted{lo, dims};
  if (const VoxelBox* b = kept_box(*kept, wanted)) {
    copy_sub_box(*b, wanted, voxel_type_size(type_), out);
    return;
  }
  decode_into({Target{wanted, out}});  // a miss: decode it alone, keep nothing
}

void GzipFileSource::prefetch(const std::vector<VoxelRegion>& boxes) const {
  std::shared_ptr<const std::vector<VoxelBox>> old;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    old = kept_;
  }
  const size_t size = voxel_type_size(type_);
  auto fresh = std::make_shared<std::vector<VoxelBox>>();
  std::vector<VoxelRegion> wanted;
  for (size_t i = 0; i < boxes.size(); ++i) {  // a box inside another one is served by it
    bool inside = false;
    for (size_t j = 0; j < boxes.size() && !inside; ++j)
      inside = j != i && boxes[j].contains(boxes[i]) && (!boxes[i].contains(boxes[j]) || j < i);
    if (!inside) wanted.push_back(boxes[i]);
  }
  uint64_t bytes = 0;
  for (const VoxelRegion& r : wanted) bytes += r.voxel_count() * size;
  check_fits_memory(path_, bytes);
  std::vector<Target> targets;
  try {
    fresh->reserve(wanted.size());
    for (const VoxelRegion& r : wanted) {
      VoxelBox box{r.lo, r.dims, type_, std::vector<uint8_t>(r.voxel_count() * size)};
      if (const VoxelBox* b = kept_box(*old, r)) copy_sub_box(*b, r, size, box.bytes.data());
      else targets.push_back(Target{r, nullptr});
      fresh->push_back(std::move(box));
    }
  } catch (const std::bad_alloc&) {
    fail_file(path_, "not enough memory to keep this process's " + std::to_string(bytes >> 20) + " MiB of voxels");
  }
  for (Target& t : targets)
    for (VoxelBox& b : *fresh)
      if (b.lo == t.box.lo && b.dims == t.box.dims) t.out = b.bytes.data();
  decode_into(targets);
  std::lock_guard<std::mutex> lock(mutex_);
  kept_ = std::move(fresh);
}

size_t GzipFileSource::kept_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t bytes = 0;
  for (const VoxelBox& b : *kept_) bytes += b.bytes.size();
  return bytes;
}

bool GzipFileSource::stream_slabs(int z0, int z1, size_t max_bytes,
                                  const std::function<void(const VoxelBox&)>& fn) const {
  if (z0 >= z1) return true;
  const uint64_t slice = uint64_t(dims_.x) * dims_.y * voxel_type_size(type_);
  const int step = int(std::max<uint64_t>(1, max_bytes / slice));
  VoxelBox slab{{0, 0, z0}, {dims_.x, dims_.y, std::min(step, z1 - z0)}, type_, {}};
  slab.bytes.resize(size_t(slice) * size_t(slab.dims.z));
  uint64_t slab_start = uint64_t(z0) * slice;
  decode(uint64_t(z1) * slice, [&](uint64_t at, const uint8_t* data, size_t n) {
    for (uint64_t end = at + n; at < end;) {
      if (at < slab_start) {  // before z0
        const uint64_t skip = std::min(end, slab_start) - at;
        data += skip;
        at += skip;
        continue;
      }
      const uint64_t fill = at - slab_start, take = std::min<uint64_t>(end - at, slab.bytes.size() - fill);
      std::memcpy(slab.bytes.data() + fill, data, size_t(take));
      data += take;
      at += take;
      if (fill + take < slab.bytes.size()) continue;
      to_host_order(slab.bytes, type_, big_endian_);
      fn(slab);
      slab_start += slab.bytes.size();
      slab.lo.z += slab.dims.z;
      slab.dims.z = std::min(step, z1 - slab.lo.z);
      if (slab.dims.z > 0) slab.bytes.resize(size_t(slice) * size_t(slab.dims.z));
    }
  });
  return true;
}

}  // namespace dtvr
