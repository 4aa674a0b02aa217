// Tests of the NIfTI reader (host/io/nifti_reader.h) through load_volume: NIfTI-1 and
// NIfTI-2 files whose headers the test builds with the library's own header structs
// (nifti1.h, nifti2.h), uncompressed and gzip, every datatype dtvr keeps or converts,
// scl_slope/scl_inter, and the errors of a truncated file, a bad magic, a 4D series and a
// rotated sform; then the real Colin27 MRI that Debian's mricron-data ships.
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nifti2_io.h>

#include "host/core/error.h"
#include "host/io/nifti_reader.h"
#include "host/io/volume_io.h"
#include "tests/temp_dir.h"
#include "tests/volume_loading.h"

using namespace dtvr;
using Bytes = std::vector<uint8_t>;
using dtvr::testing::load_error;
using dtvr::testing::load_file;
using dtvr::testing::TempDir;

namespace {

// cmake/install_deps.sh installs mricron-data, so CI has it; a missing file fails.
const char* const kColin27 = "/usr/share/mricron/templates/ch2.nii.gz";

struct NiftiSpec {
  int version = 1;
  int datatype = DT_UINT8;
  int bitpix = 8;
  std::vector<int64_t> dims = {3, 4, 2};  // dim[1..]
  glm::dvec3 pixdim{1.0, 2.0, 3.0};
  double slope = 0.0, inter = 0.0;
  int sform_code = 0;
  double srow[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};
};

template <typename Field, typename Value>
void set(Field& field, Value value) {
  field = Field(value);
}

// The fields both header versions name alike; the caller sets sizeof_hdr and magic.
template <typename Header>
void fill_header(Header& h, const NiftiSpec& s, int64_t vox_offset) {
  h.datatype = short(s.datatype);
  h.bitpix = short(s.bitpix);
  set(h.dim[0], s.dims.size());
  for (size_t i = 0; i < s.dims.size(); ++i) set(h.dim[i + 1], s.dims[i]);
  h.pixdim[0] = 1;
  for (int i = 0; i < 3; ++i) set(h.pixdim[i + 1], s.pixdim[i]);
  set(h.vox_offset, vox_offset);
  set(h.scl_slope, s.slope);
  set(h.scl_inter, s.inter);
  h.sform_code = s.sform_code;
  for (int c = 0; c < 4; ++c) {
    set(h.srow_x[c], s.srow[0][c]);
    set(h.srow_y[c], s.srow[1][c]);
    set(h.srow_z[c], s.srow[2][c]);
  }
}

template <typename Header>
Bytes as_bytes(const Header& h) {
  Bytes out(sizeof(Header) + 4, 0);  // 4: the "no extensions" flag before the voxels
  std::memcpy(out.data(), &h, sizeof(Header));
  return out;
}

// A single-file .nii: header, extension flag, voxels.
Bytes nifti_file(const NiftiSpec& s, const Bytes& voxels) {
  Bytes out;
  if (s.version == 1) {
    nifti_1_header h{};
    h.sizeof_hdr = 348;
    std::memcpy(h.magic, "n+1", 4);
    fill_header(h, s, 352);
    out = as_bytes(h);
  } else {
    nifti_2_header h{};
    h.sizeof_hdr = 540;
    std::memcpy(h.magic, "n+2\0\r\n\032\n", 8);
    fill_header(h, s, 544);
    out = as_bytes(h);
  }
  out.insert(out.end(), voxels.begin(), voxels.end());
  return out;
}

template <typename T>
Bytes voxel_bytes(const std::vector<T>& values) {
  Bytes out(values.size() * sizeof(T));
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

std::string write_nii(const TempDir& dir, const std::string& name, const Bytes& bytes) {
  const std::string path = dir.file(name);
  if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) {
    gzFile gz = gzopen(path.c_str(), "wb");
    REQUIRE(gz != nullptr);
    REQUIRE(gzwrite(gz, bytes.data(), unsigned(bytes.size())) == int(bytes.size()));
    gzclose(gz);
  } else {
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                std::streamsize(bytes.size()));
  }
  return path;
}

std::vector<int> ramp(int n, int first) {
  std::vector<int> v(size_t(n), 0);
  for (int i = 0; i < n; ++i) v[size_t(i)] = first + i;
  return v;
}

template <typename T>
std::vector<T> cast_all(const std::vector<int>& values) {
  return std::vector<T>(values.begin(), values.end());
}

}  // namespace

TEST_CASE("nifti: every kept datatype loads with its dims, spacing and values", "[nifti]") {
  TempDir dir;
  const std::vector<int> values = ramp(24, -5);
  struct Case { int datatype, bitpix; VoxelType type; Bytes voxels; };
  const std::vector<Case> cases = {
      {DT_UINT8, 8, VoxelType::UInt8, voxel_bytes(cast_all<uint8_t>(ramp(24, 7)))},
      {DT_INT16, 16, VoxelType::Int16, voxel_bytes(cast_all<int16_t>(values))},
      {DT_UINT16, 16, VoxelType::UInt16, voxel_bytes(cast_all<uint16_t>(ramp(24, 60000)))},
      {DT_FLOAT32, 32, VoxelType::Float32, voxel_bytes(cast_all<float>(values))}};
  for (const Case& c : cases) {
    NiftiSpec s;
    s.datatype = c.datatype;
    s.bitpix = c.bitpix;
    s.pixdim = glm::dvec3(-0.5, 2.0, 3.0);  // a flipped axis: spacing is its length
    const Volume v = load_file(write_nii(dir, "v" + std::to_string(c.datatype) + ".nii", nifti_file(s, c.voxels)));
    CHECK(v.dims == glm::ivec3(3, 4, 2));
    CHECK(v.type == c.type);
    CHECK(v.spacing == glm::dvec3(0.5, 2.0, 3.0));
    CHECK(v.bytes == c.voxels);
  }
}

TEST_CASE("nifti: gzip and NIfTI-2 files read like NIfTI-1", "[nifti]") {
  TempDir dir;
  const std::vector<int16_t> values = cast_all<int16_t>(ramp(24, -300));
  for (int version : {1, 2}) {
    NiftiSpec s;
    s.version = version;
    s.datatype = DT_INT16;
    s.bitpix = 16;
    for (const char* ext : {".nii", ".nii.gz", ".NII.GZ"}) {
      const std::string path = write_nii(dir, "v" + std::to_string(version) + ext, nifti_file(s, voxel_bytes(values)));
      CHECK(read_nifti_header(path).version == version);
      CHECK(read_nifti_header(path).gzip == (ext[4] != 0));
      const Volume v = load_file(path);
      CHECK(v.type == VoxelType::Int16);
      CHECK(v.bytes == voxel_bytes(values));
      CHECK(v.range_lo == -300);
      CHECK(v.range_hi == -277);
    }
  }
}

TEST_CASE("nifti: scl_slope and scl_inter give float32 values, and wider types convert", "[nifti]") {
  TempDir dir;
  NiftiSpec s;
  s.slope = 2.0;
  s.inter = -10.0;
  const Volume scaled = load_file(write_nii(dir, "s.nii", nifti_file(s, voxel_bytes(cast_all<uint8_t>(ramp(24, 0))))));
  REQUIRE(scaled.type == VoxelType::Float32);
  CHECK(scaled.value(0, 0, 0) == -10.0);
  CHECK(scaled.value(2, 3, 1) == 2.0 * 23 - 10.0);

  s.slope = 1.0;
  s.inter = 0.0;  // (1, 0): no scaling, so uint8 stays uint8
  CHECK(load_file(write_nii(dir, "u.nii", nifti_file(s, Bytes(24, 9)))).type == VoxelType::UInt8);

  s.datatype = DT_FLOAT64;
  s.bitpix = 64;
  const Volume wide = load_file(write_nii(dir, "d.nii", nifti_file(s, voxel_bytes(cast_all<double>(ramp(24, -1))))));
  CHECK(wide.type == VoxelType::Float32);
  CHECK(wide.value(1, 0, 0) == 0.0);
  CHECK(wide.value(2, 3, 1) == 22.0);
  s.datatype = DT_INT32;
  s.bitpix = 32;
  const Volume ints = load_file(write_nii(dir, "i.nii", nifti_file(s, voxel_bytes(cast_all<int32_t>(ramp(24, 100000))))));
  CHECK(ints.type == VoxelType::Float32);
  CHECK(ints.value(2, 3, 1) == 100023.0);
}

TEST_CASE("nifti: a truncated file, a bad magic and an unknown datatype are one-line errors", "[nifti]") {
  TempDir dir;
  NiftiSpec s;
  Bytes file = nifti_file(s, Bytes(24, 1));
  file.resize(file.size() - 5);
  CHECK(load_error(write_nii(dir, "t.nii", file)) ==
        dir.file("t.nii") + ": expected 24 bytes of voxel data, found 19 (truncated?)");
  CHECK_THAT(load_error(write_nii(dir, "t.nii.gz", file)), Catch::Contains("cannot read 24 bytes of voxel data"));

  NiftiSpec huge = s;
  huge.dims = {4096, 4096, 1024};  // 16 GiB promised by a file of a few hundred bytes
  CHECK_THAT(load_error(write_nii(dir, "huge.nii.gz", nifti_file(huge, Bytes(24, 1)))),
             Catch::Contains("the header promises 17179869184 bytes of voxel data, more than"));

  Bytes bad = nifti_file(s, Bytes(24, 1));
  std::memcpy(bad.data() + 344, "xyz", 4);
  CHECK(load_error(write_nii(dir, "m.nii", bad)) ==
        dir.file("m.nii") + ": bad magic: not a NIfTI-1 or NIfTI-2 file (ANALYZE 7.5 headers are not read)");
  CHECK_THAT(load_error(write_nii(dir, "e.nii", Bytes(20, 0))), Catch::Contains("not a NIfTI-1 or NIfTI-2 file"));
  CHECK_THAT(load_error(dir.file("missing.nii")), Catch::Contains("no such file"));

  s.datatype = DT_COMPLEX64;
  s.bitpix = 64;
  CHECK_THAT(load_error(write_nii(dir, "c.nii", nifti_file(s, Bytes(24 * 8, 0)))),
             Catch::Contains("datatype COMPLEX64 is not supported"));
}

TEST_CASE("nifti: a 4D series and a rotated sform are refused, a flipped permutation is not", "[nifti]") {
  TempDir dir;
  NiftiSpec s;
  s.dims = {3, 4, 2, 2};
  CHECK_THAT(load_error(write_nii(dir, "4d.nii", nifti_file(s, Bytes(48, 0)))),
             Catch::Contains("a 4D image (axis 4 has 2 entries): dtvr renders one 3D volume"));
  s.dims = {3, 4, 2, 1};  // a time axis of one volume is a 3D volume
  CHECK(load_file(write_nii(dir, "4d1.nii", nifti_file(s, Bytes(24, 0)))).dims == glm::ivec3(3, 4, 2));

  s.sform_code = 1;
  const double c = std::cos(0.3), n = std::sin(0.3);
  const double rotated[3][4] = {{c, -n, 0, 0}, {n, c, 0, 0}, {0, 0, 1, 0}};
  std::memcpy(s.srow, rotated, sizeof(rotated));
  CHECK_THAT(load_error(write_nii(dir, "rot.nii", nifti_file(s, Bytes(24, 0)))),
             Catch::Contains("sform rotates or shears the voxel grid (axis i points along") &&
                 Catch::Contains("axis-aligned grids only"));

  const double permuted[3][4] = {{0, -2, 0, 0}, {1, 0, 0, 0}, {0, 0, -3, 0}};
  std::memcpy(s.srow, permuted, sizeof(permuted));
  CHECK(load_file(write_nii(dir, "perm.nii", nifti_file(s, Bytes(24, 0)))).dims == glm::ivec3(3, 4, 2));
}

TEST_CASE("nifti: a scene names a .nii.gz, and its dims and type must agree with the file", "[nifti]") {
  TempDir dir;
  write_nii(dir, "x.nii.gz", nifti_file(NiftiSpec{}, Bytes(24, 3)));
  const auto scene_with = [&](const std::string& extra) {
    return dtvr::testing::scene_with_volume(nlohmann::json::parse(R"({"file": "x.nii.gz")" + extra + "}"), dir.path.string());
  };
  const Volume v = load_volume(scene_with("").volume);
  CHECK(v.dims == glm::ivec3(3, 4, 2));
  CHECK(v.spacing == glm::dvec3(1.0, 2.0, 3.0));
  CHECK_THROWS_WITH(load_volume(scene_with(R"(, "dims": [3, 4, 3])").volume),
                    Catch::Contains("volume.dims: [3,4,3] disagrees with the file's [3,4,2]"));
  CHECK_THROWS_WITH(load_volume(scene_with(R"(, "type": "uint16")").volume),
                    Catch::Contains("volume.type: uint16 disagrees with the file's uint8"));
}

TEST_CASE("nifti: the Colin27 MRI of mricron-data loads as 181x217x181 uint8 at 1 mm", "[nifti]") {
  REQUIRE(std::filesystem::exists(kColin27));  // install it with cmake/install_deps.sh
  const NiftiHeader h = read_nifti_header(kColin27);
  CHECK(h.version == 1);
  CHECK(h.gzip);
  CHECK(h.datatype_name == "UINT8");
  const Volume v = load_file(kColin27);
  CHECK(v.dims == glm::ivec3(181, 217, 181));
  CHECK(v.type == VoxelType::UInt8);
  CHECK(v.spacing == glm::dvec3(1.0));
  double lo = 0, hi = 0;
  v.min_max(lo, hi);
  CHECK(lo == 0);
  CHECK(hi > 200);  // a T1 head: bright fat and white matter
  CHECK(v.value(90, 108, 90) > 0);  // the middle of the head is not background
}

namespace {

// Every box of `lazy` (left in its file) equals the same box of the whole load.
void require_boxes_of_whole(const Volume& whole, const Volume& lazy) {
  REQUIRE_FALSE(lazy.resident());
  REQUIRE(lazy.source);
  CHECK(lazy.range_lo == whole.range_lo);
  CHECK(lazy.range_hi == whole.range_hi);
  const glm::ivec3 n = whole.dims;
  for (const auto& [lo, dims] : std::vector<std::pair<glm::ivec3, glm::ivec3>>{
           {{0, 0, 0}, n}, {{1, 1, 0}, {n.x - 1, n.y - 2, n.z}}, {n - 1, {1, 1, 1}}, {{0, 0, n.z / 2}, {n.x, n.y, 1}}})
    CHECK(lazy.read_box(lo, dims).bytes == whole.read_box(lo, dims).bytes);
}

Volume load_on_demand(const std::string& path) {
  VolumeDesc d;
  d.file = path;
  VolumeLoading l;
  l.residency = VoxelResidency::OnDemand;
  return load_volume(d, l);
}

}  // namespace

TEST_CASE("nifti: on demand, a .nii and a .nii.gz stay in their file and read as the whole load", "[nifti][on_demand]") {
  TempDir dir;
  const std::vector<int16_t> values = cast_all<int16_t>(ramp(24, -300));
  for (int version : {1, 2})
    for (const char* ext : {".nii", ".nii.gz"}) {
      INFO("NIfTI-" << version << " " << ext);
      NiftiSpec s;
      s.version = version;
      s.datatype = DT_INT16;
      s.bitpix = 16;
      const std::string path = write_nii(dir, "v" + std::to_string(version) + ext, nifti_file(s, voxel_bytes(values)));
      require_boxes_of_whole(load_file(path), load_on_demand(path));
    }
  SECTION("a scaled file becomes float32 in memory: loaded whole") {
    NiftiSpec s;
    s.slope = 2.0;
    const Volume v = load_on_demand(write_nii(dir, "s.nii.gz", nifti_file(s, Bytes(24, 3))));
    CHECK(v.resident());
    CHECK(v.value(1, 1, 1) == 6.0);
  }
  SECTION("the Colin27 MRI (gzip)") {
    REQUIRE(std::filesystem::exists(kColin27));
    require_boxes_of_whole(load_file(kColin27), load_on_demand(kColin27));
  }
}
