// In-process communicator: n endpoints of one process sharing mailboxes, one endpoint per
// thread (e.g. one per OpenCL device), with the same semantics as the MPI one so that the
// distributed code paths run unchanged without mpirun, and are tested that way.
#pragma once
#include <memory>
#include <vector>

#include "comm/communicator.h"

namespace dtvr {

// Endpoints 0..n-1 of one group. Each endpoint may be used by one thread at a time;
// different endpoints may be used concurrently. The group's shared state lives as long
// as any endpoint does.
std::vector<std::unique_ptr<Communicator>> make_local_group(int n);

}  // namespace dtvr
