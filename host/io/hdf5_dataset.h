// One 3D dataset of an HDF5 file, read with Debian's serial libhdf5: its header in dtvr's
// terms and any box of its voxels (hyperslabs). This is the code that hands an untrusted
// file to libhdf5, so it runs only inside the child process of host/io/isolated_read.h
// (host/io/hdf5_reader.cpp does that): libhdf5 1.10.8 crashes, reads out of bounds and
// leaks on corrupt files (docs/reliability.md). The conventions (axes, types, spacing,
// errors) are those of host/io/hdf5_reader.h. Not thread-safe: the child has one thread.
#pragma once
#include <memory>
#include <string>

#include "host/core/volume.h"

namespace dtvr {

class Hdf5Dataset {
 public:
  // Opens the file and the dataset; a dtvr::Error "path: what" when either is not there.
  Hdf5Dataset(const std::string& path, const std::string& dataset);
  ~Hdf5Dataset();
  Hdf5Dataset(const Hdf5Dataset&) = delete;
  Hdf5Dataset& operator=(const Hdf5Dataset&) = delete;

  // dims, type and spacing (bytes empty, no source), checked against what the file
  // stores before anything is allocated.
  Volume header() const;
  // The z extent of one chunk (1 when not chunked): a read in z slabs that end at its
  // multiples decompresses each chunk once.
  int chunk_depth() const;
  // Voxels in one chunk (0 when not chunked): libhdf5 holds a chunk decompressed, and its
  // compressed bytes, while it reads one, which the child's memory limit must allow.
  uint64_t chunk_voxels() const;
  // The box [lo, lo + dims) (dtvr's x, y, z, inside the dataset) into `out`, converted to
  // `type` in host byte order.
  void read(const glm::ivec3& lo, const glm::ivec3& dims, VoxelType type, uint8_t* out) const;

 private:
  struct Handles;
  std::string path_, dataset_;
  std::unique_ptr<Handles> handles_;
};

}  // namespace dtvr
