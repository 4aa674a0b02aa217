// The NIfTI reader (host/io/nifti_reader.h). The library parses the header (both
// versions, byte swapping, gzip through its znz layer) and reads the voxels; dtvr checks
// what the library accepts but dtvr cannot render, and converts types it does not keep.
#include "host/io/nifti_reader.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>

#include <nifti2_io.h>
#include <zlib.h>

#include "host/core/error.h"
#include "host/io/file_bytes.h"
#include "host/io/gzip.h"
#include "host/io/gzip_file_source.h"
#include "host/io/raw_file_source.h"

namespace dtvr {
namespace {

struct NiftiFree {
  void operator()(nifti_image* nim) const { nifti_image_free(nim); }
};
using NiftiImage = std::unique_ptr<nifti_image, NiftiFree>;

// A header field of `bytes` bytes at `offset`, byte-swapped when the file's order differs.
int64_t header_int(const uint8_t* h, size_t offset, size_t bytes, bool swap) {
  uint8_t b[8] = {};
  std::memcpy(b, h + offset, bytes);
  if (swap) std::reverse(b, b + bytes);
  if (bytes == 2) return int16_t(b[0] | b[1] << 8);
  if (bytes == 4) return int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24);
  int64_t v;
  std::memcpy(&v, b, 8);
  return v;
}

// The checks the library makes before it parses a header (nifti_hdr1_looks_good and its
// NIfTI-2 twin: the header size, dim[0] in 1..7, positive sizes, a datatype of whole bytes), made
// here first because the library prints its own "** ERROR" lines on stderr when they
// fail, whatever its debug level, and SPEC §5 allows one line. gzread reads a .nii.gz and
// a plain .nii alike.
void precheck_header(const std::string& path) {
  uint8_t h[540] = {};
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) fail_file(path, "cannot open for reading");
  const int got = gzread(f, h, sizeof h);
  gzclose(f);
  const auto bad = [&](const std::string& why) { fail_file(path, "not a NIfTI-1 or NIfTI-2 file (" + why + ")"); };
  if (got < 348) bad("shorter than a header");
  const int64_t size = header_int(h, 0, 4, false), swapped = header_int(h, 0, 4, true);
  const bool swap = size != 348 && size != 540;
  const int64_t header_size = swap ? swapped : size;
  if (header_size != 348 && !(header_size == 540 && got >= 540)) bad("header size " + std::to_string(size));
  const bool two = header_size == 540;
  const size_t dim_at = two ? 16 : 40, dim_bytes = two ? 8 : 2;
  const int64_t axes = header_int(h, dim_at, dim_bytes, swap);
  if (axes < 1 || axes > 7) bad("dim[0] " + std::to_string(axes) + " is not 1 to 7");
  for (int64_t a = 1; a <= axes; ++a)
    if (header_int(h, dim_at + size_t(a) * dim_bytes, dim_bytes, swap) <= 0) bad("dim[" + std::to_string(a) + "] <= 0");
  const int datatype = int(header_int(h, two ? 12 : 70, 2, swap));
  int bytes_per_voxel = 0, swap_size = 0;
  nifti_datatype_sizes(datatype, &bytes_per_voxel, &swap_size);  // 0 bytes: DT_BINARY and unknowns
  if (!nifti_datatype_is_valid(datatype, 1) || bytes_per_voxel == 0) bad("datatype " + std::to_string(datatype));
}

// The header's version from its magic: 1 or 2. The library would take a header without
// the magic for ANALYZE 7.5, whose orientation and scaling fields mean other things.
int nifti_version(const std::string& path) {
  int version = -1;
  void* raw = nifti_read_header(path.c_str(), &version, 1);
  if (!raw) fail_file(path, "not a NIfTI-1 or NIfTI-2 file (unreadable header)");
  std::free(raw);
  if (version != 1 && version != 2)
    fail_file(path, "bad magic: not a NIfTI-1 or NIfTI-2 file (ANALYZE 7.5 headers are not read)");
  return version;
}

// The header alone (read_data 0: the library allocates nothing for the voxels yet).
NiftiImage open_nifti(const std::string& path) {
  file_size_or_fail(path);
  nifti_set_debug_level(0);  // the library would print its own diagnostics on stderr
  precheck_header(path);
  nifti_version(path);
  NiftiImage nim(nifti_image_read(path.c_str(), 0));
  if (!nim) fail_file(path, "not a NIfTI-1 or NIfTI-2 file (unreadable header)");
  return nim;
}

// The type dtvr keeps the voxels in (see load_nifti); throws for a datatype it refuses.
VoxelType kept_type(int datatype, bool scaled, const std::string& path) {
  switch (datatype) {
    case DT_UINT8: return scaled ? VoxelType::Float32 : VoxelType::UInt8;
    case DT_INT16: return scaled ? VoxelType::Float32 : VoxelType::Int16;
    case DT_UINT16: return scaled ? VoxelType::Float32 : VoxelType::UInt16;
    case DT_FLOAT32: case DT_INT8: case DT_INT32: case DT_UINT32:
    case DT_INT64: case DT_UINT64: case DT_FLOAT64:
      return VoxelType::Float32;
    default:
      fail_file(path, std::string("datatype ") + nifti_datatype_string(datatype) +
                          " is not supported (a scalar volume of integers or floats is; "
                          "complex, RGB and 128-bit types are not)");
  }
}

// Only a time series of one volume (or a 5th+ axis of length 1) is a 3D volume.
void check_three_axes(const nifti_image& nim, const std::string& path) {
  for (int d = 4; d <= nim.ndim && d < 8; ++d)
    if (nim.dim[d] > 1)
      fail_file(path, "a " + std::to_string(nim.ndim) + "D image (axis " + std::to_string(d) + " has " +
                          std::to_string(nim.dim[d]) + " entries): dtvr renders one 3D volume; "
                          "extract one first (e.g. fslroi)");
}

// A grid axis in world space must lie along one world axis (either sign), each world
// axis taken once; anything else needs resampling, which dtvr leaves to other tools.
void check_axis_aligned(const nifti_image& nim, const std::string& path) {
  const bool sform = nim.sform_code > 0;
  if (!sform && nim.qform_code <= 0) return;  // no orientation: pixdim alone
  const nifti_dmat44& m = sform ? nim.sto_xyz : nim.qto_xyz;
  bool taken[3] = {false, false, false};
  for (int axis = 0; axis < 3; ++axis) {
    int along = 0;
    for (int r = 1; r < 3; ++r)
      if (std::fabs(m.m[r][axis]) > std::fabs(m.m[along][axis])) along = r;
    const double length = std::fabs(m.m[along][axis]);
    bool off_axis = !(length > 0) || taken[along];
    for (int r = 0; r < 3; ++r)
      if (r != along && std::fabs(m.m[r][axis]) > 1e-4 * length) off_axis = true;
    taken[along] = true;
    if (!off_axis) continue;
    std::ostringstream column;
    column << "(" << m.m[0][axis] << "," << m.m[1][axis] << "," << m.m[2][axis] << ")";
    fail_file(path, std::string(sform ? "sform" : "qform") + " rotates or shears the voxel grid (axis " +
                        "ijk"[axis] + " points along " + column.str() +
                        "): dtvr reads axis-aligned grids only; resample the volume first");
  }
}

glm::ivec3 checked_dims(const nifti_image& nim, const std::string& path) {
  const int64_t n[3] = {nim.nx, nim.ny, nim.nz};
  for (int64_t d : n)
    if (d > INT_MAX) fail_file(path, "dims: " + std::to_string(d) + " is too large for an axis");
  const glm::ivec3 dims{int(n[0]), int(n[1]), int(n[2])};
  checked_voxel_count(dims, path + ": ");
  return dims;
}

// scl_slope 0 means "no scaling" (NIfTI-1 standard); a non-finite one is corrupt.
void read_scaling(const nifti_image& nim, NiftiHeader& h, const std::string& path) {
  if (!std::isfinite(nim.scl_slope) || !std::isfinite(nim.scl_inter))
    fail_file(path, "scl_slope and scl_inter must be finite");
  if (nim.scl_slope == 0) return;
  h.slope = nim.scl_slope;
  h.inter = nim.scl_inter;
}

// An uncompressed file must hold every voxel the header promises; a gzip one can only be
// bounded here (its truncation shows on load), so that a small file cannot have the
// library allocate the header's dims.
void check_data_size(const NiftiHeader& h, const std::string& path) {
  const uint64_t size = file_size_or_fail(path);
  if (h.gzip) {
    if (h.data_bytes / kMaxDeflateRatio > size)
      fail_file(path, "the header promises " + std::to_string(h.data_bytes) + " bytes of voxel data, more than " +
                          std::to_string(size) + " gzip bytes can hold (truncated or corrupt?)");
    return;
  }
  const uint64_t found = size > h.data_offset ? size - h.data_offset : 0;
  if (found < h.data_bytes) fail_file(path, byte_count_mismatch(h.data_bytes, found, "voxel data"));
}

NiftiHeader checked_header(const nifti_image& nim, const std::string& path) {
  check_three_axes(nim, path);
  check_axis_aligned(nim, path);
  NiftiHeader h;
  h.version = nifti_version(path);
  h.dims = checked_dims(nim, path);
  h.datatype = nim.datatype;
  h.datatype_name = nifti_datatype_string(nim.datatype);
  h.spacing = glm::dvec3(std::fabs(nim.dx), std::fabs(nim.dy), std::fabs(nim.dz));
  read_scaling(nim, h, path);
  h.type = kept_type(nim.datatype, h.slope != 1.0 || h.inter != 0.0, path);
  h.data_offset = uint64_t(std::max<int64_t>(nim.iname_offset, 0));
  h.data_bytes = uint64_t(h.dims.x) * h.dims.y * h.dims.z * uint64_t(nim.nbyper);
  h.gzip = nifti_is_gzfile(path.c_str()) != 0;
  h.big_endian = nim.byteorder == 2;  // MSB_FIRST of nifti1_io.h, which nifti2_io.h does not define
  check_data_size(h, path);
  return h;
}

template <typename T>
void scale_to_float(const void* data, size_t count, const NiftiHeader& h, float* out) {
  const T* in = static_cast<const T*>(data);
  for (size_t i = 0; i < count; ++i) out[i] = float(double(in[i]) * h.slope + h.inter);
}

// The library's voxels (host byte order) as float32 values slope * stored + inter.
void convert_to_float(const void* data, const NiftiHeader& h, Volume& v) {
  const size_t n = v.voxel_count();
  float* out = reinterpret_cast<float*>(v.bytes.data());
  switch (h.datatype) {
    case DT_UINT8: return scale_to_float<uint8_t>(data, n, h, out);
    case DT_INT8: return scale_to_float<int8_t>(data, n, h, out);
    case DT_INT16: return scale_to_float<int16_t>(data, n, h, out);
    case DT_UINT16: return scale_to_float<uint16_t>(data, n, h, out);
    case DT_INT32: return scale_to_float<int32_t>(data, n, h, out);
    case DT_UINT32: return scale_to_float<uint32_t>(data, n, h, out);
    case DT_INT64: return scale_to_float<int64_t>(data, n, h, out);
    case DT_UINT64: return scale_to_float<uint64_t>(data, n, h, out);
    case DT_FLOAT32: return scale_to_float<float>(data, n, h, out);
    case DT_FLOAT64: return scale_to_float<double>(data, n, h, out);
    default: throw Error("convert_to_float: datatype " + h.datatype_name + " slipped past kept_type");
  }
}

}  // namespace

NiftiHeader read_nifti_header(const std::string& path) { return checked_header(*open_nifti(path), path); }

Volume load_nifti(const std::string& path, bool on_demand) {
  NiftiImage nim = open_nifti(path);
  const NiftiHeader h = checked_header(*nim, path);
  const bool as_stored = h.type != VoxelType::Float32 || (h.datatype == DT_FLOAT32 && h.slope == 1.0 && h.inter == 0.0);
  if (on_demand && as_stored) {
    Volume v;
    v.dims = h.dims;
    v.spacing = h.spacing;
    v.type = h.type;
    if (h.gzip) v.source = std::make_shared<GzipFileSource>(path, 0, h.data_offset, v.dims, v.type, h.big_endian);
    else v.source = std::make_shared<RawFileSource>(path, h.data_offset, v.dims, v.type, h.big_endian);
    return v;
  }
  if (nifti_image_load(nim.get()) != 0 || !nim->data)
    fail_file(path, "cannot read " + std::to_string(h.data_bytes) + " bytes of voxel data after the header "
                    "(truncated or corrupt?)");
  Volume v;
  v.dims = h.dims;
  v.spacing = h.spacing;
  v.type = h.type;
  v.bytes.resize(v.voxel_count() * voxel_type_size(v.type));
  if (as_stored)
    std::memcpy(v.bytes.data(), nim->data, v.bytes.size());
  else
    convert_to_float(nim->data, h, v);
  return v;
}

}  // namespace dtvr
