// dtvr-hdf5-isolation-bench: what reading HDF5 in a child process (host/io/isolated_read.h)
// costs against reading it in this process, as before issue #14. Writes a 256^3 uint16
// volume twice, contiguous and chunked 64^3 with shuffle and gzip, then times, interleaved
// and repeated, the whole volume (load_hdf5 against Hdf5Dataset::read in this process)
// and the 8 bricks of 128^3 a rank reads (open_hdf5's source against one in-process
// dataset reading 8 hyperslabs, the old source), and 20 one-voxel boxes (what one call
// costs: open_hdf5 and 20 reads are 21 children). Prints JSON: medians in ms and ratios.
// Usage: dtvr-hdf5-isolation-bench [--reps N] [--dir FOLDER] [--n EDGE]
#include <hdf5.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/median.h"
#include "host/io/hdf5_dataset.h"
#include "host/io/hdf5_reader.h"

namespace {

namespace fs = std::filesystem;

void write_volume(const std::string& path, int n, bool chunked) {
  const hsize_t shape[3] = {hsize_t(n), hsize_t(n), hsize_t(n)}, chunk[3] = {64, 64, 64};
  std::vector<uint16_t> v(size_t(n) * n * n);
  for (size_t i = 0; i < v.size(); ++i) v[i] = uint16_t((i % 4093) * (i / 65536 % 7 + 1));  // compressible, not trivially
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Screate_simple(3, shape, nullptr), dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (chunked) {
    H5Pset_chunk(dcpl, 3, chunk);
    H5Pset_shuffle(dcpl);
    H5Pset_deflate(dcpl, 4);
  }
  const hid_t ds = H5Dcreate2(file, "/density", H5T_STD_U16LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  H5Dwrite(ds, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(file);
}

double ms(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<glm::ivec3> brick_corners(int n) {
  std::vector<glm::ivec3> corners;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) corners.push_back(glm::ivec3(x, y, z) * (n / 2));
  return corners;
}

// The four ways to read one file, each a function that reads it all once.
std::map<std::string, std::function<void()>> cases(const std::string& path, int n) {
  const glm::ivec3 brick(n / 2);
  std::map<std::string, std::function<void()>> c;
  c["whole_in_process"] = [=] {
    const dtvr::Hdf5Dataset d(path, "/density");
    const dtvr::Volume h = d.header();
    std::vector<uint8_t> bytes(h.voxel_count() * 2);
    d.read(glm::ivec3(0), h.dims, h.type, bytes.data());
  };
  c["whole_isolated"] = [=] { dtvr::load_hdf5(path, "/density"); };
  c["bricks_in_process"] = [=] {
    const dtvr::Hdf5Dataset d(path, "/density");
    std::vector<uint8_t> bytes(size_t(brick.x) * brick.y * brick.z * 2);
    for (const glm::ivec3& lo : brick_corners(n)) d.read(lo, brick, dtvr::VoxelType::UInt16, bytes.data());
  };
  c["bricks_isolated"] = [=] {
    const dtvr::Volume v = dtvr::open_hdf5(path, "/density");
    std::vector<uint8_t> bytes(size_t(brick.x) * brick.y * brick.z * 2);
    for (const glm::ivec3& lo : brick_corners(n)) v.source->read_box(lo, brick, bytes.data());
  };
  // The cost of one call alone: 20 boxes of one voxel.
  c["voxel20_in_process"] = [=] {
    const dtvr::Hdf5Dataset d(path, "/density");
    uint8_t v[2];
    for (int i = 0; i < 20; ++i) d.read(glm::ivec3(i), glm::ivec3(1), dtvr::VoxelType::UInt16, v);
  };
  c["voxel20_isolated"] = [=] {
    const dtvr::Volume v = dtvr::open_hdf5(path, "/density");
    uint8_t out[2];
    for (int i = 0; i < 20; ++i) v.source->read_box(glm::ivec3(i), glm::ivec3(1), out);
  };
  return c;
}

nlohmann::json run_file(const std::string& path, int n, int reps) {
  std::map<std::string, std::vector<double>> times;
  const auto c = cases(path, n);
  for (const auto& [name, f] : c) f();  // warm the page cache
  for (int r = 0; r < reps; ++r)
    for (const auto& [name, f] : c) times[name].push_back(ms(f));
  nlohmann::json out;
  for (const auto& [name, t] : times) out["median_ms"][name] = dtvr::median(t);
  out["ratio_whole"] = out["median_ms"]["whole_isolated"].get<double>() / out["median_ms"]["whole_in_process"].get<double>();
  out["ratio_bricks"] = out["median_ms"]["bricks_isolated"].get<double>() / out["median_ms"]["bricks_in_process"].get<double>();
  out["ms_per_isolated_call"] = (out["median_ms"]["voxel20_isolated"].get<double>() -
                                 out["median_ms"]["voxel20_in_process"].get<double>()) / 21.0;
  out["file_bytes"] = fs::file_size(path);
  return out;
}

// The 1-minute load average: the machine is shared, so each result says what ran beside it.
double load_average() {
  std::ifstream in("/proc/loadavg");
  double load = -1.0;
  in >> load;
  return load;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 7, n = 256;
  std::string dir = fs::temp_directory_path().string();
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--reps")) reps = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
    if (!std::strcmp(argv[i], "--n")) n = std::atoi(argv[i + 1]);
  }
  nlohmann::json out{{"edge", n}, {"type", "uint16"}, {"reps", reps}, {"bricks", 8}};
  const double load_before = load_average();
  for (const bool chunked : {false, true}) {
    const std::string path = dir + (chunked ? "/dtvr_bench_chunked_gzip.h5" : "/dtvr_bench_contiguous.h5");
    write_volume(path, n, chunked);
    out[chunked ? "chunked_gzip_shuffle_64" : "contiguous"] = run_file(path, n, reps);
    fs::remove(path);
  }
  char load[64];
  std::snprintf(load, sizeof load, "%.1f-%.1f", load_before, load_average());
  out["load"] = load;
  std::cout << out.dump(2) << "\n";
  return 0;
}
