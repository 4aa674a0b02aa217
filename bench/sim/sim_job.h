// What the simulator (dtvr-sim) simulates: the scene, its volume (loaded, or a stand-in
// of given dimensions without voxels for volumes too large to exist here), the brick
// split and where the bricks go, and the options of the run.
#pragma once
#include <string>
#include <vector>

#include "comm/compositing.h"
#include "comm/wire_format.h"
#include "host/core/scene.h"
#include "host/core/volume.h"
#include "host/slicing/brick.h"
#include "host/slicing/frame_plan.h"

namespace dtvr {

struct SimOptions {
  std::string scene_path;       // empty: the embedded default scene
  std::string json_path;        // empty: no JSON
  int frames = 1;               // of dtvr orbit's turning sequence
  glm::ivec3 bricks{0};         // 0: one brick per rank (suggest_bricks)
  glm::ivec3 volume_dims{0};    // 0: the scene's volume; else a stand-in of these dims
  int width = 0, height = 0;    // 0: the scene's image size
  int light_resolution = 0;     // 0: the scene's
  // Pass-1 maps one sweep makes: the kernel's DTVR_MAX_RECEIVERS (what dtvr does), or
  // more as a what-if (docs/simulation.md#what-the-predictions-change).
  int maps_per_sweep = 0;       // 0: DTVR_MAX_RECEIVERS
  std::vector<CompositeStrategy> strategies{CompositeStrategy::ParallelPipeline};
  WireFormat wire = WireFormat::Sparse;
};

// Parses the command line (argv without the program); throws dtvr::Error on bad input.
SimOptions parse_sim_options(int argc, char** argv);

struct SimJob {
  SimOptions options;
  Scene scene;  // resolved against the volume
  Volume volume;
  std::vector<Brick> bricks;
  std::vector<char> visible;  // visible_bricks: all of a stand-in volume's
  BrickPlacement placement;   // one worker per rank, bricks dealt as dtvr deals them
};

// Loads the scene and volume and splits it over `ranks` ranks; every rank does the same.
// Throws dtvr::Error when a rank would hold more than one brick (the simulated rank runs
// its bricks one after another, which pass 3's lock-step exchanges cannot).
SimJob make_sim_job(const SimOptions& options, int ranks);

// make_sim_job once per process: SMPI runs every rank in one process, and without
// privatization (smpirun -no-privatize, what runs of hundreds of ranks need) they share
// this, so the volume is loaded once and not once per rank. The job is the same for
// every rank, which is what makes sharing it equivalent.
const SimJob& shared_sim_job(const SimOptions& options, int ranks);

}  // namespace dtvr
