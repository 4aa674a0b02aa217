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
// GDCM took 0 bits allocated and 8 stored, made GDCM 3.0.21 abort the process
// (gdcmAssertAlwaysMacro in PixelFormat::GetScalarType). dtvr now reads the pixel module
// itself: the fuzzer's input (the corpus file less its mode byte), cut before Rows too,
// is no image, and a slice whose Bits Stored exceeds its Bits Allocated is refused.
TEST_CASE("dicom: more bits stored than allocated is refused before GDCM asserts on it", "[dicom][fuzz]") {
  TempDir dir;
  const std::string input =
      dtvr::testing::file_bytes(std::string(DTVR_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_volume_dicom/regress-dicom-bits-stored");
  REQUIRE(input.size() > 1);
  dir.write("s/a.dcm", input.substr(1));
  CHECK(load_error(dir.file("s")) == dir.file("s/a.dcm") + ": no Rows or Columns: not an image");

  write_series(dir, "t");
  std::string bytes = dir.read("t/f4.dcm");
  // Bits Stored (implicit VR, as GDCM's writer leaves the data set): 16 made 17.
  const std::string stored("\x28\x00\x01\x01\x02\x00\x00\x00\x10\x00", 10);
  const size_t at = bytes.find(stored);
  REQUIRE(at != std::string::npos);
  bytes[at + 8] = '\x11';
  dir.write("t/f4.dcm", bytes);
  CHECK(load_error(dir.file("t")) == dir.file("t/f4.dcm") + ": Bits Stored 17 exceeds Bits Allocated 16");
}

// What GDCM 3.0.21 asserted on, each now refused by dtvr's own checks before GDCM sees the
// slice (the fuzz inputs of tests/fuzz/gdcm_aborts are replayed by dicom_gdcm_aborts_replay).
TEST_CASE("dicom: a malformed sequence, High Bit and Image Position are one error line each", "[dicom][fuzz]") {
  TempDir dir;
  write_series(dir, "s");
  const std::string f4 = dir.file("s/f4.dcm");
  const std::string original = dir.read("s/f4.dcm");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string bytes = original;
    const size_t at = bytes.find(from);
    REQUIRE(at != std::string::npos);
    bytes.replace(at, from.size(), to);
    dir.write("s/f4.dcm", bytes);
    return load_error(dir.file("s"));
  };
  // High Bit 15 made 14 (implicit VR).
  CHECK(with(std::string("\x28\x00\x02\x01\x02\x00\x00\x00\x0f\x00", 10),
             std::string("\x28\x00\x02\x01\x02\x00\x00\x00\x0e\x00", 10)) ==
        f4 + ": Bits Stored 16 and High Bit 14 disagree (PS3.5 8.1.1: High Bit is Bits Stored - 1)");
  // The first item of the shared functional groups (FFFE,E000) made another tag.
  const std::string groups("\x00\x52\x29\x92", 4);
  const size_t g = original.find(groups);
  REQUIRE(g != std::string::npos);
  CHECK_THAT(with(original.substr(g, 12), original.substr(g, 8) + std::string("\x08\x00\x16\x00", 4)),
             Catch::StartsWith(f4 + ": sequence (5200,9229) holds (0008,0016) where an item must be"));
  // Image Position (Patient) "-4\-6\18" with one value cut: 2 values.
  const size_t p = original.find("-4\\-6\\");
  REQUIRE(p != std::string::npos);
  CHECK_THAT(with("-4\\-6\\", "-4 -6\\"), Catch::Contains("Image Position (Patient) (0020,0032) has 2 values, not 3"));
}

namespace {

// Real slices from scanners and other toolkits, shipped by Debian's python3-pydicom
// (cmake/install_deps.sh installs it, so CI has them; a missing file fails). The values
// were recorded with GDCM's own reader (gdcm::Reader and ImageHelper on the file, before
// dtvr parsed files itself): dims, pixel spacing, the voxel type and an FNV-1a hash of the
// voxels must stay exactly as they were, in every transfer syntax. (The three rtdose_*
// copies made GDCM abort before; they hold badVR.dcm's dose grid and load as it did.)
const char* const kPydicomFiles = "/usr/lib/python3/dist-packages/pydicom/data/test_files/";

struct RealSlice {
  const char* name;
  glm::ivec3 dims;
  double spacing_x, spacing_y;
  VoxelType type;
  uint64_t fnv;
};

const RealSlice kRealSlices[] = {
    {"693_J2KI.dcm", {512, 512, 1}, 0.478516, 0.478516, VoxelType(3), 0xcb3602332e4bbcebull},
    {"CT_small.dcm", {128, 128, 1}, 0.661468, 0.661468, VoxelType(3), 0x1258b4ea0f838a17ull},
    {"JPEG-lossy.dcm", {256, 1024, 1}, 1, 1, VoxelType(2), 0xe72403008dc7d3b2ull},
    {"JPEG2000.dcm", {256, 1024, 1}, 1, 1, VoxelType(1), 0x170b1afcc5912aecull},
    {"JPGExtended.dcm", {256, 1024, 1}, 1, 1, VoxelType(2), 0xe72403008dc7d3b2ull},
    {"MR_small.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_RLE.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_bigendian.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_expb.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_implicit.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_jp2klossless.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_jpeg_ls_lossless.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"MR_small_padded.dcm", {64, 64, 1}, 0.3125, 0.3125, VoxelType(1), 0xe8f7e24d60a56108ull},
    {"badVR.dcm", {10, 10, 1}, 10, 10, VoxelType(3), 0x079b105c1805b934ull},
    {"rtdose_1frame.dcm", {10, 10, 1}, 10, 10, VoxelType(3), 0x079b105c1805b934ull},
    {"rtdose_expb_1frame.dcm", {10, 10, 1}, 10, 10, VoxelType(3), 0x079b105c1805b934ull},
    {"rtdose_rle_1frame.dcm", {10, 10, 1}, 10, 10, VoxelType(3), 0x079b105c1805b934ull},
};

uint64_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
  return h;
}

}  // namespace

TEST_CASE("dicom: real slices load exactly as GDCM's own reader loaded them", "[dicom]") {
  for (const RealSlice& r : kRealSlices) {
    INFO(r.name);
    TempDir dir;
    std::filesystem::create_directories(dir.path / "s");
    std::filesystem::copy_file(std::string(kPydicomFiles) + r.name, dir.path / "s" / "a.dcm");
    const Volume v = load_file(dir.file("s"));
    CHECK(v.dims == r.dims);
    CHECK(v.spacing.x == Approx(r.spacing_x));
    CHECK(v.spacing.y == Approx(r.spacing_y));
    CHECK(v.type == r.type);
    CHECK(fnv1a(v.bytes) == r.fnv);
  }
}

// Real files that are not a greyscale slice dtvr reads: each one error line naming why.
TEST_CASE("dicom: real files that are no slice dtvr reads are refused with the reason", "[dicom]") {
  const std::pair<const char*, const char*> cases[] = {
      {"rtplan.dcm", "no Rows or Columns: not an image"},
      {"SC_rgb_rle.dcm", "3 samples a pixel (colour): dtvr reads greyscale"},
      {"rtdose.dcm", "15 frames in one file: dtvr reads a series of single-frame slices"},
      {"liver_1frame.dcm", "Bits Allocated 1 is not supported (8, 16 or 32 are)"},
      {"MR_truncated.dcm", "expected 8192 bytes of pixel data, found 8130 (truncated?)"},
      {"no_meta.dcm", "not a DICOM file (a series folder holds DICOM slices only)"},
  };
  for (const auto& [name, why] : cases) {
    TempDir dir;
    std::filesystem::create_directories(dir.path / "s");
    std::filesystem::copy_file(std::string(kPydicomFiles) + name, dir.path / "s" / "a.dcm");
    CHECK(load_error(dir.file("s")) == dir.file("s/a.dcm") + ": " + why);
  }
}

// A compressed frame's own header is read before GDCM's decoders see it
// (host/io/dicom_codestream.h): GDCM's JPEG codec asserted on a header libjpeg warned
// about. The fuzz seeds (GDCM's writer, 4x4 uint16) with one header field changed.
TEST_CASE("dicom: a compressed frame whose header disagrees with the slice is refused", "[dicom][fuzz]") {
  TempDir dir;
  const auto edited = [&](const std::string& seed, const std::string& from, size_t at, const std::string& to) {
    std::string bytes =
        dtvr::testing::file_bytes(std::string(DTVR_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_volume_dicom/" + seed).substr(1);
    const size_t found = bytes.find(from);
    REQUIRE(found != std::string::npos);
    bytes.replace(found + at, to.size(), to);
    std::filesystem::remove_all(dir.path / "s");
    dir.write("s/a.dcm", bytes);
    return load_error(dir.file("s"));
  };
  const std::string a = dir.file("s/a.dcm") + ": ";
  // JPEG lossless: SOF3 (FF C3, length 11, precision 16, 4 lines, 4 samples a line) made 5 wide.
  CHECK(edited("dicom_jpeg_lossless", "\xff\xc3\x00\x0b\x10\x00\x04\x00\x04", 7, std::string("\x00\x05", 2)) ==
        a + "the JPEG header says 5x4, 1 components; the slice is 4x4 greyscale");
  // The same frame with bytes between two of its marker segments.
  CHECK(edited("dicom_jpeg_lossless", "\xff\xc3", 0, std::string("\x00\xc3", 2)) ==
        a + "corrupt JPEG header in the pixel data: a segment is not followed by a marker");
  // RLE: the segment table (2 segments, the first at 64) made to say 3.
  CHECK(edited("dicom_rle", std::string("\x02\x00\x00\x00\x40\x00\x00\x00", 8), 0, std::string("\x03", 1)) ==
        a + "corrupt RLE pixel data: 3 segments, the slice needs 2");
}
