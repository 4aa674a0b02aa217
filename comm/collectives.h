// Small collectives built on the point-to-point Communicator: every rank's bytes on
// every rank. Used for device speeds, setup status and per-rank statistics, where the
// payloads are a few bytes and a direct exchange is simplest.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "comm/communicator.h"

namespace dtvr {

// all[r] = what rank r passed. `comm` may be null (a single process).
std::vector<std::vector<uint8_t>> allgather_bytes(Communicator* comm, const std::vector<uint8_t>& mine, int tag);

template <typename T>
std::vector<std::vector<T>> allgather_values(Communicator* comm, const std::vector<T>& mine, int tag) {
  std::vector<uint8_t> bytes(mine.size() * sizeof(T));
  if (!bytes.empty()) std::memcpy(bytes.data(), mine.data(), bytes.size());
  std::vector<std::vector<T>> out;
  for (const std::vector<uint8_t>& b : allgather_bytes(comm, bytes, tag)) {
    std::vector<T> v(b.size() / sizeof(T));
    if (!v.empty()) std::memcpy(v.data(), b.data(), v.size() * sizeof(T));
    out.push_back(std::move(v));
  }
  return out;
}

// A barrier made of messages: everyone reports to rank 0, which releases them. For
// communicators whose ranks are not processes (bricks, subgroups).
void message_barrier(Communicator& comm, int tag);

inline std::vector<std::string> allgather_strings(Communicator* comm, const std::string& mine, int tag) {
  std::vector<std::string> out;
  for (const auto& b : allgather_bytes(comm, std::vector<uint8_t>(mine.begin(), mine.end()), tag))
    out.emplace_back(b.begin(), b.end());
  return out;
}

}  // namespace dtvr
