// Participants over ranks: the distributed passes talk brick to brick (shadow maps go
// from a brick to the bricks it shades, framelets flow around the compositing ring of
// the bricks), while a rank may host several bricks. BrickNetwork gives each brick
// hosted here a Communicator endpoint whose ranks are brick ids: a message between two
// bricks of this process goes through shared mailboxes; one to a brick elsewhere goes
// over the rank communicator with the (tag, source brick, destination brick) triple
// encoded in the tag, so MPI's own matching routes it.
#pragma once
#include <memory>
#include <vector>

#include "comm/communicator.h"

namespace dtvr {

class BrickNetwork {
 public:
  // owner[b] = the rank hosting brick b. `ranks` is null in a single process (then every
  // owner must be 0); it must outlive the network and be safe to call from several threads.
  BrickNetwork(Communicator* ranks, std::vector<int> owner);
  ~BrickNetwork();
  // The endpoint of brick b, which must be hosted by this rank.
  Communicator& endpoint(int brick);
  int owner(int brick) const { return owner_[brick]; }
  int my_rank() const { return my_rank_; }
  // Bytes sent over the rank communicator through all endpoints of this rank.
  uint64_t remote_bytes_sent() const;

 private:
  class Endpoint;
  Communicator* ranks_;
  std::vector<int> owner_;
  int my_rank_;
  std::vector<std::unique_ptr<Communicator>> local_;  // mailboxes among all brick ids
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
};

}  // namespace dtvr
