// Tests of the DICOM series reader (host/io/dicom_series.h) through load_volume: tiny
// series that GDCM's own writer makes in a temporary folder (8 slices of 16x16 uint16,
// files named out of slice order), rescale slope/intercept, and the errors of a gap, a
// mixed series, a rotated orientation, a stray file and an empty folder; a flipped
// orientation is accepted.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <gdcmAttribute.h>
#include <gdcmImageWriter.h>
#include <gdcmTrace.h>

#include "host/core/error.h"
#include "host/io/dicom_series.h"
#include "host/io/volume_io.h"
#include "tests/temp_dir.h"
#include "tests/volume_loading.h"

using namespace dtvr;
using dtvr::testing::load_error;
using dtvr::testing::load_file;
using dtvr::testing::TempDir;

namespace {

constexpr int kSize = 16;

struct SliceSpec {
  double z = 0;  // Image Position (Patient) z
  int value = 0;  // pixel (x, y) holds value + x
  std::string series = "1.2.826.0.1.3680043.2.1125.1";
  double slope = 1.0, inter = 0.0;
  double orientation[6] = {1, 0, 0, 0, 1, 0};
};

template <typename Attr>
void put(gdcm::DataSet& ds, const Attr& a) {
  ds.Replace(a.GetAsDataElement());
}

// One CT slice of kSize x kSize uint16 at 0.5 x 0.75 mm.
void write_slice(const std::string& path, const SliceSpec& s) {
  gdcm::Trace::SetWarning(false);  // "no PhotometricInterpretation found" while writing
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(3);  // so that SetOrigin keeps z (GDCM copies NumberOfDimensions values)
  im.SetDimension(0, kSize);
  im.SetDimension(1, kSize);
  im.SetDimension(2, 1);
  im.SetPixelFormat(gdcm::PixelFormat::UINT16);
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  im.SetSpacing(0, 0.5);
  im.SetSpacing(1, 0.75);
  im.SetSpacing(2, 1.0);
  const double origin[3] = {-4, -6, s.z};
  im.SetOrigin(origin);
  im.SetDirectionCosines(s.orientation);
  im.SetSlope(s.slope);
  im.SetIntercept(s.inter);
  std::vector<uint16_t> pixels(kSize * kSize);
  for (int i = 0; i < kSize * kSize; ++i) pixels[size_t(i)] = uint16_t(s.value + i % kSize);
  gdcm::DataElement data(gdcm::Tag(0x7fe0, 0x0010));
  data.SetByteValue(reinterpret_cast<const char*>(pixels.data()), uint32_t(pixels.size() * 2));
  im.SetDataElement(data);
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  gdcm::Attribute<0x0008, 0x0016> sop_class;  // CT Image Storage: GDCM then writes the position
  sop_class.SetValue("1.2.840.10008.5.1.4.1.1.2");
  put(ds, sop_class);
  gdcm::Attribute<0x0020, 0x000e> series;
  series.SetValue(s.series.c_str());
  put(ds, series);
  w.SetFileName(path.c_str());
  REQUIRE(w.Write());
}

// 8 slices 2 mm apart from z = 10, slice k holding 100 k + x; the file names run against
// the slice order (slice 7 in f0.dcm) so that only the positions can sort them.
std::string write_series(const TempDir& dir, const std::string& folder, SliceSpec base = {}) {
  std::filesystem::create_directories(dir.path / folder);
  for (int k = 0; k < 8; ++k) {
    SliceSpec s = base;
    s.z = 10 + 2.0 * k;
    s.value = 100 * k;
    write_slice(dir.file(folder + "/f" + std::to_string(7 - k) + ".dcm"), s);
  }
  return dir.file(folder);
}

}  // namespace

TEST_CASE("dicom: a series folder loads sorted by position, with its spacing", "[dicom]") {
  TempDir dir;
  const Volume v = load_file(write_series(dir, "series"));
  CHECK(v.dims == glm::ivec3(kSize, kSize, 8));
  CHECK(v.type == VoxelType::UInt16);
  CHECK(v.spacing.x == Approx(0.5));
  CHECK(v.spacing.y == Approx(0.75));
  CHECK(v.spacing.z == Approx(2.0));
  for (int k = 0; k < 8; ++k) CHECK(v.value(3, 5, k) == 100 * k + 3);
  CHECK(read_dicom_series(dir.file("series")).slices.front().path == dir.file("series/f7.dcm"));
}

TEST_CASE("dicom: rescale slope and intercept give float32 values", "[dicom]") {
  TempDir dir;
  SliceSpec ct;
  ct.slope = 2.0;
  ct.inter = -1024.0;
  const Volume v = load_file(write_series(dir, "ct", ct));
  REQUIRE(v.type == VoxelType::Float32);
  CHECK(v.value(0, 0, 0) == -1024.0);
  CHECK(v.value(4, 0, 3) == 2.0 * 304 - 1024.0);
}

TEST_CASE("dicom: a gap, a mixed series and a rotated orientation are errors naming the file", "[dicom]") {
  TempDir dir;
  const std::string gap = write_series(dir, "gap");
  std::filesystem::remove(dir.file("gap/f2.dcm"));  // slice 5 (z = 20) is missing
  CHECK_THAT(load_error(gap), Catch::StartsWith(dir.file("gap/f1.dcm") + ": uneven slice spacing: 4 after f3.dcm"));

  const std::string mixed = write_series(dir, "mixed");
  SliceSpec other;
  other.z = 26;
  other.series = "1.2.3.999";
  write_slice(dir.file("mixed/g.dcm"), other);
  CHECK_THAT(load_error(mixed), Catch::StartsWith(dir.file("mixed/g.dcm") + ": Series Instance UID 1.2.3.999 differs") &&
                                  Catch::Contains("(the folder must hold one series)"));

  SliceSpec tilted;
  const double c = std::cos(0.2), s = std::sin(0.2);
  const double cosines[6] = {c, s, 0, -s, c, 0};
  std::copy(cosines, cosines + 6, tilted.orientation);
  CHECK_THAT(load_error(write_series(dir, "tilted", tilted)), Catch::Contains("is not axis-aligned"));

  // Rows along -x: the normal (row x column) points down z, so the slices run from
  // z = 24 to z = 10; axis flips are accepted and the voxels kept in that order.
  SliceSpec flipped;
  const double mirrored[6] = {-1, 0, 0, 0, 1, 0};
  std::copy(mirrored, mirrored + 6, flipped.orientation);
  const Volume v = load_file(write_series(dir, "flipped", flipped));
  CHECK(v.value(3, 5, 0) == 703);
  CHECK(v.value(3, 5, 7) == 3);
}

TEST_CASE("dicom: a stray file, an empty folder, a truncated slice and a duplicate position are refused", "[dicom]") {
  TempDir dir;
  const std::string series = write_series(dir, "s");
  dir.write("s/notes.txt", "not a slice");
  CHECK(load_error(series) == dir.file("s/notes.txt") + ": not a DICOM file (a series folder holds DICOM slices only)");
  std::filesystem::remove(dir.file("s/notes.txt"));
  dir.write("s/.hidden", "ignored");
  CHECK(load_file(series).dims.z == 8);

  std::filesystem::create_directories(dir.path / "empty");
  CHECK(load_error(dir.file("empty")) == dir.file("empty") + ": no DICOM files in the folder");

  SliceSpec again;
  again.z = 12;
  write_slice(dir.file("s/dup.dcm"), again);
  CHECK_THAT(load_error(series), Catch::Contains("at the same position as"));
  std::filesystem::remove(dir.file("s/dup.dcm"));

  const std::string f3 = dir.file("s/f3.dcm");
  std::filesystem::resize_file(f3, std::filesystem::file_size(f3) - 100);  // 100 bytes short of the pixels
  CHECK_THAT(load_error(series), Catch::StartsWith(f3 + ": expected 512 bytes of pixel data, found 4") &&
                                     Catch::EndsWith(" (truncated?)"));
  std::filesystem::resize_file(f3, 500);  // cut inside the header: GDCM cannot parse it
  CHECK(load_error(series) == f3 + ": not a DICOM file (a series folder holds DICOM slices only)");
}

TEST_CASE("dicom: a scene names the folder, and its dims must agree", "[dicom]") {
  TempDir dir;
  write_series(dir, "series");
  const auto scene_with = [&](const std::string& extra) {
    return dtvr::testing::scene_with_volume(nlohmann::json::parse(R"({"file": "series/")" + extra + "}"), dir.path.string());
  };
  CHECK(load_volume(scene_with("").volume).dims == glm::ivec3(kSize, kSize, 8));
  CHECK_THROWS_WITH(load_volume(scene_with(R"(, "dims": [16, 16, 9])").volume),
                    Catch::Contains("volume.dims: [16,16,9] disagrees with the file's [16,16,8]"));
}
