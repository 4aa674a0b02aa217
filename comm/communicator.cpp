// Shared parts of every Communicator: the timeout default and the error texts, kept in
// one place so an MPI run and an in-process run report a dead peer in the same words.
#include "comm/communicator.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "host/core/error.h"

namespace dtvr {

double default_comm_timeout_seconds() {
  const char* env = std::getenv("DTVR_COMM_TIMEOUT");
  if (!env || !*env) return 60.0;
  char* end = nullptr;
  const double t = std::strtod(env, &end);
  if (*end != '\0' || !(t > 0) || !std::isfinite(t))
    throw Error(std::string("DTVR_COMM_TIMEOUT: expected a positive number of seconds, got \"") +
                env + "\"");
  return t;
}

Communicator::Communicator() : timeout_seconds_(default_comm_timeout_seconds()) {}

std::string Communicator::timeout_message(int src, int tag) const {
  std::ostringstream s;
  s << "rank " << rank() << ": no message from rank " << src << " (tag " << tag << ") within "
    << timeout_seconds_ << " s";
  return s.str();
}

std::string Communicator::barrier_timeout_message() const {
  std::ostringstream s;
  s << "rank " << rank() << ": barrier not reached by every rank within " << timeout_seconds_
    << " s";
  return s.str();
}

void Communicator::check_peer(int peer, const char* what) const {
  if (peer < 0 || peer >= size())
    throw Error("rank " + std::to_string(rank()) + ": " + what + " rank " + std::to_string(peer) +
                " out of range (group of " + std::to_string(size()) + ")");
}

}  // namespace dtvr
