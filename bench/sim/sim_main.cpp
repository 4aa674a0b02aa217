// dtvr-sim: dtvr's frame on a simulated cluster (SimGrid SMPI). Run as
//   smpirun -np N -platform bench/platforms/P.xml ./build/bench/dtvr-sim --scene S.json --json OUT.json
// See bench/README.md#dtvr-sim and docs/simulation.md.
#include <mpi.h>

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

int run(int argc, char** argv) {
  const SimOptions options = parse_sim_options(argc - 1, argv + 1);
  std::unique_ptr<Communicator> ranks = make_smpi_communicator();
  const SimJob& job = shared_sim_job(options, ranks->size());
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
