#include "comm/brick_network.h"

#include <atomic>
#include <string>

#include "comm/collectives.h"
#include "host/core/error.h"
#include "comm/local_communicator.h"

namespace dtvr {

class BrickNetwork::Endpoint : public Communicator {
 public:
  Endpoint(BrickNetwork& net, int brick) : net_(net), brick_(brick) {}
  int rank() const override { return brick_; }
  int size() const override { return int(net_.owner_.size()); }

  void send(int dest, int tag, const void* data, size_t bytes) override {
    check_peer(dest, "send");
    bytes_sent_ += bytes;
    if (net_.owner_[dest] == net_.my_rank_) {
      net_.local_[brick_]->send(dest, tag, data, bytes);
    } else {
      remote_bytes_ += bytes;
      net_.ranks_->send(net_.owner_[dest], encode(tag, brick_, dest), data, bytes);
    }
  }

  void send(int dest, int tag, std::vector<uint8_t>&& data) override {
    check_peer(dest, "send");
    if (net_.owner_[dest] == net_.my_rank_) return send(dest, tag, data.data(), data.size());
    bytes_sent_ += data.size();
    remote_bytes_ += data.size();
    net_.ranks_->send(net_.owner_[dest], encode(tag, brick_, dest), std::move(data));
  }

  std::vector<uint8_t> recv(int src, int tag) override {
    check_peer(src, "recv");
    if (net_.owner_[src] == net_.my_rank_) return net_.local_[brick_]->recv(src, tag);
    return net_.ranks_->recv(net_.owner_[src], encode(tag, src, brick_));
  }

  size_t recv_into(int src, int tag, std::vector<uint8_t>& buffer) override {
    check_peer(src, "recv");
    if (net_.owner_[src] == net_.my_rank_) return net_.local_[brick_]->recv_into(src, tag, buffer);
    return net_.ranks_->recv_into(net_.owner_[src], encode(tag, src, brick_), buffer);
  }

  std::vector<uint8_t> send_buffer(size_t bytes) override {
    return net_.ranks_ ? net_.ranks_->send_buffer(bytes) : Communicator::send_buffer(bytes);
  }

  // A message barrier among all bricks.
  void barrier() override { message_barrier(*this, 0x3ff); }

  void abort(const std::string& message) override {
    net_.local_[brick_]->abort(message);
    if (net_.ranks_) net_.ranks_->abort(message);
  }

  std::string peer_name(int peer) const override {
    return "brick " + std::to_string(peer) + " (rank " + std::to_string(net_.owner_.at(size_t(peer))) + ")";
  }

  uint64_t remote_bytes() const { return remote_bytes_; }

 private:
  // Tags of the brick level stay below 1024; the rank-level tag must stay below 2^30,
  // inside every MPI's MPI_TAG_UB... Open MPI allows 2^31 - 1, the standard promises 32767,
  // so large brick counts need an MPI with a large tag bound.
  int encode(int tag, int src, int dst) const {
    const long long n = size();
    const long long t = ((static_cast<long long>(tag) * n + src) * n + dst);
    if (tag < 0 || tag >= 1024 || t >= (1LL << 30))
      throw Error("brick network: tag " + std::to_string(tag) + " with " + std::to_string(n) +
                  " bricks does not fit an MPI tag");
    return int(t);
  }

  BrickNetwork& net_;
  int brick_;
  std::atomic<uint64_t> remote_bytes_{0};
};

BrickNetwork::BrickNetwork(Communicator* ranks, std::vector<int> owner)
    : ranks_(ranks), owner_(std::move(owner)), my_rank_(ranks ? ranks->rank() : 0) {
  const int n = int(owner_.size());
  for (int o : owner_)
    if (o < 0 || o >= (ranks ? ranks->size() : 1)) throw Error("brick network: bad owner rank");
  local_ = make_local_group(n);
  for (auto& c : local_)
    if (ranks) c->set_timeout_seconds(ranks->timeout_seconds());
  endpoints_.resize(n);
  for (int b = 0; b < n; ++b)
    if (owner_[b] == my_rank_) {
      endpoints_[b] = std::make_unique<Endpoint>(*this, b);
      if (ranks) endpoints_[b]->set_timeout_seconds(ranks->timeout_seconds());
    }
}

BrickNetwork::~BrickNetwork() = default;

Communicator& BrickNetwork::endpoint(int brick) {
  if (brick < 0 || brick >= int(endpoints_.size()) || !endpoints_[brick])
    throw Error("brick network: brick " + std::to_string(brick) + " is not hosted by rank " +
                std::to_string(my_rank_));
  return *endpoints_[brick];
}

uint64_t BrickNetwork::remote_bytes_sent() const {
  uint64_t total = 0;
  for (const auto& e : endpoints_)
    if (e) total += e->remote_bytes();
  return total;
}

}  // namespace dtvr
