#include "comm/collectives.h"

namespace dtvr {

std::vector<std::vector<uint8_t>> allgather_bytes(Communicator* comm, const std::vector<uint8_t>& mine, int tag) {
  if (!comm) return {mine};
  const int n = comm->size(), me = comm->rank();
  std::vector<std::vector<uint8_t>> all(n);
  for (int r = 0; r < n; ++r)
    if (r != me) comm->send(r, tag, mine.data(), mine.size());
  for (int r = 0; r < n; ++r) all[r] = r == me ? mine : comm->recv(r, tag);
  return all;
}

void message_barrier(Communicator& comm, int tag) {
  const uint8_t token = 1;
  if (comm.rank() == 0) {
    for (int r = 1; r < comm.size(); ++r) comm.recv(r, tag);
    for (int r = 1; r < comm.size(); ++r) comm.send(r, tag, &token, 1);
  } else {
    comm.send(0, tag, &token, 1);
    comm.recv(0, tag);
  }
}

}  // namespace dtvr
