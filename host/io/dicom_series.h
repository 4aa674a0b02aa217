// DICOM series: a folder of single-frame slices, read through GDCM (libgdcm-dev). Every
// file in the folder (hidden files and a DICOMDIR aside) must be a slice of one series;
// the slices are sorted by Image Position (Patient) along the slice normal, the spacing
// comes from Pixel Spacing and the slice positions, and Rescale Slope/Intercept apply.
// As for NIfTI (host/io/nifti_reader.h), an Image Orientation that is not axis-aligned is
// an error, and flips or axis swaps keep the voxels in file order.
#pragma once
#include <string>
#include <vector>

#include "host/core/volume.h"

namespace dtvr {

// What one file's header says (pixel data not read).
struct DicomSlice {
  std::string path;
  std::string series_uid;      // (0020,000E)
  glm::ivec2 dims{0};          // columns, rows
  glm::dvec2 spacing{1.0};     // between columns, between rows (Pixel Spacing, x first)
  glm::dvec3 position{0.0};    // Image Position (Patient)
  glm::dvec3 row_dir{1, 0, 0};  // Image Orientation (Patient): along a row, down a column
  glm::dvec3 col_dir{0, 1, 0};
  std::string pixel_type;      // GDCM's scalar type: "UINT16", "INT16", ...
  int pixel_bytes = 1;         // bytes a stored value
  double slope = 1.0, inter = 0.0;  // Rescale Slope and Intercept
};

// The series once checked: slices in order along the normal.
struct DicomSeries {
  std::vector<DicomSlice> slices;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};
  VoxelType type = VoxelType::UInt8;  // float32 when a slice's rescale is not (1, 0)
};

// One file's header. Throws a one-line dtvr::Error naming the file: not DICOM, several
// frames, several samples a pixel (colour), a pixel type dtvr does not read.
DicomSlice read_dicom_slice(const std::string& path);

// Every slice's header, checked and sorted. Throws a dtvr::Error naming the file at
// fault: another series, other dims, pixel type or orientation, a non-axis-aligned
// orientation, two slices at one position, or a gap more than 1% off the series' spacing.
DicomSeries read_dicom_series(const std::string& folder);

// The series' voxels: x along a row, y down the columns, z in slice order. uint8, int16
// and uint16 stay as they are (unless rescaled); int8, 32-bit and float types become float32.
Volume load_dicom_series(const std::string& folder);

}  // namespace dtvr
