// The HDF5 reader (host/io/hdf5_reader.h). libhdf5 never runs in this process: each
// open and each read is a child process (host/io/isolated_read.h) that opens the file
// with host/io/hdf5_dataset.h, sends the header, streams the voxels slab by slab (a
// whole volume, down the pipe) or writes them into a mapping shared with this process
// (a box, whose size is known before the fork) and exits. This process checks the
// header again before it sizes anything, and a child that
// crashes, hangs or fails is one error line naming the file and the dataset.
#include "host/io/hdf5_reader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "host/core/error.h"
#include "host/io/file_bytes.h"
#include "host/io/hdf5_dataset.h"
#include "host/io/header_text.h"
#include "host/io/isolated_read.h"

namespace dtvr {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLibrary = "libhdf5";

std::string context_of(const std::string& path, const std::string& dataset) {
  return path + ": dataset " + shown(dataset);
}

// The header as the child sends it: fixed size, plain numbers.
struct WireHeader {
  int32_t dims[3];
  int32_t type;
  double spacing[3];
};

std::string encode_header(const Volume& v) {
  const WireHeader h{{v.dims.x, v.dims.y, v.dims.z}, int32_t(v.type), {v.spacing.x, v.spacing.y, v.spacing.z}};
  return std::string(reinterpret_cast<const char*>(&h), sizeof h);
}

// The child's header, checked as if it came from the file itself: the child's memory
// may be what libhdf5 damaged.
Volume decode_header(const std::string& context, const std::string& bytes) {
  WireHeader h{};
  if (bytes.size() != sizeof h) throw Error(context + ": " + kLibrary + "'s reader sent a corrupt header");
  std::memcpy(&h, bytes.data(), sizeof h);
  Volume v;
  v.dims = glm::ivec3(h.dims[0], h.dims[1], h.dims[2]);
  checked_voxel_count(v.dims, context + ": (x, y, z) ");
  const bool type_ok = h.type >= int32_t(VoxelType::UInt8) && h.type <= int32_t(VoxelType::Float32);
  v.spacing = glm::dvec3(h.spacing[0], h.spacing[1], h.spacing[2]);
  const bool spacing_ok = std::isfinite(v.spacing.x + v.spacing.y + v.spacing.z) &&
                          glm::all(glm::greaterThan(v.spacing, glm::dvec3(0.0)));
  if (!type_ok || !spacing_ok) throw Error(context + ": " + kLibrary + "'s reader sent a corrupt header");
  v.type = VoxelType(h.type);
  return v;
}

constexpr size_t kSlabBytes = size_t(16) << 20;

// The z slices [z, end) of the next slab of a box that ends at z1: about kSlabBytes, and
// for a chunked dataset ending on a chunk boundary, so each chunk is decompressed once.
int slab_end(int z, int z1, size_t slice_bytes, int depth) {
  const size_t want = std::max<size_t>(1, kSlabBytes / std::max<size_t>(slice_bytes, 1));
  const long long slices = std::max<long long>(depth, (long long)(want / size_t(depth)) * depth);
  return int(std::min<long long>(z1, (z + slices) / depth * depth));
}

// In the child: the box, slab by slab, down the pipe, or into the shared mapping when
// the parent made one of the box's size. Each slab is progress the parent's timeout sees.
// The child's memory limit grows to what a slab needs: the slab twice (libhdf5's type
// conversion may buffer it) and a chunk of up to 8-byte voxels, decompressed and not.
void stream_box(const Hdf5Dataset& d, VoxelType type, const glm::ivec3& lo, const glm::ivec3& dims,
                ChildChannel& channel) {
  const size_t slice_bytes = size_t(dims.x) * size_t(dims.y) * voxel_type_size(type);
  const bool shared = channel.shared_size() == slice_bytes * size_t(dims.z);
  const int depth = d.chunk_depth(), z1 = lo.z + dims.z;
  std::vector<uint8_t> slab;
  for (int z = lo.z; z < z1;) {
    const int end = slab_end(z, z1, slice_bytes, depth);
    if (!shared) slab.resize(slice_bytes * size_t(end - z));
    channel.allow_memory(uint64_t(slab.size()) * 2 + d.chunk_voxels() * 16 + (uint64_t(1) << 30));
    uint8_t* out = shared ? channel.shared() + slice_bytes * size_t(z - lo.z) : slab.data();
    d.read({lo.x, lo.y, z}, {dims.x, dims.y, end - z}, type, out);
    if (shared)
      channel.send_progress();
    else
      channel.send_voxels(slab.data(), slab.size());
    z = end;
  }
}

// In the child: the file reopened for one box, which must still be the dataset opened.
void stream_checked_box(const std::string& path, const std::string& dataset, const Volume& opened,
                        const glm::ivec3& lo, const glm::ivec3& dims, ChildChannel& channel) {
  const Hdf5Dataset d(path, dataset);
  const Volume now = d.header();
  if (now.dims != opened.dims || now.type != opened.type)
    fail_file(path, "the file changed since it was opened (dataset " + shown(dataset) + " is now " +
                        dims_text(now.dims) + " " + voxel_type_name(now.type) + ")");
  stream_box(d, opened.type, lo, dims, channel);
}

class Hdf5VoxelSource final : public VoxelSource {
 public:
  Hdf5VoxelSource(std::string path, std::string dataset, const Volume& header)
      : path_(std::move(path)), dataset_(std::move(dataset)), header_(header), size_at_open_(file_size_or_fail(path_)) {}
  std::string name() const override { return path_; }
  void read_box(const glm::ivec3& lo, const glm::ivec3& dims, uint8_t* out) const override {
    if (glm::any(glm::lessThan(lo, glm::ivec3(0))) || glm::any(glm::lessThan(dims, glm::ivec3(1))) ||
        glm::any(glm::greaterThan(lo + dims, header_.dims)))
      fail_file(path_, "box " + dims_text(lo) + " + " + dims_text(dims) + " lies outside the volume " +
                           dims_text(header_.dims));
    // HDF5 reads past the end of a file as zeros, so a file cut short since it was opened
    // would give a box of zeros rather than an error.
    std::error_code ec;
    if (fs::file_size(path_, ec) < size_at_open_ || ec)
      fail_file(path_, "the file changed since it was opened (truncated?)");
    const size_t bytes = size_t(dims.x) * size_t(dims.y) * size_t(dims.z) * voxel_type_size(header_.type);
    IsolatedRead child(
        context_of(path_, dataset_), kLibrary,
        [&](ChildChannel& channel) { stream_checked_box(path_, dataset_, header_, lo, dims, channel); }, bytes);
    child.finish();
    std::memcpy(out, child.shared(), bytes);
  }

 private:
  std::string path_, dataset_;
  Volume header_;  // dims and type only
  uint64_t size_at_open_;
};

}  // namespace

bool is_hdf5_file(const std::string& path) {
  const std::string ext = lower(fs::path(path).extension().string());
  return ext == ".h5" || ext == ".hdf5";
}

Volume load_hdf5(const std::string& path, const std::string& dataset) {
  const std::string context = context_of(path, dataset);
  IsolatedRead child(context, kLibrary, [&](ChildChannel& channel) {
    const Hdf5Dataset d(path, dataset);
    const Volume header = d.header();
    channel.send_message(encode_header(header));
    stream_box(d, header.type, glm::ivec3(0), header.dims, channel);
  });
  Volume v = decode_header(context, child.message());
  check_fits_memory(path, uint64_t(v.voxel_count()) * voxel_type_size(v.type));
  v.bytes.resize(v.voxel_count() * voxel_type_size(v.type));
  child.voxels(v.bytes.data(), v.bytes.size());
  child.finish();
  return v;
}

Volume open_hdf5(const std::string& path, const std::string& dataset) {
  const std::string context = context_of(path, dataset);
  IsolatedRead child(context, kLibrary, [&](ChildChannel& channel) {
    channel.send_message(encode_header(Hdf5Dataset(path, dataset).header()));
  });
  Volume v = decode_header(context, child.message());
  child.finish();
  v.source = std::make_shared<Hdf5VoxelSource>(path, dataset, v);
  return v;
}

}  // namespace dtvr
