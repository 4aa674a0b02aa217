#include "host/io/raw_file_source.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "host/core/error.h"
#include "host/io/file_bytes.h"

namespace dtvr {

namespace {
// The most a sieved read of one slice's rows takes at once.
constexpr uint64_t kMaxSieveBytes = uint64_t(64) << 20;
}  // namespace

RawFileSource::RawFileSource(const std::string& path, uint64_t offset, const glm::ivec3& dims, VoxelType type,
                             bool big_endian)
    : path_(path), offset_(offset), dims_(dims), type_(type), big_endian_(big_endian) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) fail_file(path, std::string("cannot open for reading: ") + std::strerror(errno));
}

RawFileSource::~RawFileSource() {
  if (fd_ >= 0) ::close(fd_);
}

void RawFileSource::read_exactly(uint64_t at, uint8_t* out, size_t count) const {
  while (count > 0) {
    // pread keeps no file position, so the device threads can read at once.
    const ssize_t got = ::pread(fd_, out, count, off_t(at));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail_file(path_, "read failed at byte " + std::to_string(at) + ": " + std::strerror(errno));
    if (got == 0) fail_file(path_, "ends at byte " + std::to_string(at) + " (truncated since it was opened?)");
    at += uint64_t(got);
    out += got;
    count -= size_t(got);
  }
}

void RawFileSource::read_box(const glm::ivec3& lo, const glm::ivec3& dims, uint8_t* out) const {
  const uint64_t size = voxel_type_size(type_);
  const uint64_t row = uint64_t(dims.x) * size, volume_row = uint64_t(dims_.x) * size;
  // Whole rows of the volume are contiguous in the file: read a run of them at once.
  const bool full_rows = dims.x == dims_.x;
  // Part rows: a slice's rows lie `volume_row` apart. Where they fill a good part of the
  // span from the first to the last, one read of the span and a copy of each row
  // ("data sieving") beats a system call per row: a 2x2x2 split of 1024^3 voxels has
  // rows of 514 bytes, two million of them.
  const uint64_t span = uint64_t(dims.y - 1) * volume_row + row;
  const bool sieve = !full_rows && dims.y > 1 && span <= kMaxSieveBytes && row * uint64_t(dims.y) * 4 >= span;
  std::vector<uint8_t> slice(sieve ? size_t(span) : 0);
  const int rows_per_read = full_rows || sieve ? dims.y : 1;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; j += rows_per_read) {
      const uint64_t voxel = (uint64_t(lo.z + k) * dims_.y + uint64_t(lo.y + j)) * dims_.x + uint64_t(lo.x);
      uint8_t* dst = out + (uint64_t(k) * dims.y + uint64_t(j)) * row;
      if (!sieve) {
        read_exactly(offset_ + voxel * size, dst, size_t(row * rows_per_read));
        continue;
      }
      read_exactly(offset_ + voxel * size, slice.data(), slice.size());
      for (int r = 0; r < dims.y; ++r) std::memcpy(dst + uint64_t(r) * row, slice.data() + uint64_t(r) * volume_row, row);
    }
  to_host_order(out, size_t(row * dims.y * dims.z), type_, big_endian_);
}

}  // namespace dtvr
