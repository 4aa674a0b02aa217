#include "comm/subgroup_communicator.h"

#include <algorithm>

#include "comm/collectives.h"
#include "host/core/error.h"

namespace dtvr {

SubgroupCommunicator::SubgroupCommunicator(Communicator& base, std::vector<int> members)
    : base_(base), members_(std::move(members)) {
  const auto it = std::find(members_.begin(), members_.end(), base.rank());
  if (it == members_.end()) throw Error("subgroup: this rank is not a member");
  rank_ = int(it - members_.begin());
  set_timeout_seconds(base.timeout_seconds());
}

void SubgroupCommunicator::send(int dest, int tag, const void* data, size_t bytes) {
  check_peer(dest, "send");
  bytes_sent_ += bytes;
  base_.send(members_[dest], tag, data, bytes);
}

void SubgroupCommunicator::send(int dest, int tag, std::vector<uint8_t>&& data) {
  check_peer(dest, "send");
  bytes_sent_ += data.size();
  base_.send(members_[dest], tag, std::move(data));
}

std::vector<uint8_t> SubgroupCommunicator::recv(int src, int tag) {
  check_peer(src, "recv");
  return base_.recv(members_[src], tag);
}

size_t SubgroupCommunicator::recv_into(int src, int tag, std::vector<uint8_t>& buffer) {
  check_peer(src, "recv");
  return base_.recv_into(members_[src], tag, buffer);
}

void SubgroupCommunicator::barrier() { message_barrier(*this, 0x3fe); }

}  // namespace dtvr
