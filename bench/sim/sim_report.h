// The simulator's results: each rank's frame figures gathered on rank 0 and written as
// JSON (bench/README.md#dtvr-sim describes the fields).
#pragma once
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/sim/kernel_model.h"
#include "bench/sim/sim_frame.h"
#include "bench/sim/sim_job.h"

namespace dtvr {

// The figures of `frames` (this rank's, one per simulated frame) of every rank, on rank 0
// (MPI_Gather); other ranks get an empty object. Every rank calls it.
nlohmann::json strategy_report(CompositeStrategy strategy, const std::vector<SimFrameTimes>& frames);

// The whole report; `results` holds strategy_report()s. On rank 0 only.
nlohmann::json sim_report(const SimJob& job, int ranks, const DeviceModel& device, const nlohmann::json& results);

}  // namespace dtvr
