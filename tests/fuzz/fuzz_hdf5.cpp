// Fuzz target: the HDF5 reader (host/io/hdf5_reader.h) on a file written to a temporary
// folder, dataset "/density" (the seeds' name, corpus/fuzz_hdf5, from make_hdf5_seeds).
//   byte 0, bit 0 clear: load_hdf5, every voxel in memory
//           bit 0 set:   open_hdf5, then two boxes through its VoxelSource (the first
//                        corner of up to 32^3 voxels and the last voxel), as ranks read bricks
//   the rest: the file
// A rejection must be a dtvr::Error. An accepted volume must hold exactly
// dims.x * dims.y * dims.z voxels, and a box exactly its own.
// libhdf5 runs in a child process per open and per read (host/io/isolated_read.h): what
// it does wrong there (a crash, a sanitizer report, a huge allocation) is a dtvr::Error
// here, and this process, whose code the sanitizers check, must stay clean. The child's
// time without progress is cut to 5 s, under libFuzzer's -timeout of 10.
// libFuzzer sees no coverage from the child, so a campaign that explores the checks of
// host/io/hdf5_dataset.cpp sets DTVR_FUZZ_HDF5_IN_PROCESS: the dataset is then read in
// this process, as before issue #14, and libhdf5's own crashes stop the run (use
// -fork=1 -ignore_crashes=1; docs/reliability.md).

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "host/core/error.h"
#include "host/core/volume.h"
#include "host/io/hdf5_dataset.h"
#include "host/io/hdf5_reader.h"
#include "host/io/isolated_read.h"
#include "tests/fuzz/fuzz_folder.h"

namespace fs = std::filesystem;

namespace {

std::string write_file(const uint8_t* data, size_t size) {
  static const dtvr::fuzz::ProcessFolder dir("dtvr_fuzz_hdf5");
  const std::string path = (dir.path / "v.h5").string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

double exact_voxels(const glm::ivec3& d) { return double(d.x) * double(d.y) * double(d.z); }

void check_box(const dtvr::Volume& v, const glm::ivec3& lo, const glm::ivec3& dims) {
  const dtvr::VoxelBox box = v.read_box(lo, dims);
  if (double(box.bytes.size()) != exact_voxels(dims) * double(dtvr::voxel_type_size(v.type))) std::abort();
}

// The child's side in this process: header, then up to 2^20 voxels.
void load_in_process(const std::string& path) {
  const dtvr::Hdf5Dataset d(path, "/density");
  const dtvr::Volume h = d.header();
  const glm::ivec3 box = glm::min(h.dims, glm::ivec3(128, 128, 64));
  std::vector<uint8_t> bytes(size_t(box.x) * box.y * box.z * dtvr::voxel_type_size(h.type));
  d.read(glm::ivec3(0), box, h.type, bytes.data());
}

void load(const std::string& path, bool boxes) {
  static const bool in_process = std::getenv("DTVR_FUZZ_HDF5_IN_PROCESS") != nullptr;
  if (in_process) return load_in_process(path);
  if (!boxes) {
    const dtvr::Volume v = dtvr::load_hdf5(path, "/density");
    if (double(v.bytes.size()) != exact_voxels(v.dims) * double(dtvr::voxel_type_size(v.type))) std::abort();
    return;
  }
  const dtvr::Volume v = dtvr::open_hdf5(path, "/density");
  if (!v.source || !v.bytes.empty()) std::abort();
  check_box(v, glm::ivec3(0), glm::min(v.dims, glm::ivec3(32)));
  check_box(v, v.dims - 1, glm::ivec3(1));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const bool timeout_set = (dtvr::set_isolated_read_timeout(std::chrono::seconds(5)), true);
  (void)timeout_set;
  const std::string path = write_file(data + 1, size - 1);
  try {
    load(path, data[0] & 1);
  } catch (const dtvr::Error&) {
  }
  return 0;
}
