// How a job would split a volume among MPI ranks, for planning one before it is submitted
// (dtvr info): the brick grid, and each rank's bricks as the renderer deals them without
// calibration (one device a rank, all equally fast: host/slicing/assignment.h).
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "host/core/scene.h"
#include "host/core/volume.h"
#include "host/slicing/brick.h"

namespace dtvr {

struct RankShare {
  std::vector<int> bricks;    // brick ids
  uint64_t owned_voxels = 0;  // voxels the rank's bricks own
  uint64_t device_bytes = 0;  // their device buffers: owned voxels, ghost layer, device type
};

struct JobSplit {
  glm::ivec3 counts{1};
  std::vector<Brick> bricks;
  std::vector<RankShare> ranks;
};

// A grid of about `n` bricks for `dims`: n's prime factors, largest first, each cut
// along the axis whose bricks are then longest (in voxels), so bricks stay near cubes
// (4 ranks of 256x256x128: 2,2,1). A factor no axis has room for is left out.
glm::ivec3 suggest_bricks(const glm::ivec3& dims, int n);

// The split of a job whose scene and command line name none (Distribution::given false):
// suggest_bricks for `workers` (the OpenCL devices that render, over all ranks), so that
// mpirun -np N uses its N ranks. One worker keeps one brick (the image of one process on
// one device is unchanged), and so does a translucent scene whose light spreads sideways
// (light.scattering.spread > 0: there each brick of an exact split sweeps the light from
// the volume's start and holds the voxels of it, redundant work that made frames slower
// on every rank count measured, docs/translucency.md) unless `local_scattering`
// (--scattering-split local) is asked for.
glm::ivec3 automatic_bricks(const Scene& scene, const glm::ivec3& dims, int workers, bool local_scattering);

// The bricks of `counts` dealt to `ranks` ranks. Throws dtvr::Error (from make_bricks)
// when a count exceeds the voxels on its axis.
JobSplit split_job(const Volume& volume, const glm::ivec3& counts, int ranks);

}  // namespace dtvr
