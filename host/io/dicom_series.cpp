// The DICOM series reader (host/io/dicom_series.h). dtvr parses each file itself
// (dicom_parse.h) and hands GDCM a clean copy of the elements it needs (dicom_canonical.h):
// GDCM's ImageHelper and decoders give the geometry, pixel format and pixels, and dtvr
// checks that the files make one regular grid, and places and converts the slices.
#include "host/io/dicom_series.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <gdcmAttribute.h>
#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmTrace.h>

#include "host/core/error.h"
#include "host/io/dicom_canonical.h"
#include "host/io/dicom_parse.h"
#include "host/io/file_bytes.h"

namespace dtvr {
namespace {

namespace fs = std::filesystem;

// GDCM prints warnings and errors on stderr; dtvr reports its own one line instead.
void quiet_gdcm() {
  gdcm::Trace::SetWarning(false);
  gdcm::Trace::SetError(false);
  gdcm::Trace::SetDebug(false);
}

// Standard error closed (to /dev/null) while GDCM decodes: its JPEG 2000 codec prints
// OpenJPEG's errors with a bare fprintf(stderr) and libjpeg prints its own, whatever
// gdcm::Trace says, and a bad slice must end with dtvr's one error line only. The render
// commands load before any other thread writes there; in `dtvr view` a patch that names a
// new series loads it while the server's threads run, and a line one of them wrote during
// a slice's decode (milliseconds) would be lost.
class StderrSilenced {
 public:
  StderrSilenced() : saved_(::dup(2)) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
  }
  ~StderrSilenced() {
    if (saved_ < 0) return;
    ::dup2(saved_, 2);
    ::close(saved_);
  }
  StderrSilenced(const StderrSilenced&) = delete;
  StderrSilenced& operator=(const StderrSilenced&) = delete;

 private:
  int saved_;
};

std::string vec_text(const glm::dvec3& v) {
  std::ostringstream s;
  s << "(" << v.x << "," << v.y << "," << v.z << ")";
  return s.str();
}

std::string name_of(const std::string& path) { return fs::path(path).filename().string(); }

// The pixel types dtvr reads; "" for the others.
const char* const kPixelTypes[] = {"UINT8", "INT8", "UINT16", "INT16", "UINT32", "INT32", "FLOAT32", "FLOAT64"};

void read_image_values(const gdcm::File& file, DicomSlice& s) {
  const std::vector<unsigned int> dims = gdcm::ImageHelper::GetDimensionsValue(file);
  if (dims.size() > 2 && dims[2] > 1)
    fail_file(s.path, std::to_string(dims[2]) + " frames in one file: dtvr reads a series of single-frame slices");
  s.dims = glm::ivec2(int(dims[0]), int(dims[1]));
  const std::vector<double> spacing = gdcm::ImageHelper::GetSpacingValue(file);
  s.spacing = glm::dvec2(spacing[0], spacing[1]);
  const std::vector<double> origin = gdcm::ImageHelper::GetOriginValue(file);
  s.position = glm::dvec3(origin[0], origin[1], origin[2]);
  const std::vector<double> cosines = gdcm::ImageHelper::GetDirectionCosinesValue(file);
  s.row_dir = glm::dvec3(cosines[0], cosines[1], cosines[2]);
  s.col_dir = glm::dvec3(cosines[3], cosines[4], cosines[5]);
  const std::vector<double> rescale = gdcm::ImageHelper::GetRescaleInterceptSlopeValue(file);
  s.inter = rescale[0];
  s.slope = rescale[1];
}

void read_pixel_format(const gdcm::File& file, DicomSlice& s) {
  const gdcm::PixelFormat pf = gdcm::ImageHelper::GetPixelFormatValue(file);
  if (pf.GetSamplesPerPixel() != 1)
    fail_file(s.path, std::to_string(pf.GetSamplesPerPixel()) + " samples a pixel (colour): dtvr reads greyscale");
  s.pixel_type = pf.GetScalarTypeAsString();
  s.pixel_bytes = pf.GetPixelSize();
  if (std::find(std::begin(kPixelTypes), std::end(kPixelTypes), s.pixel_type) == std::end(kPixelTypes))
    fail_file(s.path, "pixel type " + s.pixel_type + " is not supported (8-, 16- or 32-bit integers, float32 or float64 are)");
}

// A unit vector along one axis, either sign: which axis (0..2), or -1.
int axis_of(const glm::dvec3& d) {
  int a = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(d[i]) > std::fabs(d[a])) a = i;
  for (int i = 0; i < 3; ++i)
    if (i != a && std::fabs(d[i]) > 1e-4 * std::fabs(d[a])) return -1;
  return std::fabs(d[a]) > 0 ? a : -1;
}

void check_axis_aligned(const DicomSlice& s) {
  const int row = axis_of(s.row_dir), col = axis_of(s.col_dir);
  if (row < 0 || col < 0 || row == col)
    fail_file(s.path, "Image Orientation (Patient) " + vec_text(s.row_dir) + vec_text(s.col_dir) +
                          " is not axis-aligned: dtvr reads axis-aligned grids only; resample the series first");
}

// What must be the same in every slice of one volume, checked against the first.
void check_same_grid(const DicomSlice& s, const DicomSlice& first) {
  const auto differs = [&](const std::string& what, const std::string& mine, const std::string& theirs) {
    fail_file(s.path, what + " " + mine + " differs from " + theirs + " in " + name_of(first.path) +
                          " (the folder must hold one series)");
  };
  if (s.series_uid != first.series_uid) differs("Series Instance UID", s.series_uid, first.series_uid);
  if (s.dims != first.dims)
    differs("size", std::to_string(s.dims.x) + "x" + std::to_string(s.dims.y),
            std::to_string(first.dims.x) + "x" + std::to_string(first.dims.y));
  if (s.pixel_type != first.pixel_type || s.pixel_bytes != first.pixel_bytes) differs("pixel type", s.pixel_type, first.pixel_type);
  if (glm::length(s.row_dir - first.row_dir) > 1e-4 || glm::length(s.col_dir - first.col_dir) > 1e-4)
    differs("Image Orientation", vec_text(s.row_dir) + vec_text(s.col_dir), vec_text(first.row_dir) + vec_text(first.col_dir));
  if (glm::length(s.spacing - first.spacing) > 1e-6 * glm::length(first.spacing))
    differs("Pixel Spacing", vec_text({s.spacing, 0}), vec_text({first.spacing, 0}));
}

// The files of the folder, by name; hidden files and a DICOMDIR index are not slices.
std::vector<std::string> slice_files(const std::string& folder) {
  std::error_code ec;
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name[0] != '.' && name != "DICOMDIR") files.push_back(e.path().string());
  }
  if (ec) fail_file(folder, "cannot list the folder (" + ec.message() + ")");
  if (files.empty()) fail_file(folder, "no DICOM files in the folder");
  std::sort(files.begin(), files.end());
  return files;
}

double position_along(const DicomSlice& s) { return glm::dot(s.position, glm::cross(s.row_dir, s.col_dir)); }

// The slice spacing: the median gap, which every gap must match within 1%.
double checked_slice_spacing(const std::vector<DicomSlice>& slices) {
  if (slices.size() < 2) return 1.0;
  std::vector<double> gaps;
  for (size_t i = 1; i < slices.size(); ++i) gaps.push_back(position_along(slices[i]) - position_along(slices[i - 1]));
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
  const double spacing = sorted[sorted.size() / 2];
  for (size_t i = 0; i < gaps.size(); ++i) {
    const DicomSlice& s = slices[i + 1];
    if (!(gaps[i] > 1e-6 * std::max(1.0, std::fabs(spacing))))
      fail_file(s.path, "at the same position as " + name_of(slices[i].path) + " " + vec_text(s.position));
    if (std::fabs(gaps[i] - spacing) > 0.01 * spacing) {
      std::ostringstream what;
      what << "uneven slice spacing: " << gaps[i] << " after " << name_of(slices[i].path) << ", the series' is "
           << spacing << " (a missing slice? gaps may differ by 1%)";
      fail_file(s.path, what.str());
    }
  }
  return spacing;
}

bool rescaled(const DicomSlice& s) { return s.slope != 1.0 || s.inter != 0.0; }

VoxelType series_type(const std::vector<DicomSlice>& slices) {
  const std::string& t = slices[0].pixel_type;
  if (std::any_of(slices.begin(), slices.end(), rescaled)) return VoxelType::Float32;
  if (t == "UINT8") return VoxelType::UInt8;
  if (t == "INT16") return VoxelType::Int16;
  if (t == "UINT16") return VoxelType::UInt16;
  return VoxelType::Float32;
}

template <typename T>
void rescale_into(const std::vector<char>& in, const DicomSlice& s, float* out) {
  const size_t n = in.size() / sizeof(T);
  for (size_t i = 0; i < n; ++i) {
    T x;
    std::memcpy(&x, in.data() + i * sizeof(T), sizeof(T));
    out[i] = float(double(x) * s.slope + s.inter);
  }
}

void convert_slice(const std::vector<char>& in, const DicomSlice& s, float* out) {
  const std::string& t = s.pixel_type;
  if (t == "UINT8") return rescale_into<uint8_t>(in, s, out);
  if (t == "INT8") return rescale_into<int8_t>(in, s, out);
  if (t == "UINT16") return rescale_into<uint16_t>(in, s, out);
  if (t == "INT16") return rescale_into<int16_t>(in, s, out);
  if (t == "UINT32") return rescale_into<uint32_t>(in, s, out);
  if (t == "INT32") return rescale_into<int32_t>(in, s, out);
  if (t == "FLOAT32") return rescale_into<float>(in, s, out);
  return rescale_into<double>(in, s, out);
}

// One slice's stored values (host byte order): GDCM decodes the clean copy of the file.
std::vector<char> slice_pixels(const DicomSlice& s, size_t expected) {
  std::istringstream clean(canonical_dicom(parse_dicom_file(s.path), s.path, true));
  gdcm::ImageReader reader;
  reader.SetStream(clean);
  std::vector<char> pixels(expected);
  bool read = false, decoded = false;
  {
    const StderrSilenced quiet;
    read = reader.Read();
    decoded = read && reader.GetImage().GetBufferLength() == expected && reader.GetImage().GetBuffer(pixels.data());
  }
  if (!read) fail_file(s.path, "cannot read the pixel data (truncated or corrupt?)");
  const gdcm::Image& image = reader.GetImage();
  if (image.GetBufferLength() != expected)
    fail_file(s.path, byte_count_mismatch(expected, image.GetBufferLength(), "pixel data"));
  if (!decoded) fail_file(s.path, "cannot decode the pixel data");
  return pixels;
}

}  // namespace

DicomSlice read_dicom_slice(const std::string& path) {
  quiet_gdcm();
  const DicomFile parsed = parse_dicom_file(path);
  std::istringstream clean(canonical_dicom(parsed, path, false));
  gdcm::Reader reader;
  reader.SetStream(clean);
  if (!reader.Read()) fail_file(path, "not a DICOM file (a series folder holds DICOM slices only)");
  const gdcm::File& file = reader.GetFile();
  DicomSlice s;
  s.path = path;
  if (const DicomElement* series = parsed.data_set.find(0x0020000eu)) s.series_uid = dicom_text(*series);
  read_pixel_format(file, s);
  read_image_values(file, s);
  return s;
}

DicomSeries read_dicom_series(const std::string& folder) {
  DicomSeries series;
  for (const std::string& path : slice_files(folder)) {
    series.slices.push_back(read_dicom_slice(path));
    check_axis_aligned(series.slices.back());
    check_same_grid(series.slices.back(), series.slices.front());
  }
  std::stable_sort(series.slices.begin(), series.slices.end(),
                   [](const DicomSlice& a, const DicomSlice& b) { return position_along(a) < position_along(b); });
  const DicomSlice& first = series.slices.front();
  series.dims = glm::ivec3(first.dims, int(series.slices.size()));
  checked_voxel_count(series.dims, folder + ": ");
  series.spacing = glm::dvec3(first.spacing, checked_slice_spacing(series.slices));
  series.type = series_type(series.slices);
  return series;
}

Volume load_dicom_series(const std::string& folder) {
  const DicomSeries series = read_dicom_series(folder);
  Volume v;
  v.dims = series.dims;
  v.spacing = series.spacing;
  v.type = series.type;
  const size_t slice_voxels = size_t(v.dims.x) * size_t(v.dims.y);
  const size_t stored_bytes = slice_voxels * size_t(series.slices[0].pixel_bytes);
  // A compressed slice's header can promise far more pixels than its file holds.
  check_fits_memory(folder, v.voxel_count() * voxel_type_size(v.type));
  v.bytes.resize(v.voxel_count() * voxel_type_size(v.type));
  for (size_t k = 0; k < series.slices.size(); ++k) {
    const std::vector<char> pixels = slice_pixels(series.slices[k], stored_bytes);
    uint8_t* out = v.bytes.data() + k * slice_voxels * voxel_type_size(v.type);
    if (v.type == VoxelType::Float32)
      convert_slice(pixels, series.slices[k], reinterpret_cast<float*>(out));
    else
      std::memcpy(out, pixels.data(), pixels.size());
  }
  return v;
}

}  // namespace dtvr
