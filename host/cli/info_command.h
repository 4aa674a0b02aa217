// `dtvr info FILE|SCENE [--np N] [--bricks X,Y,Z]`: what a volume is and what rendering
// it takes, so that a user can plan a cluster job before submitting it: dims, spacing,
// type, the value range and the range the transfer function maps, a text histogram of
// the TF coordinates, memory of the voxels on the host and on devices, and with --np
// the brick split and each rank's share (host/cli/job_split.h).
#pragma once
#include <vector>

#include "host/cli/job.h"
#include "host/cli/options.h"

namespace dtvr {

// --np and --bricks.
const std::vector<OptionSpec>& info_options();
// Prints the report on stdout (rank 0 alone under mpirun); throws dtvr::Error.
int run_info(int argc, char** argv, const Session& session);

}  // namespace dtvr
