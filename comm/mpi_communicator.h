// MPI ranks as a Communicator. This header does not include <mpi.h>: only
// mpi_communicator.cpp does, so the rest of dtvr compiles without knowing about MPI
// (as IceT keeps IceTMPI.h apart and OSPRay keeps MPI in a module).
#pragma once
#include <memory>

#include "comm/communicator.h"

namespace dtvr {

// True when this process was started by mpirun/mpiexec (Open MPI, PMI or PMIx sets
// OMPI_COMM_WORLD_SIZE / PMI_SIZE / PMIX_RANK), so a plain run never touches MPI.
bool mpi_launched();
// MPI_Init unless already initialised. Throws dtvr::Error on failure.
void mpi_init(int* argc, char*** argv);
// MPI_Finalize unless not initialised or already finalised. Destroy every MPI
// communicator first: each waits (within its timeout) for its own sends to complete.
void mpi_finalize();

// A communicator over a duplicate of MPI_COMM_WORLD (so dtvr's tags never meet another
// library's), with MPI_ERRORS_RETURN: MPI errors become dtvr::Error naming the rank.
// Requires mpi_init().
std::unique_ptr<Communicator> make_mpi_communicator();

}  // namespace dtvr
