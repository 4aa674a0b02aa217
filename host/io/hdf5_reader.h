// HDF5 volumes (.h5, .hdf5): one 3D dataset of a file, named by the scene key
// volume.dataset (a dtvr extension of SPEC §4, e.g. "/density"), read with Debian's
// serial libhdf5. Every rank opens the file itself and reads only the boxes it needs
// (a hyperslab each), which needs no MPI-IO.
//
// Axes: HDF5 gives a dataspace's dims in C order, slowest first, so a dataset of shape
// [nz][ny][nx] is a dtvr volume of dims (nx, ny, nz) with x fastest, as stored.
// Types: uint8, int16, uint16 and float32 are kept; every other integer or float type
// (int8, int32, uint32, int64, uint64, float64, half floats) becomes float32; enums,
// strings, compounds and the other classes are refused. HDF5 converts the byte order
// (and any chunked gzip or shuffle filter) as it reads.
// Spacing: the dataset's attribute `element_size_um` (3 numbers, C order like the dims:
// [sz, sy, sx]; the ImageJ/Fiji and ilastik convention) when it has one, else 1; the
// scene's volume.spacing overrides either.
//
// Errors are one-line dtvr::Errors "path: what" (HDF5's own error stack printing is off):
// not an HDF5 file, a truncated file, no such dataset, not 3D, an unsupported type, a
// contiguous dataset whose bytes lie past the end of the file.
//
// libhdf5 itself crashes, reads out of bounds, allocates without limit and leaks on
// corrupt files (issue #14, docs/reliability.md), so it never runs in this process: every
// open and every box is a child process (host/io/isolated_read.h, host/io/hdf5_dataset.h)
// whose crash, failure or silence is the error "path: dataset '/d': libhdf5 crashed
// reading it (SIGSEGV); the file is damaged". A call costs 1-3 ms more (fork, libhdf5 start, open)
// and the voxels cross a pipe or, for a box, a shared mapping (docs/reliability.md has the measured cost).
#pragma once
#include <memory>
#include <string>

#include "host/core/volume.h"

namespace dtvr {

// ".h5" or ".hdf5", in any case.
bool is_hdf5_file(const std::string& path);

// Every voxel in memory (bytes set, source empty).
Volume load_hdf5(const std::string& path, const std::string& dataset);

// The header only: dims, type and spacing set, bytes empty, and a source that reads any
// box of the file as a hyperslab, in a child process of its own (thread-safe).
Volume open_hdf5(const std::string& path, const std::string& dataset);

}  // namespace dtvr
