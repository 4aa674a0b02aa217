// An HDF5 dataset read with libhdf5 (host/io/hdf5_dataset.h), in the child process of
// host/io/isolated_read.h. Every check here is one libhdf5 cannot be trusted to make
// itself; what it gets wrong anyway ends the child, not dtvr.
#include "host/io/hdf5_dataset.h"

#include <hdf5.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <utility>
#include <vector>

#include "host/core/error.h"
#include "host/io/file_bytes.h"
#include "host/io/gzip.h"
#include "host/io/header_text.h"

namespace dtvr {
namespace {

// An HDF5 identifier, closed with its own close function (the lock must be held).
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// Where HDF5 found the error it reports: the innermost entry of its stack, on one line.
herr_t innermost(unsigned n, const H5E_error2_t* e, void* text) {
  if (n == 0 && e->desc) *static_cast<std::string*>(text) = e->desc;
  return 0;
}

std::string hdf5_message() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &text);
  H5Eclear2(H5E_DEFAULT);
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

// "path: what (HDF5's reason)".
[[noreturn]] void fail_hdf5(const std::string& path, const std::string& what) {
  const std::string why = hdf5_message();
  fail_file(path, why.empty() ? what : what + " (" + why + ")");
}

std::string dataset_text(const std::string& dataset) { return "dataset " + shown(dataset); }

Handle open_file(const std::string& path) {
  file_size_or_fail(path);
  if (H5Fis_hdf5(path.c_str()) <= 0) fail_file(path, "not an HDF5 file (no HDF5 signature)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) fail_hdf5(path, "cannot open as HDF5");
  return file;
}

// Up to kListed of the file's datasets, for the message that names a missing one.
constexpr size_t kListed = 8;
struct DatasetNames {
  std::vector<std::string> names;
  bool more = false;
};

herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t*, void* data) {
  auto& found = *static_cast<DatasetNames*>(data);
  const Handle object(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
  if (!object.ok() || H5Iget_type(object.get()) != H5I_DATASET) return 0;
  if (found.names.size() == kListed) {
    found.more = true;
    return 1;  // stops the walk
  }
  found.names.push_back("/" + std::string(name));
  return 0;
}

std::string dataset_list(hid_t file) {
  DatasetNames found;
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &found);
  H5Eclear2(H5E_DEFAULT);
  if (found.names.empty()) return "the file has no datasets";
  std::string list;
  for (const std::string& n : found.names) list += (list.empty() ? "" : ", ") + n;
  return "the file's datasets: " + list + (found.more ? ", ..." : "");
}

Handle open_dataset(const std::string& path, hid_t file, const std::string& dataset) {
  Handle ds(H5Dopen2(file, dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) {
    H5Eclear2(H5E_DEFAULT);
    fail_file(path, "no " + dataset_text(dataset) + " (" + dataset_list(file) + ")");
  }
  return ds;
}

std::string extent_text(const hsize_t* dims, int rank) {
  std::string text = "[";
  for (int i = 0; i < rank; ++i) text += (i ? "," : "") + std::to_string(dims[i]);
  return text + "]";
}

// C order [nz][ny][nx] -> (nx, ny, nz); every axis 1..INT_MAX and the count bounded.
glm::ivec3 read_dims(const std::string& path, hid_t ds, const std::string& what) {
  const Handle space(H5Dget_space(ds), H5Sclose);
  if (!space.ok()) fail_hdf5(path, what + ": unreadable dataspace");
  if (H5Sget_simple_extent_type(space.get()) != H5S_SIMPLE)
    fail_file(path, what + ": a scalar or empty dataspace (dtvr reads a 3D dataset)");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > H5S_MAX_RANK) fail_hdf5(path, what + ": unreadable dataspace");
  hsize_t dims[H5S_MAX_RANK] = {};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  if (rank != 3)
    fail_file(path, what + ": " + std::to_string(rank) + "D, dims " + extent_text(dims, rank) +
                        " (dtvr reads a 3D dataset)");
  for (int i = 0; i < 3; ++i)
    if (dims[i] > hsize_t(INT_MAX)) fail_file(path, what + ": dims " + extent_text(dims, 3) + " too large");
  const glm::ivec3 out{int(dims[2]), int(dims[1]), int(dims[0])};
  checked_voxel_count(out, path + ": " + what + ": (x, y, z) ");
  return out;
}

const char* class_name(H5T_class_t c) {
  switch (c) {
    case H5T_TIME: return "time";
    case H5T_STRING: return "string";
    case H5T_BITFIELD: return "bitfield";
    case H5T_OPAQUE: return "opaque";
    case H5T_COMPOUND: return "compound";
    case H5T_REFERENCE: return "reference";
    case H5T_ENUM: return "enum";
    case H5T_VLEN: return "variable-length";
    case H5T_ARRAY: return "array";
    default: return "unknown";
  }
}

// The type dtvr keeps (see hdf5_reader.h); throws for a class it refuses.
VoxelType kept_type(const std::string& path, hid_t type, const std::string& what) {
  const H5T_class_t c = H5Tget_class(type);
  const size_t size = H5Tget_size(type);
  if (c == H5T_FLOAT) return VoxelType::Float32;
  if (c != H5T_INTEGER)
    fail_file(path, what + ": type " + class_name(c) +
                        " is not supported (a dataset of integers or floats is)");
  const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
  if (size == 1 && !is_signed) return VoxelType::UInt8;
  if (size == 2) return is_signed ? VoxelType::Int16 : VoxelType::UInt16;
  return VoxelType::Float32;
}

// The type HDF5 converts the voxels into as it reads: dtvr's type in host byte order.
hid_t memory_type(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8: return H5T_NATIVE_UINT8;
    case VoxelType::Int16: return H5T_NATIVE_INT16;
    case VoxelType::UInt16: return H5T_NATIVE_UINT16;
    case VoxelType::Float32: break;
  }
  return H5T_NATIVE_FLOAT;
}

// element_size_um: 3 positive numbers, C order ([sz, sy, sx]).
glm::dvec3 read_spacing(const std::string& path, hid_t ds) {
  static const char* const kName = "element_size_um";
  if (H5Aexists(ds, kName) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return glm::dvec3(1.0);
  }
  const std::string what = std::string("attribute ") + kName;
  const Handle attr(H5Aopen(ds, kName, H5P_DEFAULT), H5Aclose);
  const Handle space(attr.ok() ? H5Aget_space(attr.get()) : -1, H5Sclose);
  const Handle type(attr.ok() ? H5Aget_type(attr.get()) : -1, H5Tclose);
  if (!type.ok()) fail_hdf5(path, what + ": unreadable");
  const H5T_class_t c = H5Tget_class(type.get());
  if ((c != H5T_INTEGER && c != H5T_FLOAT) || H5Sget_simple_extent_npoints(space.get()) != 3)
    fail_file(path, what + ": expected 3 numbers [sz, sy, sx]");
  double s[3] = {};
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, s) < 0) fail_hdf5(path, what + ": unreadable");
  for (double v : s)
    if (!std::isfinite(v) || v <= 0.0) fail_file(path, what + ": expected 3 positive numbers [sz, sy, sx]");
  return glm::dvec3(s[2], s[1], s[0]);
}

// How many voxel bytes one stored byte can hold at most: 1 without filters, 1032 a
// deflate (gzip.h); 0, no bound, for a filter whose ratio is unknown (szip, scale-offset,
// plugins): then only the memory check stands between a small file and a huge allocation.
uint64_t max_expansion(hid_t dcpl) {
  uint64_t ratio = 1;
  const int filters = H5Pget_nfilters(dcpl);
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, values[8] = {}, config = 0;
    size_t count = 8;
    const H5Z_filter_t f = H5Pget_filter2(dcpl, unsigned(i), &flags, &count, values, 0, nullptr, &config);
    if (f == H5Z_FILTER_DEFLATE)
      ratio *= kMaxDeflateRatio;
    else if (f != H5Z_FILTER_SHUFFLE && f != H5Z_FILTER_FLETCHER32)
      return 0;
  }
  return ratio;
}

// A contiguous dataset's bytes must lie inside the file. (HDF5 refuses, at open, a file
// shorter than the end its superblock records; this catches an address past the end.)
void check_contiguous_in_file(const std::string& path, hid_t file, hid_t ds, uint64_t bytes,
                              const std::string& what) {
  const haddr_t offset = H5Dget_offset(ds);
  H5Eclear2(H5E_DEFAULT);
  if (offset == HADDR_UNDEF) return;  // never written: check_storage says so
  hsize_t userblock = 0;
  const Handle fcpl(H5Fget_create_plist(file), H5Pclose);
  if (fcpl.ok()) H5Pget_userblock(fcpl.get(), &userblock);
  const uint64_t size = file_size_or_fail(path), start = uint64_t(offset) + userblock;
  const uint64_t found = start > size ? 0 : size - start;
  if (found < bytes) fail_file(path, what + ": " + byte_count_mismatch(bytes, found, "voxel data"));
}

// A chunk no larger than the dataset may grow to. HDF5 refuses other chunks when it
// writes, but reads them from a corrupt file past the end of its own buffers (found by
// fuzzing Debian's 1.10.8; tests/hdf5_test.cpp has the case).
void check_chunk_dims(const std::string& path, hid_t ds, hid_t dcpl, const std::string& what) {
  hsize_t chunk[3] = {}, dims[3] = {}, most[3] = {};
  const Handle space(H5Dget_space(ds), H5Sclose);
  if (H5Pget_chunk(dcpl, 3, chunk) != 3 || H5Sget_simple_extent_dims(space.get(), dims, most) != 3)
    fail_hdf5(path, what + ": inconsistent chunk layout");
  for (int i = 0; i < 3; ++i)
    if (chunk[i] < 1 || (most[i] != H5S_UNLIMITED && chunk[i] > std::max(dims[i], most[i])))
      fail_file(path, what + ": chunk " + extent_text(chunk, 3) + " larger than the dataset " +
                          extent_text(dims, 3) + " (corrupt file?)");
}

// dims x stored type against what the file stores, before anything is allocated: every
// byte of an unfiltered dataset, and for gzip at least 1/1032 of them.
void check_storage(const std::string& path, hid_t file, hid_t ds, uint64_t bytes, const std::string& what) {
  const Handle dcpl(H5Dget_create_plist(ds), H5Pclose);
  if (!dcpl.ok()) fail_hdf5(path, what + ": unreadable storage properties");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_VIRTUAL) fail_file(path, what + ": a virtual dataset (not supported; copy it out with h5copy)");
  if (layout == H5D_CONTIGUOUS) check_contiguous_in_file(path, file, ds, bytes, what);
  if (layout == H5D_CHUNKED) check_chunk_dims(path, ds, dcpl.get(), what);
  const uint64_t stored = H5Dget_storage_size(ds), ratio = max_expansion(dcpl.get());
  if (stored == 0) fail_file(path, what + ": no voxels stored (the dataset was never written)");
  if (ratio != 0 && bytes / ratio > stored)
    fail_file(path, what + ": " + std::to_string(stored) + " bytes stored, too few for its " + std::to_string(bytes) +
                        " bytes of voxels (unwritten chunks?)");
}

// What the dataset holds, in dtvr's terms: dims, type and spacing, no voxels yet.
Volume read_header(const std::string& path, hid_t file, hid_t ds, const std::string& dataset) {
  const std::string what = dataset_text(dataset);
  Volume v;
  v.dims = read_dims(path, ds, what);
  const Handle type(H5Dget_type(ds), H5Tclose);
  if (!type.ok()) fail_hdf5(path, what + ": unreadable type");
  v.type = kept_type(path, type.get(), what);
  v.spacing = read_spacing(path, ds);
  check_storage(path, file, ds, uint64_t(v.voxel_count()) * H5Tget_size(type.get()), what);
  return v;
}

// Reads the box [lo, lo + dims) (dtvr's x, y, z) into `out`, converted to `type`.
void read_hyperslab(const std::string& path, hid_t ds, VoxelType type, const glm::ivec3& lo,
                    const glm::ivec3& dims, uint8_t* out) {
  const hsize_t start[3] = {hsize_t(lo.z), hsize_t(lo.y), hsize_t(lo.x)};
  const hsize_t count[3] = {hsize_t(dims.z), hsize_t(dims.y), hsize_t(dims.x)};
  const Handle file_space(H5Dget_space(ds), H5Sclose);
  const Handle memory_space(H5Screate_simple(3, count, nullptr), H5Sclose);
  if (!file_space.ok() || !memory_space.ok() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
      H5Dread(ds, memory_type(type), memory_space.get(), file_space.get(), H5P_DEFAULT, out) < 0)
    fail_hdf5(path, "reading the voxels failed");
}

}  // namespace

struct Hdf5Dataset::Handles {
  Handle file, dataset, dcpl;
};

Hdf5Dataset::Hdf5Dataset(const std::string& path, const std::string& dataset)
    : path_(path), dataset_(dataset), handles_(std::make_unique<Handles>()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become dtvr::Errors, not HDF5's stack on stderr
  handles_->file = open_file(path);
  handles_->dataset = open_dataset(path, handles_->file.get(), dataset);
  handles_->dcpl = Handle(H5Dget_create_plist(handles_->dataset.get()), H5Pclose);
}

Hdf5Dataset::~Hdf5Dataset() = default;

Volume Hdf5Dataset::header() const {
  return read_header(path_, handles_->file.get(), handles_->dataset.get(), dataset_);
}

namespace {
// The chunk dims, C order, or false when the dataset is not chunked in 3D.
bool chunk_dims(hid_t dcpl, hsize_t (&chunk)[3]) {
  return dcpl >= 0 && H5Pget_layout(dcpl) == H5D_CHUNKED && H5Pget_chunk(dcpl, 3, chunk) == 3;
}
}  // namespace

int Hdf5Dataset::chunk_depth() const {
  hsize_t chunk[3] = {};
  if (!chunk_dims(handles_->dcpl.get(), chunk)) return 1;
  return int(std::clamp<hsize_t>(chunk[0], 1, INT_MAX));
}

uint64_t Hdf5Dataset::chunk_voxels() const {
  hsize_t chunk[3] = {};
  if (!chunk_dims(handles_->dcpl.get(), chunk)) return 0;
  // An unlimited axis leaves a chunk dim unbounded by the dataset's: a chunk over 2^30
  // voxels (8 GiB of 8-byte values) gets no more room than that.
  const double voxels = double(chunk[0]) * double(chunk[1]) * double(chunk[2]);
  return voxels < 0x1p30 ? uint64_t(voxels) : uint64_t(1) << 30;
}

void Hdf5Dataset::read(const glm::ivec3& lo, const glm::ivec3& dims, VoxelType type, uint8_t* out) const {
  read_hyperslab(path_, handles_->dataset.get(), type, lo, dims, out);
}

}  // namespace dtvr
