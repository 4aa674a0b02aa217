// Tests of the HDF5 reader (host/io/hdf5_reader.h): files the test writes with the HDF5
// C API (uint8, uint16 stored big-endian, int16, float32 with element_size_um, float64
// and int32 converted to float32, chunked with shuffle and gzip), loaded resident and
// compared voxel by voxel; boxes read as hyperslabs through the VoxelSource (also from
// several threads at once) against the same boxes of the resident load; the one-line
// errors (no such dataset, 2D, a compound type, no volume.dataset, the key on another
// format, a truncated file, a file truncated while open, bytes that are not HDF5); and
// dtvr render of an .h5 scene against the same volume as .raw.
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "host/core/error.h"
#include "host/core/image.h"
#include "host/io/file_bytes.h"
#include "host/io/hdf5_reader.h"
#include "host/io/image_io.h"
#include "host/io/scene_json.h"
#include "host/io/volume_io.h"
#include "tests/error_of.h"
#include "tests/temp_dir.h"
#include "tests/volume_loading.h"

using namespace dtvr;
using dtvr::testing::scene_with_volume;
using dtvr::testing::error_of;
using dtvr::testing::TempDir;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

// One dataset to write: its stored type, shape (C order, slowest first) and options.
struct H5Spec {
  std::string name = "/density";
  hid_t file_type = H5T_STD_U8LE;
  std::vector<hsize_t> shape = {3, 4, 5};  // [nz][ny][nx]
  std::vector<hsize_t> chunk;             // empty: contiguous; else chunked, shuffle + gzip
  std::optional<std::vector<double>> element_size_um;
  bool written = true;  // false: created, never written (HDF5 allocates nothing)
};

void check(bool ok, const char* what) {
  if (!ok) FAIL("HDF5 call failed: " << what);
}

void write_attribute(hid_t ds, const std::vector<double>& values) {
  const hsize_t n = values.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t attr = H5Acreate2(ds, "element_size_um", H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(attr >= 0 && H5Awrite(attr, H5T_NATIVE_DOUBLE, values.data()) >= 0, "attribute");
  H5Aclose(attr);
  H5Sclose(space);
}

// Adds the dataset to the open file, written from `data` of memory type `memory_type`.
void add_dataset(hid_t file, const H5Spec& s, hid_t memory_type, const void* data) {
  const hid_t space = H5Screate_simple(int(s.shape.size()), s.shape.data(), nullptr);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);  // "/sim/density" makes "/sim"
  if (!s.chunk.empty()) {
    check(H5Pset_chunk(dcpl, int(s.chunk.size()), s.chunk.data()) >= 0, "chunk");
    H5Pset_shuffle(dcpl);
    check(H5Pset_deflate(dcpl, 6) >= 0, "deflate");
  }
  const hid_t ds = H5Dcreate2(file, s.name.c_str(), s.file_type, space, lcpl, dcpl, H5P_DEFAULT);
  check(ds >= 0, "create dataset");
  if (s.written) check(H5Dwrite(ds, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, "write");
  if (s.element_size_um) write_attribute(ds, *s.element_size_um);
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Pclose(lcpl);
  H5Sclose(space);
}

template <typename T>
void write_h5(const std::string& path, const H5Spec& s, hid_t memory_type, const std::vector<T>& data) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  check(file >= 0, "create file");
  add_dataset(file, s, memory_type, data.data());
  H5Fclose(file);
}

size_t product(const std::vector<hsize_t>& shape) {
  size_t n = 1;
  for (hsize_t d : shape) n *= size_t(d);
  return n;
}

// Voxel values that differ everywhere, C order (x fastest): f(index).
template <typename T>
std::vector<T> voxels(const std::vector<hsize_t>& shape, const std::function<T(size_t)>& f) {
  std::vector<T> v(product(shape));
  for (size_t i = 0; i < v.size(); ++i) v[i] = f(i);
  return v;
}

glm::dvec2 whole_range(const Volume& v) {
  double lo = 0, hi = 0;
  v.min_max(lo, hi);
  return {lo, hi};
}

Volume load_h5(const std::string& path, const std::string& dataset = "/density") {
  VolumeDesc d;
  d.file = path;
  d.dataset = dataset;
  return load_volume(d);
}

// Every voxel of `v` equals data[(k * ny + j) * nx + i]: HDF5's C order is dtvr's x fastest.
template <typename T>
void check_voxels(const Volume& v, const std::vector<T>& data) {
  REQUIRE(v.resident());
  size_t wrong = 0;
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i)
        if (v.value(i, j, k) != double(data[(size_t(k) * v.dims.y + j) * v.dims.x + i])) ++wrong;
  CHECK(wrong == 0);
}

// The bytes HDF5 stores for the dataset (compressed chunks, if it is compressed).
uint64_t stored_bytes(const std::string& path, const std::string& dataset) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(file, dataset.c_str(), H5P_DEFAULT);
  const uint64_t bytes = H5Dget_storage_size(ds);
  H5Dclose(ds);
  H5Fclose(file);
  return bytes;
}

// Writes `data` as the dataset of `s` to `path`, loads it through load_volume and checks
// its type and every voxel.
template <typename T>
Volume write_and_load(const std::string& path, const H5Spec& s, hid_t memory_type, const std::vector<T>& data,
                      VoxelType type) {
  write_h5(path, s, memory_type, data);
  Volume v = load_h5(path);
  CHECK(v.type == type);
  check_voxels(v, data);
  return v;
}

void truncate_to_half(const std::string& path) { fs::resize_file(path, fs::file_size(path) / 2); }

}  // namespace

TEST_CASE("hdf5: uint8 dataset of shape [nz][ny][nx] loads as dims (nx, ny, nz)", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.name = "/sim/density";  // in a group
  const auto data = voxels<uint8_t>(s.shape, [](size_t i) { return uint8_t(i * 7 % 251); });
  write_h5(dir.file("a.h5"), s, H5T_NATIVE_UINT8, data);
  const Volume v = load_h5(dir.file("a.h5"), "/sim/density");
  CHECK(v.dims == glm::ivec3(5, 4, 3));
  CHECK(v.type == VoxelType::UInt8);
  CHECK(v.spacing == glm::dvec3(1.0));
  CHECK(v.range_hi == 255.0);  // SPEC §1: uint8 maps its whole range
  check_voxels(v, data);
}

TEST_CASE("hdf5: uint16 stored big-endian and int16 are kept, in host byte order", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.shape = {2, 3, 6};
  SECTION("uint16 big-endian") {
    s.file_type = H5T_STD_U16BE;
    const auto data = voxels<uint16_t>(s.shape, [](size_t i) { return uint16_t(65535 - i * 1031); });
    write_and_load(dir.file("b.hdf5"), s, H5T_NATIVE_UINT16, data, VoxelType::UInt16);
  }
  SECTION("int16 big-endian") {
    s.file_type = H5T_STD_I16BE;
    const auto data = voxels<int16_t>(s.shape, [](size_t i) { return int16_t(int(i) * 997 - 18000); });
    write_and_load(dir.file("c.H5"), s, H5T_NATIVE_INT16, data, VoxelType::Int16);
  }
}

TEST_CASE("hdf5: float32 with element_size_um, and float64 and int32 become float32", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.shape = {4, 2, 3};
  SECTION("float32, spacing from element_size_um in C order") {
    s.file_type = H5T_IEEE_F32BE;
    s.element_size_um = std::vector<double>{3.0, 2.0, 0.5};  // [sz, sy, sx]
    const auto data = voxels<float>(s.shape, [](size_t i) { return float(i) * 0.25f - 2.0f; });
    const Volume v = write_and_load(dir.file("f.h5"), s, H5T_NATIVE_FLOAT, data, VoxelType::Float32);
    CHECK(v.spacing == glm::dvec3(0.5, 2.0, 3.0));
    CHECK(v.range_lo == -2.0);  // the data's min and max
    CHECK(v.range_hi == 3.75);
  }
  SECTION("the scene's spacing overrides element_size_um") {
    s.element_size_um = std::vector<double>{3.0, 2.0, 0.5};
    write_h5(dir.file("f.h5"), s, H5T_NATIVE_UINT8, std::vector<uint8_t>(product(s.shape), 1));
    VolumeDesc d;
    d.file = dir.file("f.h5");
    d.dataset = "/density";
    d.spacing = glm::dvec3(1.0, 1.5, 2.0);
    CHECK(load_volume(d).spacing == glm::dvec3(1.0, 1.5, 2.0));
  }
  SECTION("float64") {
    s.file_type = H5T_IEEE_F64LE;
    const auto data = voxels<double>(s.shape, [](size_t i) { return double(i) / 8.0; });  // exact in float
    write_and_load(dir.file("d.h5"), s, H5T_NATIVE_DOUBLE, data, VoxelType::Float32);
  }
  SECTION("int32") {
    s.file_type = H5T_STD_I32BE;
    const auto data = voxels<int32_t>(s.shape, [](size_t i) { return int32_t(i) * 1000 - 70000; });
    write_and_load(dir.file("i.h5"), s, H5T_NATIVE_INT32, data, VoxelType::Float32);
  }
  SECTION("element_size_um of 2 numbers is an error naming it") {
    s.element_size_um = std::vector<double>{1.0, 2.0};
    write_h5(dir.file("e.h5"), s, H5T_NATIVE_UINT8, std::vector<uint8_t>(product(s.shape), 1));
    CHECK(error_of([&] { load_h5(dir.file("e.h5")); }) ==
          dir.file("e.h5") + ": attribute element_size_um: expected 3 numbers [sz, sy, sx]");
  }
}

TEST_CASE("hdf5: chunked gzip dataset with partial edge chunks loads every voxel", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.file_type = H5T_STD_U16LE;
  s.shape = {11, 13, 17};
  s.chunk = {4, 5, 6};
  const auto data = voxels<uint16_t>(s.shape, [](size_t i) { return uint16_t(i); });
  write_h5(dir.file("z.h5"), s, H5T_NATIVE_UINT16, data);
  CHECK(stored_bytes(dir.file("z.h5"), "/density") < data.size() * 2);  // really compressed
  const Volume v = load_h5(dir.file("z.h5"));
  CHECK(v.dims == glm::ivec3(17, 13, 11));
  check_voxels(v, data);
}

TEST_CASE("hdf5: open_hdf5 reads boxes as hyperslabs equal to the resident load", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.file_type = H5T_STD_I16BE;
  s.shape = {11, 13, 17};
  s.element_size_um = std::vector<double>{2.0, 1.0, 1.0};
  const bool chunked = GENERATE(false, true);
  if (chunked) s.chunk = {4, 5, 6};
  const auto data = voxels<int16_t>(s.shape, [](size_t i) { return int16_t(int(i % 3001) - 1500); });
  write_h5(dir.file("s.h5"), s, H5T_NATIVE_INT16, data);
  const Volume whole = load_hdf5(dir.file("s.h5"), "/density");
  const Volume lazy = open_hdf5(dir.file("s.h5"), "/density");
  CHECK(lazy.bytes.empty());
  REQUIRE(lazy.source);
  CHECK(lazy.source->name() == dir.file("s.h5"));
  CHECK(lazy.dims == whole.dims);
  CHECK(lazy.type == VoxelType::Int16);
  CHECK(lazy.spacing == glm::dvec3(1.0, 1.0, 2.0));
  const std::vector<std::pair<glm::ivec3, glm::ivec3>> boxes = {
      {{0, 0, 0}, {17, 13, 11}}, {{3, 2, 1}, {5, 7, 4}}, {{16, 12, 10}, {1, 1, 1}}, {{0, 5, 9}, {17, 1, 2}}};
  for (const auto& [lo, dims] : boxes) {
    INFO("box " << lo.x << "," << lo.y << "," << lo.z << " + " << dims.x << "," << dims.y << "," << dims.z);
    CHECK(lazy.read_box(lo, dims).bytes == whole.read_box(lo, dims).bytes);
  }
#if !defined(__SANITIZE_ADDRESS__)
  // One thread a device reads at once (VoxelSource promises that), each box a child
  // process forked while the other threads allocate. Not under AddressSanitizer: gcc 12's
  // ASan allocator is not fork-safe (a child can block forever on an allocator lock that
  // another thread held at the fork; seen here, docs/reliability.md), glibc's malloc is.
  std::vector<std::string> result(8, "not run");
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      const glm::ivec3 lo(t % 4, t % 3, t % 5), dims(9, 8, 6);
      result[size_t(t)] = error_of([&] {
        for (int r = 0; r < 20; ++r)
          if (lazy.read_box(lo, dims).bytes != whole.read_box(lo, dims).bytes) throw Error("voxels differ");
      });
    });
  for (auto& th : threads) th.join();
  CHECK(result == std::vector<std::string>(8, "(no error)"));
#endif
  CHECK(error_of([&] { lazy.source->read_box({10, 0, 0}, {8, 1, 1}, std::vector<uint8_t>(16).data()); })
            .find("lies outside the volume") != std::string::npos);
  // What the slicer's ranks load: the scene's volume left in the file, range from a scan.
  VolumeDesc d;
  d.file = dir.file("s.h5");
  d.dataset = "/density";
  VolumeLoading on_demand;
  on_demand.residency = VoxelResidency::OnDemand;
  const Volume loaded = load_volume(d, on_demand);
  CHECK_FALSE(loaded.resident());
  CHECK(loaded.range_lo == whole_range(whole).x);
  CHECK(loaded.range_hi == whole_range(whole).y);
  CHECK(loaded.read_box({3, 2, 1}, {5, 7, 4}).bytes == whole.read_box({3, 2, 1}, {5, 7, 4}).bytes);
}

TEST_CASE("hdf5: bad files are one-line errors naming the file", "[hdf5]") {
  TempDir dir;
  const std::string path = dir.file("bad.h5");
  std::string expected;  // the whole message, or its start when HDF5 adds its reason
  bool whole = true;
  std::string dataset = "/density";
  H5Spec s;
  const std::vector<uint8_t> data(product(s.shape), 9);
  SECTION("no such dataset: the message lists the file's datasets") {
    write_h5(path, s, H5T_NATIVE_UINT8, data);
    s.name = "/sim/temperature";
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    add_dataset(file, s, H5T_NATIVE_UINT8, data.data());
    H5Fclose(file);
    dataset = "/densty";
    expected = path + ": no dataset '/densty' (the file's datasets: /density, /sim/temperature)";
  }
  SECTION("a 2D dataset") {
    s.shape = {4, 5};
    write_h5(path, s, H5T_NATIVE_UINT8, std::vector<uint8_t>(20, 1));
    expected = path + ": dataset '/density': 2D, dims [4,5] (dtvr reads a 3D dataset)";
  }
  SECTION("a compound type") {
    s.file_type = H5Tcreate(H5T_COMPOUND, 2);
    H5Tinsert(s.file_type, "a", 0, H5T_NATIVE_UINT8);
    H5Tinsert(s.file_type, "b", 1, H5T_NATIVE_UINT8);
    write_h5(path, s, s.file_type, std::vector<uint16_t>(data.size(), 1));
    H5Tclose(s.file_type);
    expected = path + ": dataset '/density': type compound is not supported (a dataset of integers or floats is)";
  }
  SECTION("dims beyond 2^34 voxels, in a small file") {
    s.shape = {4096, 4096, 4096};
    s.written = false;
    write_h5(path, s, H5T_NATIVE_UINT8, data);
    expected = path + ": dataset '/density': (x, y, z) dims [4096,4096,4096] give more than the 2^34 voxels supported";
  }
  SECTION("8 GiB of voxels never written, contiguous or chunked with gzip") {
    s.shape = {2048, 2048, 2048};
    s.written = false;
    if (GENERATE(false, true)) s.chunk = {64, 64, 64};
    write_h5(path, s, H5T_NATIVE_UINT8, data);
    CHECK(fs::file_size(path) < 100000);
    expected = path + ": dataset '/density': no voxels stored (the dataset was never written)";
  }
  SECTION("a truncated file") {
    s.shape = {20, 20, 20};
    write_h5(path, s, H5T_NATIVE_UINT8, std::vector<uint8_t>(8000, 3));
    truncate_to_half(path);
    expected = path + ": cannot open as HDF5 (truncated file";
    whole = false;
  }
  SECTION("bytes that are not HDF5") {
    std::ofstream(path) << "this is not an HDF5 file\n";
    expected = path + ": not an HDF5 file (no HDF5 signature)";
  }
  SECTION("an empty file") {
    std::ofstream{path};
    expected = path + ": not an HDF5 file (no HDF5 signature)";
  }
  SECTION("no such file") {
    expected = path + ": ";
    whole = false;
  }
  const std::string message = error_of([&] { load_h5(path, dataset); });
  INFO(message);
  CHECK(message.find('\n') == std::string::npos);
  if (whole)
    CHECK(message == expected);
  else
    CHECK(message.rfind(expected, 0) == 0);
  CHECK(error_of([&] { open_hdf5(path, dataset); }) == message);
}

// What tests/fuzz found: a chunk dimension corrupted past the dataset's makes Debian's
// libhdf5 1.10.8 read past its own buffer; the reader refuses such a layout first.
TEST_CASE("hdf5: a corrupt chunk size larger than the dataset is refused", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.file_type = H5T_STD_U16LE;
  s.shape = {11, 13, 17};
  s.chunk = {3, 7, 11};
  const std::string path = dir.file("c.h5");
  write_h5(path, s, H5T_NATIVE_UINT16, std::vector<uint16_t>(product(s.shape), 7));
  // The layout message holds the chunk dims and the element size as 32-bit integers.
  std::vector<char> bytes((std::istreambuf_iterator<char>(std::ifstream(path, std::ios::binary).rdbuf())),
                          std::istreambuf_iterator<char>());
  const std::string pattern("\x03\0\0\0\x07\0\0\0\x0b\0\0\0\x02\0\0\0", 16);
  const auto at = std::search(bytes.begin(), bytes.end(), pattern.begin(), pattern.end());
  REQUIRE(at != bytes.end());
  at[2] = 9;  // chunk z: 3 -> 0x90003
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
  CHECK(error_of([&] { load_h5(path); }) ==
        path + ": dataset '/density': chunk [589827,7,11] larger than the dataset [11,13,17] (corrupt file?)");
  CHECK(error_of([&] { open_hdf5(path, "/density"); }).find("chunk [589827,7,11]") != std::string::npos);
}

TEST_CASE("hdf5: voxels beyond the machine's memory are refused before allocating", "[hdf5]") {
  CHECK(error_of([] { check_fits_memory("big.h5", uint64_t(1) << 62); })
            .rfind("big.h5: its voxels need 4611686018427387904 bytes, more than this machine's ", 0) == 0);
  CHECK(error_of([] { check_fits_memory("small.h5", 1 << 20); }) == "(no error)");
}

TEST_CASE("hdf5: a file truncated after open_hdf5 is an error on read, not zeros", "[hdf5]") {
  TempDir dir;
  H5Spec s;
  s.shape = {20, 20, 20};
  write_h5(dir.file("t.h5"), s, H5T_NATIVE_UINT8, std::vector<uint8_t>(8000, 3));
  const Volume v = open_hdf5(dir.file("t.h5"), "/density");
  CHECK(v.read_box({0, 0, 0}, {20, 20, 20}).bytes == std::vector<uint8_t>(8000, 3));
  truncate_to_half(dir.file("t.h5"));
  CHECK(error_of([&] { v.read_box({0, 0, 19}, {20, 20, 1}); }) ==
        dir.file("t.h5") + ": the file changed since it was opened (truncated?)");
}

TEST_CASE("hdf5: volume.dataset is required for HDF5 files and refused elsewhere", "[hdf5][scene]") {
  TempDir dir;
  H5Spec s;
  write_h5(dir.file("a.h5"), s, H5T_NATIVE_UINT8, std::vector<uint8_t>(product(s.shape), 1));
  const std::string base = dir.path.string();
  const auto parse_error = [&](const json& volume) {
    return error_of([&] { scene_with_volume(volume, base); });
  };
  const Scene ok = scene_with_volume({{"file", "a.h5"}, {"dataset", "/density"}}, base);
  CHECK(ok.volume.dataset == "/density");
  CHECK(load_volume(ok.volume).dims == glm::ivec3(5, 4, 3));
  // The viewer writes the scene back; the key survives the round trip.
  CHECK(parse_scene(json::parse(scene_to_json(ok).dump()), "/elsewhere").volume.dataset == "/density");

  const Scene missing = scene_with_volume({{"file", "a.h5"}}, base);
  CHECK(error_of([&] { load_volume(missing.volume); }) ==
        "volume.dataset: required for an HDF5 file, e.g. \"/density\" (" + dir.file("a.h5") + ")");
  CHECK(parse_error({{"file", "a.raw"}, {"dataset", "/density"}}) ==
        "volume.dataset: only for an HDF5 file (.h5, .hdf5), not " + dir.file("a.raw"));
  CHECK(parse_error({{"procedural", "sphere"}, {"dims", {8, 8, 8}}, {"dataset", "/d"}}) ==
        "volume.dataset: not allowed with procedural");
  CHECK(parse_error({{"file", "a.h5"}, {"dataset", ""}}) == "volume.dataset: must not be empty");
  CHECK(parse_error({{"file", "a.h5"}, {"dataset", 3}}).rfind("volume.dataset: ", 0) == 0);
  // The scene may restate dims and type, which must agree with the dataset's.
  CHECK(error_of([&] {
          load_volume(scene_with_volume({{"file", "a.h5"}, {"dataset", "/density"}, {"dims", {3, 4, 5}}}, base).volume);
        }) == "volume.dims: [3,4,5] disagrees with the file's [5,4,3] (" + dir.file("a.h5") + ")");
}

namespace {

// A 24^3 uint8 ball with a soft edge, C order.
std::vector<uint8_t> ball(int n) {
  std::vector<uint8_t> v(size_t(n) * n * n);
  const double c = 0.5 * (n - 1);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double d = std::sqrt((x - c) * (x - c) + (y - c) * 0.8 * (y - c) + (z - c) * 1.3 * (z - c));
        v[(size_t(z) * n + y) * n + x] = uint8_t(std::clamp(250.0 - 25.0 * d, 0.0, 250.0));
      }
  return v;
}

json render_scene(const json& volume) {
  return json{{"volume", volume},
              {"transfer_function", {{"points", {{0.0, 0, 0, 0, 0}, {0.5, 1, 0.8, 0.6, 0.3}, {1.0, 1, 1, 1, 0.6}}}}},
              {"camera", {{"projection", "perspective"}, {"eye", {20, -70, 30}}, {"target", {0, 0, 0}},
                          {"up", {0, 0, 1}}, {"fov_y_deg", 30}}},
              {"light", {{"direction", {0.3, -0.5, 0.8}}, {"ambient", 0.1}}},
              {"image", {{"width", 32}, {"height", 32}, {"background", {0, 0, 0, 1}}}},
              {"quality", {{"slice_spacing", 1.0}, {"light_resolution", 64}}}};
}

// dtvr render in `dir` (after `launcher`, e.g. mpirun); stderr to err.txt. Returns the exit status.
int render(const fs::path& dir, const std::string& scene, const std::string& out, const std::string& launcher = "") {
  const std::string cmd = "cd '" + dir.string() + "' && " + launcher + " '" + DTVR_BINARY + "' render --scene " + scene +
                          " --out " + out + " >out.txt 2>err.txt";
  return std::system(cmd.c_str());
}

// The largest difference of any channel of any pixel of two 32x32 images.
float max_difference(const std::string& path_a, const std::string& path_b) {
  const Image a = read_exr(path_a), b = read_exr(path_b);
  REQUIRE(a.width == 32);
  REQUIRE(b.width == 32);
  float most = 0.0f;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 4; ++c) most = std::max(most, std::abs(a.pixel(x, y)[c] - b.pixel(x, y)[c]));
  return most;
}

std::vector<std::string> lines_of(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST_CASE("hdf5: dtvr render of an .h5 scene equals the same volume as .raw on 1 and 2 ranks", "[hdf5][cli][mpi]") {
  TempDir dir;
  const int n = 24;
  const std::vector<uint8_t> voxels = ball(n);
  H5Spec s;
  s.shape = {hsize_t(n), hsize_t(n), hsize_t(n)};
  s.chunk = {8, 8, 8};
  write_h5(dir.file("ball.h5"), s, H5T_NATIVE_UINT8, voxels);
  std::ofstream(dir.file("ball.raw"), std::ios::binary)
      .write(reinterpret_cast<const char*>(voxels.data()), std::streamsize(voxels.size()));
  std::ofstream(dir.file("h5.json")) << render_scene({{"file", "ball.h5"}, {"dataset", "/density"}}).dump();
  std::ofstream(dir.file("raw.json")) << render_scene({{"file", "ball.raw"}, {"dims", {n, n, n}}, {"type", "uint8"}}).dump();
  REQUIRE(render(dir.path, "h5.json", "h5.exr") == 0);
  REQUIRE(render(dir.path, "raw.json", "raw.exr") == 0);
  const Image a = read_exr(dir.file("h5.exr"));
  float max_alpha = 0.0f;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) max_alpha = std::max(max_alpha, a.pixel(x, y)[3]);
  CHECK(max_alpha > 0.05f);  // the ball shows
  CHECK(max_difference(dir.file("h5.exr"), dir.file("raw.exr")) == 0.0f);

  // Under mpirun -np 2 each rank reads its brick through open_hdf5, a child process per
  // read after MPI_Init: the image equals the .raw volume's on 2 ranks, and nothing, no
  // warning of Open MPI's about fork(), is printed.
  const std::string mpi = std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 POCL_MAX_PTHREAD_COUNT=1 '") +
                          DTVR_MPIEXEC + "' -np 2 --oversubscribe";
  REQUIRE(render(dir.path, "raw.json", "raw_np2.exr", mpi) == 0);
  REQUIRE(render(dir.path, "h5.json", "h5_np2.exr", mpi) == 0);
  CHECK(lines_of(dir.path / "err.txt").empty());
  CHECK(max_difference(dir.file("h5_np2.exr"), dir.file("raw_np2.exr")) == 0.0f);

  // A bad dataset: one error line, non-zero exit, no image.
  std::ofstream(dir.file("bad.json")) << render_scene({{"file", "ball.h5"}, {"dataset", "/nope"}}).dump();
  CHECK(render(dir.path, "bad.json", "bad.exr") != 0);
  CHECK(!fs::exists(dir.file("bad.exr")));
  const std::vector<std::string> err = lines_of(dir.path / "err.txt");
  REQUIRE(err.size() == 1);
  CHECK(err[0].rfind("dtvr: error: ", 0) == 0);
  CHECK(err[0].find("no dataset '/nope' (the file's datasets: /density)") != std::string::npos);
}

// Every input on which libhdf5 1.10.8 crashed or misbehaved in the fuzz campaign of issue #14
// (tests/fuzz/hdf5_crashes/, fuzz_hdf5.cpp's layout: a mode byte, then the file; 3 of
// them SIGSEGV in libhdf5 in a release build, the rest are allocations of up to 2^60
// bytes that only the sanitizers stop). Each must be one dtvr::Error line naming the
// file, through load_hdf5 and through open_hdf5 and a box, never a crash of this process.
TEST_CASE("hdf5: every input that crashed libhdf5 under the fuzzer is one error line", "[hdf5][fuzz]") {
  TempDir dir;
  const std::string path = dir.file("v.h5");
  size_t inputs = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(DTVR_SOURCE_DIR) / "tests/fuzz/hdf5_crashes")) {
    const std::vector<uint8_t> bytes = read_bytes(entry.path().string(), 0, fs::file_size(entry.path()));
    REQUIRE(bytes.size() > 1);
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()) + 1, std::streamsize(bytes.size() - 1));
    INFO(entry.path().filename().string());
    for (const std::string& message :
         {error_of([&] { load_hdf5(path, "/density"); }),
          error_of([&] { open_hdf5(path, "/density").read_box({0, 0, 0}, {1, 1, 1}); })}) {
      INFO(message);
      CHECK(message.rfind(path + ": ", 0) == 0);
      CHECK(message.find('\n') == std::string::npos);
    }
    ++inputs;
  }
  CHECK(inputs >= 10);
}
