// dtvr's Communicator over SimGrid's SMPI, for the simulator (dtvr-sim). The real one
// (comm/mpi_communicator.cpp) polls MPI_Improbe against a wall-clock deadline, sleeps
// between polls and holds a process-wide mutex around MPI calls: under SMPI every rank is
// an actor of one process and one thread, so its wall-clock sleeps would stall every
// rank while the simulated clock stands still, and each poll would add SMPI's modelled
// probe cost. This one keeps the same message semantics (send never waits, a private copy
// per message, per-source-and-tag order) with a blocking MPI_Recv: the simulated time
// of a message is then only what the platform says it costs, and a deadlock is reported
// by SimGrid rather than by a timeout. It receives into a buffer of the largest message
// the frame can carry, not with MPI_Probe first for the size: SMPI's probe polls,
// sleeping smpi/iprobe (100 us) of simulated time between polls, which would add up to
// 100 us to every receive and a simulated event per waiting rank and poll.
#pragma once
#include <cstddef>
#include <memory>

#include "comm/communicator.h"

namespace dtvr {

// MPI_COMM_WORLD of the simulated job (MPI_Init must have been called). A message longer
// than `max_message_bytes` is an error (MPI's truncation, which SMPI reports).
std::unique_ptr<Communicator> make_smpi_communicator(size_t max_message_bytes);

// The simulated clock (MPI_Wtime) in milliseconds.
double simulated_ms();

}  // namespace dtvr
