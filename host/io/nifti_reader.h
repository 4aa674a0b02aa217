// NIfTI-1 and NIfTI-2 volumes (.nii, .nii.gz), read through Debian's nifti2 library
// (nifti_clib), which knows both header versions, either byte order and gzip.
// dtvr renders one axis-aligned 3D grid, so the header must describe one: a 4th axis
// longer than 1 (a time series) and a qform/sform that rotates or shears the grid are
// errors. Flips and axis permutations are accepted and the voxels kept in file order:
// dtvr's world frame is the voxel grid (SPEC §1), as for NRRD's space directions.
#pragma once
#include <cstdint>
#include <string>

#include "host/core/volume.h"

namespace dtvr {

// What a NIfTI header says, once checked.
struct NiftiHeader {
  int version = 1;            // 1: NIfTI-1, 2: NIfTI-2
  glm::ivec3 dims{0};
  int datatype = 0;           // the file's NIfTI DT_* code
  std::string datatype_name;  // "UINT8", "FLOAT64", ...
  glm::dvec3 spacing{1.0};    // |pixdim[1..3]|
  double slope = 1.0;         // scl_slope and scl_inter; (1, 0) when the file's slope is 0
  double inter = 0.0;
  uint64_t data_offset = 0;   // vox_offset: where the voxels start (in the decompressed bytes)
  uint64_t data_bytes = 0;    // dims x bytes per voxel
  bool gzip = false;
  bool big_endian = false;    // the voxels' byte order in the file
  VoxelType type = VoxelType::UInt8;  // what the voxels become in dtvr (see load_nifti)
};

// Reads and checks the header of `path`. Throws a one-line dtvr::Error naming the file:
// not NIfTI (bad magic), a 4D series, an unsupported datatype, a rotated or sheared
// grid, dims beyond 2^34 voxels, fewer voxel bytes than the header says (uncompressed),
// or more than the gzip file could hold at deflate's largest ratio (.nii.gz).
NiftiHeader read_nifti_header(const std::string& path);

// Loads the volume. uint8, int16, uint16 and float32 stay as they are; int8, int32,
// uint32, int64, uint64 and float64 become float32, as does every type whose scl_slope
// and scl_inter are not (1, 0) (the values are then slope * stored + inter). Complex,
// RGB and 128-bit types are refused. A truncated file is an error.
// With `on_demand`, a volume whose voxels dtvr keeps as stored is left in the file
// instead: a .nii behind a RawFileSource, a .nii.gz behind a GzipFileSource (each rank
// decodes the stream once and keeps its own bricks), as for NRRD.
Volume load_nifti(const std::string& path, bool on_demand = false);

}  // namespace dtvr
