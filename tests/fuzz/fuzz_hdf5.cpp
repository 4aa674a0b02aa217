// Fuzz target: the HDF5 reader (host/io/hdf5_reader.h) on a file written to a temporary
// folder, dataset "/density" (the seeds' name, corpus/fuzz_hdf5, from make_hdf5_seeds).
//   byte 0, bit 0 clear: load_hdf5, every voxel in memory
//           bit 0 set:   open_hdf5, then two boxes through its VoxelSource (the first
//                        corner of up to 32^3 voxels and the last voxel), as ranks read bricks
//   the rest: the file
// A rejection must be a dtvr::Error. An accepted volume must hold exactly
// dims.x * dims.y * dims.z voxels, and a box exactly its own.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/core/error.h"
#include "host/core/volume.h"
#include "host/io/hdf5_reader.h"

namespace fs = std::filesystem;

namespace {

// This process's file, in a folder removed when the process exits.
struct Folder {
  fs::path path = fs::temp_directory_path() / ("dtvr_fuzz_hdf5_" + std::to_string(::getpid()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string write_file(const uint8_t* data, size_t size) {
  static const Folder dir;
  const std::string path = (dir.path / "v.h5").string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

double exact_voxels(const glm::ivec3& d) { return double(d.x) * double(d.y) * double(d.z); }

void check_box(const dtvr::Volume& v, const glm::ivec3& lo, const glm::ivec3& dims) {
  const dtvr::VoxelBox box = v.read_box(lo, dims);
  if (double(box.bytes.size()) != exact_voxels(dims) * double(dtvr::voxel_type_size(v.type))) std::abort();
}

void load(const std::string& path, bool boxes) {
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
  const std::string path = write_file(data + 1, size - 1);
  try {
    load(path, data[0] & 1);
  } catch (const dtvr::Error&) {
  }
  return 0;
}
