// dtvr-sim: dtvr's frame on a simulated cluster (SimGrid SMPI). Run as
//   smpirun -np N -platform bench/platforms/P.xml ./build/bench/dtvr-sim --scene S.json --json OUT.json
// See bench/README.md#dtvr-sim and docs/simulation.md.
#include <mpi.h>

#include <algorithm>
#include <iostream>

#include "bench/sim/sim_report.h"
#include "bench/sim/smpi_communicator.h"
#include "host/cli/orbit_frame.h"
#include "host/core/error.h"
#include "host/io/atomic_file.h"

namespace dtvr {
namespace {

std::vector<int> brick_owners(const SimJob& job) {
  std::vector<int> owner;
  for (size_t b = 0; b < job.bricks.size(); ++b) owner.push_back(job.placement.rank_of_brick(int(b)));
  return owner;
}

// The longest message of a frame: a whole layer (binary swap's fold, the gather of one
// piece, the image to rank 0) or the two accumulators of a pipeline strip, a shadow map
// over the whole light grid (with translucency's three more channels), with headers.
size_t max_message_bytes(const SimJob& job) {
  const size_t pixels = size_t(job.scene.image.width) * size_t(job.scene.image.height);
  const size_t texels = size_t(job.scene.quality.light_resolution) * size_t(job.scene.quality.light_resolution);
  return std::max(pixels * 16, texels * 16) + 4096;
}

int run(int argc, char** argv) {
  const SimOptions options = parse_sim_options(argc - 1, argv + 1);
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const SimJob& job = shared_sim_job(options, size);
  std::unique_ptr<Communicator> ranks = make_smpi_communicator(max_message_bytes(job));
  const DeviceModel device = this_host_device_model();
  BrickNetwork network(ranks.get(), brick_owners(job));
  nlohmann::json results = nlohmann::json::array();
  for (CompositeStrategy strategy : options.strategies) {
    std::vector<SimFrameTimes> frames;
    for (int i = 0; i < options.frames; ++i)
      frames.push_back(simulate_frame(job, orbit_frame(job.scene, i, options.frames), i, strategy, *ranks, network, device));
    nlohmann::json r = strategy_report(strategy, frames);
    if (ranks->rank() == 0) results.push_back(r);
  }
  if (ranks->rank() != 0) return 0;
  const nlohmann::json report = sim_report(job, ranks->size(), device, results);
  if (!options.json_path.empty()) write_text_atomically(options.json_path, report.dump(2) + "\n");
  for (const auto& r : results)
    std::cout << "dtvr-sim: " << ranks->size() << " ranks, " << r["strategy"].get<std::string>() << ": frame "
              << r["frame_ms"].get<double>() << " ms (pass 1 " << r["pass1_ms"].get<double>() << ", pass 2 "
              << r["pass2_ms"].get<double>() << ", pass 3 " << r["pass3_ms"].get<double>() << ", gather "
              << r["gather_ms"].get<double>() << ")\n";
  return 0;
}

}  // namespace
}  // namespace dtvr

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rc = 0;
  try {
    rc = dtvr::run(argc, argv);
  } catch (const std::exception& e) {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    if (rank == 0) std::cerr << "dtvr-sim: error: " << e.what() << "\n";
    rc = 1;
  }
  MPI_Finalize();
  return rc;
}
