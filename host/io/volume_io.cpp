// Loading a volume as the scene describes it (SPEC §1, §4): a .raw file (dims and type
// from the scene), a NRRD file (.nrrd with attached header, .nhdr with a detached one;
// raw or gzip encoding), a NIfTI file (.nii, .nii.gz: host/io/nifti_reader.h), a folder
// of DICOM slices (host/io/dicom_series.h), a dataset of an HDF5 file (.h5, .hdf5:
// host/io/hdf5_reader.h) or a procedural volume. Whatever the source, the voxels end up in
// host byte order, the scene's dims/type are checked against the file's, and the scene's
// spacing and range override the file's.
//
// Every failure is a one-line dtvr::Error naming the file; sizes are checked before
// anything is read or allocated, so malformed files cannot crash us. The NRRD header is
// host/io/nrrd_header.h, gzip decoding host/io/gzip.h.
#include "host/io/volume_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <optional>
#include <sstream>

#include "host/core/error.h"
#include "host/io/data_root.h"
#include "host/io/dicom_series.h"
#include "host/io/file_bytes.h"
#include "host/io/gzip.h"
#include "host/io/gzip_file_source.h"
#include "host/io/hdf5_reader.h"
#include "host/io/header_text.h"
#include "host/io/nifti_reader.h"
#include "host/io/nrrd_header.h"
#include "host/io/procedural.h"
#include "host/io/raw_file_source.h"

namespace dtvr {
namespace {

namespace fs = std::filesystem;

std::string vec_text(const glm::dvec3& v) {
  std::ostringstream s;
  s << "[" << v.x << "," << v.y << "," << v.z << "]";
  return s.str();
}

// Where a volume's voxel bytes are, and how they are stored.
struct DataLocation {
  std::string path;
  uint64_t offset = 0;  // first byte after an attached header and any skipped lines
  Encoding encoding = Encoding::Raw;
  long long byte_skip = 0;  // NRRD "byte skip"; -1: the data are the last bytes (raw only)
};

// Where the voxels of raw encoding start. The byte count must match exactly: a mismatch
// means wrong dims or type, which would otherwise render as noise.
uint64_t raw_voxel_start(const DataLocation& loc, uint64_t size, uint64_t expected) {
  uint64_t start = loc.offset + uint64_t(std::max(loc.byte_skip, 0LL));
  if (loc.byte_skip == -1) {
    if (size - loc.offset < expected)
      fail_file(loc.path, byte_count_mismatch(expected, size - loc.offset, "voxel data"));
    start = size - expected;
  }
  const uint64_t found = start > size ? 0 : size - start;
  if (found != expected) fail_file(loc.path, byte_count_mismatch(expected, found, "voxel data"));
  return start;
}

// The voxel bytes, still in the file's byte order.
std::vector<uint8_t> read_voxel_bytes(const DataLocation& loc, uint64_t expected) {
  const uint64_t size = file_size_or_fail(loc.path);
  if (loc.offset > size) fail_file(loc.path, "ends before its voxel data");
  if (loc.encoding == Encoding::Gzip) {
    if (loc.byte_skip < 0) fail_file(loc.path, "byte skip: -1 is only allowed with raw encoding");
    const uint64_t skip = uint64_t(loc.byte_skip);
    std::vector<uint8_t> data =
        inflate_exactly(loc.path, read_bytes(loc.path, loc.offset, size - loc.offset), skip + expected);
    data.erase(data.begin(), data.begin() + std::ptrdiff_t(skip));
    return data;
  }
  return read_bytes(loc.path, raw_voxel_start(loc, size, expected), expected);
}

// The volume's voxels: read whole, or (raw encoding, on demand) left in the file behind a
// RawFileSource after the same size checks.
void attach_voxels(Volume& v, const DataLocation& loc, bool big_endian, VoxelResidency residency) {
  const uint64_t expected = uint64_t(v.voxel_count()) * voxel_type_size(v.type);
  if (residency == VoxelResidency::OnDemand && loc.encoding == Encoding::Raw) {
    const uint64_t size = file_size_or_fail(loc.path);
    if (loc.offset > size) fail_file(loc.path, "ends before its voxel data");
    v.source = std::make_shared<RawFileSource>(loc.path, raw_voxel_start(loc, size, expected), v.dims, v.type,
                                               big_endian);
    return;
  }
  if (residency == VoxelResidency::OnDemand && loc.encoding == Encoding::Gzip) {
    if (loc.byte_skip < 0) fail_file(loc.path, "byte skip: -1 is only allowed with raw encoding");
    v.source = std::make_shared<GzipFileSource>(loc.path, loc.offset, uint64_t(loc.byte_skip), v.dims, v.type,
                                                big_endian);
    return;
  }
  v.bytes = read_voxel_bytes(loc, expected);
  to_host_order(v.bytes, v.type, big_endian);
}

// Skips `lines` newline-terminated lines from loc.offset (NRRD "line skip").
void skip_lines(DataLocation& loc, long long lines) {
  if (lines <= 0) return;
  std::ifstream in(loc.path, std::ios::binary);
  if (!in) fail_file(loc.path, "cannot open for reading");
  in.seekg(std::streamoff(loc.offset));
  for (long long i = 0; i < lines; ++i) {
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    if (!in) fail_file(loc.path, "line skip: the file has fewer than " + std::to_string(lines) + " lines");
  }
  loc.offset = uint64_t(in.tellg());
}

// Loads a .nrrd (attached header unless it names a data file) or a .nhdr (detached).
Volume load_nrrd(const std::string& path, bool detached, VoxelResidency residency) {
  const NrrdHeader h = read_nrrd_header(path);
  const auto missing = [&](const char* field) { fail_file(path, std::string("missing required field '") + field + "'"); };
  if (!h.type) missing("type");
  if (!h.dimension) missing("dimension");
  if (*h.dimension != 3)
    fail_file(path, "dimension: " + std::to_string(*h.dimension) + " is not supported (a volume has 3 axes)");
  if (h.sizes.empty()) missing("sizes");
  if (h.sizes.size() != 3)
    fail_file(path, "sizes: expected 3 sizes for dimension 3, got " + std::to_string(h.sizes.size()));
  if (!h.encoding) missing("encoding");
  if (voxel_type_size(*h.type) > 1 && !h.big_endian)
    fail_file(path, "missing field 'endian' (required for a multi-byte type)");
  if (h.spacings && h.direction_lengths)
    fail_file(path, "both 'spacings' and 'space directions' are given (NRRD allows only one)");

  Volume v;
  v.type = *h.type;
  v.dims = glm::ivec3(int(h.sizes[0]), int(h.sizes[1]), int(h.sizes[2]));
  v.spacing = h.spacings ? *h.spacings : h.direction_lengths ? *h.direction_lengths : glm::dvec3(1.0);
  checked_voxel_count(v.dims, path + ": sizes: ");

  DataLocation loc;
  loc.encoding = *h.encoding;
  loc.byte_skip = h.byte_skip;
  if (!h.data_file.empty()) {
    fs::path data(h.data_file);
    if (data.is_relative()) data = fs::path(path).parent_path() / data;
    loc.path = data.string();
  } else if (detached) {
    fail_file(path, "missing field 'data file' (required in a detached .nhdr header)");
  } else if (!h.ended) {
    fail_file(path, "the header has no blank line before the voxel data (truncated?)");
  } else {
    loc.path = path;
    loc.offset = h.data_offset;
  }
  skip_lines(loc, h.line_skip);
  attach_voxels(v, loc, h.big_endian.value_or(false), residency);
  return v;
}

// A .raw file is bare voxels: the scene supplies dims, type and byte order.
Volume load_raw(const VolumeDesc& desc, VoxelResidency residency) {
  const std::string& path = desc.file;
  if (!desc.dims) throw Error("volume.dims: required for a .raw file (" + path + ")");
  if (!desc.type) throw Error("volume.type: required for a .raw file (" + path + ")");
  Volume v;
  v.dims = *desc.dims;
  v.type = *desc.type;
  checked_voxel_count(v.dims, "volume.dims: " + path + ": ");
  DataLocation loc;
  loc.path = path;
  attach_voxels(v, loc, desc.big_endian, residency);
  return v;
}

// ".nii" or ".nii.gz", in any case.
bool is_nifti(const std::string& file) {
  const std::string name = lower(fs::path(file).filename().string());
  const auto ends_with = [&](const std::string& tail) {
    return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0;
  };
  return ends_with(".nii") || ends_with(".nii.gz");
}

// A missing file under the data root most likely means the sample volumes were never
// fetched: say how to get them rather than only "no such file".
void check_data_root_file(const std::string& file) {
  const std::string root = data_root() + "/";
  if (file.compare(0, root.size(), root) != 0 || fs::exists(file)) return;
  fail_file(file, "no such file (" +
                      (data_root_from_environment() ? "DTVR_DATA is " + data_root()
                                                    : "DTVR_DATA is unset, so the data root is " + data_root()) +
                      "; fetch the sample volumes with cmake/fetch_data.sh DIR, then set DTVR_DATA=DIR)");
}

Volume load_source(const VolumeDesc& desc, VoxelResidency residency) {
  if (!desc.procedural.empty()) {
    if (!desc.dims) throw Error("volume.dims: required for a procedural volume");
    return make_procedural(desc.procedural, *desc.dims);
  }
  if (desc.file.empty()) throw Error("volume: needs a file or a procedural name");
  check_data_root_file(desc.file);
  if (fs::is_directory(desc.file)) return load_dicom_series(desc.file);
  const std::string ext = lower(fs::path(desc.file).extension().string());
  if (ext == ".raw") return load_raw(desc, residency);
  if (ext == ".nrrd") return load_nrrd(desc.file, false, residency);
  if (ext == ".nhdr") return load_nrrd(desc.file, true, residency);
  if (is_nifti(desc.file)) return load_nifti(desc.file, residency == VoxelResidency::OnDemand);
  if (is_hdf5_file(desc.file)) {
    if (desc.dataset.empty())
      throw Error("volume.dataset: required for an HDF5 file, e.g. \"/density\" (" + desc.file + ")");
    return residency == VoxelResidency::OnDemand ? open_hdf5(desc.file, desc.dataset) : load_hdf5(desc.file, desc.dataset);
  }
  fail_file(desc.file, "unknown volume format " + shown(ext) +
                           " (expected .raw, .nrrd, .nhdr, .nii, .nii.gz, .h5, .hdf5 or a DICOM series folder)");
}

// The scene may restate dims and type; if it does they must agree with the source, since
// a disagreement means the scene was written for another file.
void check_against_scene(const Volume& v, const VolumeDesc& desc, const std::string& source) {
  if (desc.dims && *desc.dims != v.dims)
    throw Error("volume.dims: " + dims_text(*desc.dims) + " disagrees with the file's " +
                dims_text(v.dims) + " (" + source + ")");
  if (desc.type && *desc.type != v.type)
    throw Error(std::string("volume.type: ") + voxel_type_name(*desc.type) +
                " disagrees with the file's " + voxel_type_name(v.type) + " (" + source + ")");
}

// SPEC §1's default range of a volume left in its file: this part's slabs.
void scan_data_range(Volume& v, const VolumeLoading& loading) {
  if (loading.parts < 1 || loading.part < 0 || loading.part >= loading.parts)
    throw Error("internal: bad volume loading parts");
  const int z0 = int(int64_t(loading.part) * v.dims.z / loading.parts);
  const int z1 = int(int64_t(loading.part + 1) * v.dims.z / loading.parts);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for_each_slab(v, z0, z1, [&](const VoxelBox& slab) { slab.widen_range(lo, hi); });
  v.range_lo = lo;
  v.range_hi = hi;
  if (loading.range_is_partial) *loading.range_is_partial = loading.parts > 1;
  if (loading.parts == 1) combine_data_range(v, {glm::dvec2(lo, hi)});
}

void apply_overrides(Volume& v, const VolumeDesc& desc, const std::string& source, const VolumeLoading& loading) {
  if (desc.spacing) v.spacing = *desc.spacing;
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(v.spacing[a]) || v.spacing[a] <= 0.0)
      throw Error((desc.spacing ? "volume.spacing: " : source + ": spacing ") + vec_text(v.spacing) +
                  " must be positive and finite" + (desc.spacing ? " (" + source + ")" : ""));
  if (desc.range) {
    if (!std::isfinite(desc.range->x) || !std::isfinite(desc.range->y))
      throw Error("volume.range: must be finite (" + source + ")");
    v.range_lo = desc.range->x;
    v.range_hi = desc.range->y;
  } else if (v.type == VoxelType::UInt8) {
    v.range_lo = 0.0;  // SPEC §1: 8-bit data map their full range
    v.range_hi = 255.0;
  } else if (v.resident()) {
    v.min_max(v.range_lo, v.range_hi);
  } else {
    scan_data_range(v, loading);
  }
}

}  // namespace

void combine_data_range(Volume& v, const std::vector<glm::dvec2>& parts) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const glm::dvec2& p : parts) {
    lo = std::min(lo, p.x);
    hi = std::max(hi, p.y);
  }
  if (lo > hi) lo = hi = 0.0;  // no finite value at all, as Volume::min_max
  v.range_lo = lo;
  v.range_hi = hi;
}

Volume load_volume(const VolumeDesc& desc, const VolumeLoading& loading) {
  const std::string source = desc.procedural.empty() ? desc.file : "procedural " + desc.procedural;
  try {
    if (loading.range_is_partial) *loading.range_is_partial = false;
    Volume v = load_source(desc, loading.residency);
    check_against_scene(v, desc, source);
    apply_overrides(v, desc, source, loading);
    return v;
  } catch (const std::bad_alloc&) {
    throw Error(source + ": not enough memory to load the volume");
  } catch (const std::length_error&) {
    throw Error(source + ": not enough memory to load the volume");
  }
}

}  // namespace dtvr
