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

#include "host/core/error.h"
#include "host/io/dicom_series.h"
#include "host/io/volume_io.h"
#include "tests/dicom_slices.h"
#include "tests/temp_dir.h"
#include "tests/volume_loading.h"

using namespace dtvr;
using dtvr::testing::load_error;
using dtvr::testing::load_file;
using dtvr::testing::SliceSpec;
using dtvr::testing::write_slice;
using dtvr::testing::TempDir;

namespace {

constexpr int kSize = 16;  // SliceSpec's default size

// 8 slices 2 mm apart from z = 10, slice k holding 100 k + x; the file names run against
// the slice order (slice 7 in f0.dcm) so that only the positions can sort them.
std::string write_series(const TempDir& dir, const std::string& folder, SliceSpec base = {}) {
  std::filesystem::create_directories(dir.path / folder);
  for (int k = 0; k < 8; ++k) {
    SliceSpec s = base;
    s.z = 10 + 2.0 * k;
    s.value = 100 * k;
    REQUIRE(write_slice(dir.file(folder + "/f" + std::to_string(7 - k) + ".dcm"), s));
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
  REQUIRE(write_slice(dir.file("mixed/g.dcm"), other));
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
  REQUIRE(write_slice(dir.file("s/dup.dcm"), again));
  CHECK_THAT(load_error(series), Catch::Contains("at the same position as"));
  std::filesystem::remove(dir.file("s/dup.dcm"));

  const std::string f3 = dir.file("s/f3.dcm");
  std::filesystem::resize_file(f3, std::filesystem::file_size(f3) - 100);  // 100 bytes short of the pixels
  CHECK_THAT(load_error(series), Catch::StartsWith(f3 + ": expected 512 bytes of pixel data, found 4") &&
                                     Catch::EndsWith(" (truncated?)"));
  std::filesystem::resize_file(f3, 500);  // cut inside the header, in the value of Study Date
  CHECK(load_error(series) ==
        f3 + ": element (0008,0020) declares 8 bytes, but only 2 follow it in the file (truncated or corrupt?)");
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

// Found by fuzz_volume's DICOM mode (docs/reliability.md): an element whose length field
// says 2.6 GB, in a file of 1 KB, made GDCM's parser allocate and zero the 2.6 GB before
// it found the file too short. Every declared length is checked against the file first.
TEST_CASE("dicom: an element longer than the file is refused before GDCM reads it", "[dicom][fuzz]") {
  TempDir dir;
  const std::string series = write_series(dir, "s");
  const std::string f4 = dir.file("s/f4.dcm");
  std::string bytes = dir.read("s/f4.dcm");
  // The Series Instance UID element (implicit VR, as GDCM's writer leaves the data set:
  // tag, then a 4-byte length, here 28) made to say 0x9d9d9d9d bytes.
  const std::string header("\x20\x00\x0e\x00\x1c\x00\x00\x00", 8);
  const size_t at = bytes.find(header);
  REQUIRE(at != std::string::npos);
  bytes.replace(at + 4, 4, "\x9d\x9d\x9d\x9d");
  dir.write("s/f4.dcm", bytes);
  CHECK_THAT(load_error(series),
             Catch::StartsWith(f4 + ": element (0020,000e) declares 2644352413 bytes, but only ") &&
                 Catch::EndsWith(" follow it in the file (truncated or corrupt?)"));
}

// Found by fuzz_volume's DICOM mode: a slice cut short before its Bits Allocated, so that
// GDCM takes 0 bits allocated and 8 stored, made GDCM 3.0.21 abort the process
// (gdcmAssertAlwaysMacro in PixelFormat::GetScalarType). The fuzzer's input (the corpus
// file less its mode byte) must be one error line.
TEST_CASE("dicom: more bits stored than allocated is refused before GDCM asserts on it", "[dicom][fuzz]") {
  TempDir dir;
  const std::string input =
      dtvr::testing::file_bytes(std::string(DTVR_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_volume_dicom/regress-dicom-bits-stored");
  REQUIRE(input.size() > 1);
  dir.write("s/a.dcm", input.substr(1));
  CHECK(load_error(dir.file("s")) == dir.file("s/a.dcm") + ": Bits Stored 8 exceeds Bits Allocated 0");
}
