// A communicator over a subset of another's ranks: sub-rank i is members[i] of the base.
// Pass 3 composites only the bricks that can show anything (issue "model no more than a
// scene needs"): the others take part in no message at all.
#pragma once
#include <vector>

#include "comm/communicator.h"

namespace dtvr {

class SubgroupCommunicator : public Communicator {
 public:
  // `base` must outlive this; members are distinct base ranks, base.rank() among them.
  SubgroupCommunicator(Communicator& base, std::vector<int> members);
  int rank() const override { return rank_; }
  int size() const override { return int(members_.size()); }
  void send(int dest, int tag, const void* data, size_t bytes) override;
  void send(int dest, int tag, std::vector<uint8_t>&& data) override;
  std::vector<uint8_t> send_buffer(size_t bytes) override { return base_.send_buffer(bytes); }
  size_t recv_into(int src, int tag, std::vector<uint8_t>& buffer) override;
  std::vector<uint8_t> recv(int src, int tag) override;
  void barrier() override;
  void abort(const std::string& message) override { base_.abort(message); }
  std::string peer_name(int peer) const override { return base_.peer_name(members_.at(size_t(peer))); }

 private:
  Communicator& base_;
  std::vector<int> members_;
  int rank_ = -1;
};

}  // namespace dtvr
