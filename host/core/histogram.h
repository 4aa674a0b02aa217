// The volume's values as the transfer function sees them: how many voxels fall at each
// TF coordinate, for the viewer's transfer-function editor (SPEC §7).
#pragma once
#include <cstdint>
#include <vector>

#include "host/core/volume.h"

namespace dtvr {

// Counts of voxels by TF coordinate x = v.to_tf_coordinate(raw value) over `bins` equal
// bins of [0, 1]; x == 1 falls in the last bin. NaN voxels have no coordinate and are not
// counted. Throws dtvr::Error when bins < 1.
std::vector<uint64_t> tf_histogram(const Volume& v, int bins);
// The same over z slices [z0, z1) only: a rank's part, for the counts of every rank to be
// summed (the viewer's histogram under MPI).
std::vector<uint64_t> tf_histogram(const Volume& v, int bins, int z0, int z1);

}  // namespace dtvr
