// Volumes left in their file (issue #13): load_volume with VoxelResidency::OnDemand keeps
// raw and raw-encoded NRRD voxels in the file behind a VoxelSource, and gzip NRRD keeps
// only the boxes it is told of (GzipFileSource). Every box it reads
// must equal the same box of the whole load, the data range scanned in parts must
// combine to the whole range, a file cut short after it was opened must be a one-line
// error, and the slicer must render such a volume bit for bit as the resident one.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "host/core/error.h"
#include "host/io/gzip_file_source.h"
#include "host/io/volume_io.h"
#include "host/methods/render.h"
#include "host/slicing/distributed_renderer.h"
#include "tests/gzip_bytes.h"
#include "tests/temp_dir.h"
#include "tests/test_scenes.h"

using namespace dtvr;
using Bytes = std::vector<uint8_t>;
using dtvr::testing::TempDir;

namespace {

constexpr int kNx = 37, kNy = 23, kNz = 19;  // odd sizes: no box lines up by chance

void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// kNx*kNy*kNz uint16 voxels: a smooth blob plus noise, zero in the x < 15 part (so that
// bricks there show nothing under a TF transparent at 0), in the given byte order.
Bytes uint16_voxels(bool big_endian) {
  std::mt19937 rng(7);
  Bytes out;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        const double r = std::hypot(i - 24.0, j - 11.0, k - 9.0);
        const uint16_t v = i < 15 ? 0 : uint16_t(40000.0 * std::exp(-r * r / 60.0) + rng() % 500);
        const uint8_t lo = uint8_t(v & 0xff), hi = uint8_t(v >> 8);
        out.push_back(big_endian ? hi : lo);
        out.push_back(big_endian ? lo : hi);
      }
  return out;
}

std::string nrrd_header(const std::string& extra) {
  return "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 37 23 19\nendian: little\nencoding: raw\n" + extra;
}

VolumeDesc raw_desc(const std::string& path, bool big_endian) {
  VolumeDesc d;
  d.file = path;
  d.dims = glm::ivec3(kNx, kNy, kNz);
  d.type = VoxelType::UInt16;
  d.big_endian = big_endian;
  return d;
}

VolumeLoading on_demand() {
  VolumeLoading l;
  l.residency = VoxelResidency::OnDemand;
  return l;
}

// Boxes of every shape the readers treat apart: whole volume, whole slabs, whole rows,
// part rows, single voxels at the corners.
std::vector<std::pair<glm::ivec3, glm::ivec3>> boxes() {
  return {{{0, 0, 0}, {kNx, kNy, kNz}}, {{0, 0, 5}, {kNx, kNy, 3}},  {{0, 4, 2}, {kNx, 7, 5}},
          {{3, 5, 7}, {11, 6, 4}},      {{0, 0, 0}, {1, 1, 1}},      {{kNx - 1, kNy - 1, kNz - 1}, {1, 1, 1}},
          {{kNx - 9, 0, kNz - 2}, {9, kNy, 2}}};
}

void require_same_boxes(const Volume& whole, const Volume& lazy) {
  REQUIRE(whole.resident());
  REQUIRE_FALSE(lazy.resident());
  REQUIRE(lazy.bytes.empty());
  REQUIRE(lazy.source);
  CHECK(lazy.dims == whole.dims);
  CHECK(lazy.type == whole.type);
  CHECK(lazy.range_lo == whole.range_lo);
  CHECK(lazy.range_hi == whole.range_hi);
  for (const auto& [lo, dims] : boxes()) {
    INFO("box at " << lo.x << "," << lo.y << "," << lo.z << " of " << dims.x << "x" << dims.y << "x" << dims.z);
    CHECK(lazy.read_box(lo, dims).bytes == whole.read_box(lo, dims).bytes);
  }
}

}  // namespace

TEST_CASE("a volume left in its file reads every box as the whole load does", "[on_demand]") {
  TempDir tmp;
  SECTION("raw, big endian") {
    const std::string path = tmp.file("v.raw");
    write_file(path, uint16_voxels(true));
    require_same_boxes(load_volume(raw_desc(path, true)), load_volume(raw_desc(path, true), on_demand()));
  }
  SECTION("attached NRRD after a line skip") {
    const std::string path = tmp.file("v.nrrd");
    const std::string text = nrrd_header("line skip: 1\n\nskipped line\n");
    Bytes bytes(text.begin(), text.end());
    const Bytes voxels = uint16_voxels(false);
    bytes.insert(bytes.end(), voxels.begin(), voxels.end());
    write_file(path, bytes);
    VolumeDesc d;
    d.file = path;
    require_same_boxes(load_volume(d), load_volume(d, on_demand()));
  }
  SECTION("detached NHDR, data at the end of the file (byte skip -1)") {
    Bytes data(1000, 0xee);  // a foreign header the data file starts with
    const Bytes voxels = uint16_voxels(false);
    data.insert(data.end(), voxels.begin(), voxels.end());
    write_file(tmp.file("v.dat"), data);
    const std::string text = nrrd_header("data file: v.dat\nbyte skip: -1\n");
    write_file(tmp.file("v.nhdr"), Bytes(text.begin(), text.end()));
    VolumeDesc d;
    d.file = tmp.file("v.nhdr");
    require_same_boxes(load_volume(d), load_volume(d, on_demand()));
  }
}

TEST_CASE("on demand, a file of the wrong size is refused at load as a whole load is", "[on_demand]") {
  TempDir tmp;
  const std::string path = tmp.file("v.raw");
  Bytes bytes = uint16_voxels(false);
  bytes.pop_back();
  write_file(path, bytes);
  REQUIRE_THROWS_WITH(load_volume(raw_desc(path, false), on_demand()),
                      Catch::Contains(path) && Catch::Contains("expected") && !Catch::Contains("\n"));
}

TEST_CASE("formats that cannot be read box by box load whole on demand", "[on_demand]") {
  const Volume v = load_volume([] {
    VolumeDesc d;
    d.procedural = "blobs";
    d.dims = glm::ivec3(16);
    return d;
  }(), on_demand());
  CHECK(v.resident());
  CHECK_FALSE(v.source);
}

TEST_CASE("the data range scanned in parts combines to the range of the whole load", "[on_demand]") {
  TempDir tmp;
  const std::string path = tmp.file("v.raw");
  write_file(path, uint16_voxels(false));
  const Volume whole = load_volume(raw_desc(path, false));
  REQUIRE(whole.range_hi > 30000);
  for (int parts = 1; parts <= 5; ++parts) {
    INFO(parts << " parts");
    std::vector<glm::dvec2> ranges;
    for (int part = 0; part < parts; ++part) {
      VolumeLoading l = on_demand();
      l.part = part;
      l.parts = parts;
      bool partial = false;
      l.range_is_partial = &partial;
      const Volume v = load_volume(raw_desc(path, false), l);
      CHECK(partial == (parts > 1));
      ranges.emplace_back(v.range_lo, v.range_hi);
    }
    Volume combined = load_volume(raw_desc(path, false), on_demand());
    combine_data_range(combined, ranges);
    CHECK(combined.range_lo == whole.range_lo);
    CHECK(combined.range_hi == whole.range_hi);
  }
}

TEST_CASE("the scanned range skips values that are not finite, as Volume::min_max", "[on_demand]") {
  TempDir tmp;
  const std::string path = tmp.file("f.raw");
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<float> values = {nan, -2.5f, inf, 7.0f, -inf, 0.5f, nan, 1.0f};
  Bytes bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  write_file(path, bytes);
  VolumeDesc d;
  d.file = path;
  d.dims = glm::ivec3(2, 2, 2);
  d.type = VoxelType::Float32;
  const Volume v = load_volume(d, on_demand());
  CHECK(v.range_lo == -2.5);
  CHECK(v.range_hi == 7.0);
  // A part with no finite value leaves [inf, -inf]; alone it becomes [0, 0].
  Volume none = v;
  combine_data_range(none, {glm::dvec2(std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity())});
  CHECK(none.range_lo == 0.0);
  CHECK(none.range_hi == 0.0);
}

TEST_CASE("a file cut short after it was opened is a one-line error naming it", "[on_demand]") {
  TempDir tmp;
  const std::string path = tmp.file("v.raw");
  write_file(path, uint16_voxels(false));
  const Volume v = load_volume(raw_desc(path, false), on_demand());
  std::filesystem::resize_file(path, 1000);
  CHECK_NOTHROW(v.read_box({0, 0, 0}, {10, 10, 1}));  // still there
  REQUIRE_THROWS_WITH(v.read_box({0, 0, kNz - 1}, {kNx, kNy, 1}),
                      Catch::Contains(path) && Catch::Contains("truncated") && !Catch::Contains("\n"));
}

TEST_CASE("the slicer renders a volume left in its file bit for bit as the resident one", "[on_demand]") {
  using namespace dtvr::testing;
  TempDir tmp;
  const std::string path = tmp.file("v.raw");
  write_file(path, uint16_voxels(true));
  const Volume whole = load_volume(raw_desc(path, true));
  const Volume lazy = load_volume(raw_desc(path, true), on_demand());
  Scene scene = make_scene(whole, glm::dvec3(0.3, 1, -0.4), glm::dvec3(-0.5, 0.6, 0.7), 40, 32);
  scene.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.02, 1, 1, 1, 0.0}, {0.3, 1, 0.5, 0.2, 0.2},
                                    {1.0, 1, 1, 0.9, 0.5}};  // 0 is transparent: the x < 15 bricks are empty
  for (const glm::ivec3 split : {glm::ivec3(1, 1, 1), glm::ivec3(3, 2, 1), glm::ivec3(2, 1, 3)}) {
    INFO("bricks " << split.x << "x" << split.y << "x" << split.z);
    DistributedOptions o;
    DistributedRenderer from_memory(nullptr, whole, split, o);
    DistributedRenderer from_file(nullptr, lazy, split, o);
    const Image expected = from_memory.render(scene, nullptr);
    CHECK(from_file.render(scene, nullptr).rgba == expected.rgba);
    // Measured at the first frame, from the read that builds each skip grid.
    for (size_t b = 0; b < from_file.bricks().size(); ++b) {
      CHECK(from_file.bricks()[b].value_min == from_memory.bricks()[b].value_min);
      CHECK(from_file.bricks()[b].value_max == from_memory.bricks()[b].value_max);
    }
    if (split.x == 3) CHECK(from_file.bricks()[0].value_max == 0.0);  // the empty third was measured
  }
}

namespace {

// A gzip NRRD of uint16_voxels(false), with `skip` bytes before the voxels in the stream
// ("byte skip"), as `members` concatenated gzip members (pigz writes several).
std::string write_gzip_nrrd(TempDir& tmp, int skip, int members) {
  Bytes data(size_t(skip), 0xab);
  const Bytes voxels = uint16_voxels(false);
  data.insert(data.end(), voxels.begin(), voxels.end());
  const std::string text = "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 37 23 19\nendian: little\nencoding: gzip\n" +
                           std::string("byte skip: ") + std::to_string(skip) + "\n\n";
  Bytes bytes(text.begin(), text.end());
  for (int m = 0; m < members; ++m) {
    const size_t a = data.size() * size_t(m) / size_t(members), b = data.size() * size_t(m + 1) / size_t(members);
    const Bytes z = dtvr::testing::gzip(Bytes(data.begin() + std::ptrdiff_t(a), data.begin() + std::ptrdiff_t(b)));
    bytes.insert(bytes.end(), z.begin(), z.end());
  }
  const std::string path = tmp.file("g" + std::to_string(skip) + "_" + std::to_string(members) + ".nrrd");
  write_file(path, bytes);
  return path;
}

VolumeDesc file_desc(const std::string& path) {
  VolumeDesc d;
  d.file = path;
  return d;
}

const GzipFileSource& gzip_source(const Volume& v) {
  const auto* source = dynamic_cast<const GzipFileSource*>(v.source.get());
  REQUIRE(source);
  return *source;
}

}  // namespace

TEST_CASE("a gzip NRRD on demand reads every box as the whole load does", "[on_demand]") {
  TempDir tmp;
  for (const auto& [skip, members] : {std::pair{0, 1}, std::pair{17, 1}, std::pair{5, 3}}) {
    INFO("byte skip " << skip << ", " << members << " gzip members");
    const std::string path = write_gzip_nrrd(tmp, skip, members);
    const Volume lazy = load_volume(file_desc(path), on_demand());
    CHECK(gzip_source(lazy).decodes() == 1);  // the data range: one pass for every slab
    require_same_boxes(load_volume(file_desc(path)), lazy);  // boxes never told of: a decode each
  }
}

TEST_CASE("a gzip NRRD decodes the boxes it is told of once and serves them from memory", "[on_demand]") {
  TempDir tmp;
  const std::string path = write_gzip_nrrd(tmp, 3, 2);
  const Volume whole = load_volume(file_desc(path));
  const Volume lazy = load_volume(file_desc(path), on_demand());
  const GzipFileSource& source = gzip_source(lazy);
  const int before = source.decodes();
  const std::vector<VoxelRegion> told = {{{0, 0, 0}, {20, 12, 10}}, {{17, 11, 9}, {20, 12, 10}}, {{3, 4, 5}, {2, 2, 2}}};
  source.prefetch(told);
  CHECK(source.decodes() == before + 1);
  CHECK(source.kept_bytes() == (2 * 20 * 12 * 10) * 2);  // the box inside another is not kept apart
  for (const VoxelRegion& r : std::vector<VoxelRegion>{told[0], told[1], told[2], {{18, 12, 10}, {19, 11, 9}}}) {
    INFO("box at " << r.lo.x << "," << r.lo.y << "," << r.lo.z);
    CHECK(lazy.read_box(r.lo, r.dims).bytes == whole.read_box(r.lo, r.dims).bytes);
  }
  CHECK(source.decodes() == before + 1);  // all from memory
  SECTION("a box it was not told of is decoded again, not refused") {
    CHECK(lazy.read_box({10, 0, 0}, {20, 23, 19}).bytes == whole.read_box({10, 0, 0}, {20, 23, 19}).bytes);
    CHECK(source.decodes() == before + 2);
  }
  SECTION("boxes inside those kept are kept without a decode, the others dropped") {
    source.prefetch({{{1, 1, 1}, {10, 10, 8}}});
    CHECK(source.decodes() == before + 1);
    CHECK(source.kept_bytes() == 10 * 10 * 8 * 2);
    CHECK(lazy.read_box({1, 1, 1}, {10, 10, 8}).bytes == whole.read_box({1, 1, 1}, {10, 10, 8}).bytes);
  }
}

TEST_CASE("a gzip NRRD cut short or corrupt on demand is a one-line error naming it", "[on_demand]") {
  TempDir tmp;
  const std::string good = write_gzip_nrrd(tmp, 0, 1);
  Bytes bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::string path = tmp.file("bad.nrrd");
  SECTION("cut short") {
    bytes.resize(bytes.size() - 200);
    write_file(path, bytes);
    REQUIRE_THROWS_WITH(load_volume(file_desc(path), on_demand()),
                        Catch::Contains(path) && Catch::Contains("expected") && !Catch::Contains("\n"));
  }
  SECTION("corrupt in the middle") {
    for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 40; ++i) bytes[i] ^= 0x5a;
    write_file(path, bytes);
    REQUIRE_THROWS_WITH(load_volume(file_desc(path), on_demand()),
                        Catch::Contains(path) && Catch::Contains("gzip") && !Catch::Contains("\n"));
  }
  SECTION("the trailer cut off, found by the box that reads the last voxel") {
    bytes.resize(bytes.size() - 4);
    write_file(path, bytes);
    VolumeDesc d = file_desc(path);
    d.range = glm::dvec2(0, 40000);  // no range scan at load
    const Volume v = load_volume(d, on_demand());
    CHECK_NOTHROW(v.read_box({0, 0, 0}, {4, 4, 4}));
    REQUIRE_THROWS_WITH(gzip_source(v).prefetch({{{0, 0, kNz - 2}, {kNx, kNy, 2}}}),
                        Catch::Contains(path) && Catch::Contains("trailer") && !Catch::Contains("\n"));
  }
}

TEST_CASE("the slicer renders a gzip NRRD on demand bit for bit as the whole load", "[on_demand]") {
  using namespace dtvr::testing;
  TempDir tmp;
  const std::string path = write_gzip_nrrd(tmp, 0, 1);
  const Volume whole = load_volume(file_desc(path));
  Scene scene = make_scene(whole, glm::dvec3(0.3, 1, -0.4), glm::dvec3(-0.5, 0.6, 0.7), 40, 32);
  scene.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.02, 1, 1, 1, 0.0}, {0.3, 1, 0.5, 0.2, 0.2},
                                    {1.0, 1, 1, 0.9, 0.5}};
  for (const glm::ivec3 split : {glm::ivec3(1, 1, 1), glm::ivec3(3, 2, 1), glm::ivec3(2, 1, 3)}) {
    INFO("bricks " << split.x << "x" << split.y << "x" << split.z);
    const Volume lazy = load_volume(file_desc(path), on_demand());
    DistributedOptions o;
    DistributedRenderer from_memory(nullptr, whole, split, o);
    DistributedRenderer from_stream(nullptr, lazy, split, o);
    const Image expected = from_memory.render(scene, nullptr);
    CHECK(from_stream.render(scene, nullptr).rgba == expected.rgba);
    for (size_t b = 0; b < from_stream.bricks().size(); ++b) {
      CHECK(from_stream.bricks()[b].value_min == from_memory.bricks()[b].value_min);
      CHECK(from_stream.bricks()[b].value_max == from_memory.bricks()[b].value_max);
    }
    // The range at load, then the frame's boxes: each rank decodes the stream once.
    CHECK(gzip_source(lazy).decodes() == 2);
    CHECK(from_stream.render(scene, nullptr).rgba == expected.rgba);
    CHECK(gzip_source(lazy).decodes() == 2);
  }
}
