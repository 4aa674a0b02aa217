// Loading volumes: .raw (uint8, int16, uint16, float32, either endianness), .nrrd and
// .nhdr (attached or detached header; raw or gzip encoding), .nii and .nii.gz (NIfTI-1
// and -2), DICOM series (a folder), a 3D dataset of an HDF5 file (.h5, .hdf5), and
// procedural volumes.
// Applies the scene's overrides (spacing, range) and checks dims/type against the file.
#pragma once
#include <vector>

#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

enum class VoxelResidency {
  Whole,     // every voxel in host memory (Volume::bytes)
  OnDemand,  // formats that can be read box by box (raw, raw-encoded NRRD, .nii, HDF5)
             // leave their voxels in the file (Volume::source), gzip-encoded NRRD and
             // .nii.gz keep only the boxes they are told of (GzipFileSource::prefetch);
             // the others (DICOM, procedural, scaled or converted NIfTI) load whole
};

struct VolumeLoading {
  VoxelResidency residency = VoxelResidency::Whole;
  // The data range that SPEC §1 defaults to (no volume.range, not uint8) of a volume left
  // in its file is scanned in `parts` parts (slabs along z), of which this process scans
  // `part` (MPI ranks: its rank). With parts > 1 the range is then only this part's
  // (lo = inf, hi = -inf where it has no finite value): combine_data_range completes it.
  int part = 0, parts = 1;
  bool* range_is_partial = nullptr;  // out: whether the range needs combining
};

// Throws dtvr::Error naming the file and what is wrong.
Volume load_volume(const VolumeDesc& desc, const VolumeLoading& loading = {});
// Sets the volume's range to [min lo, max hi] over every part's (`parts`, from a
// reduction), with Volume::min_max's rule for data without a finite value.
void combine_data_range(Volume& volume, const std::vector<glm::dvec2>& parts);

}  // namespace dtvr
