// The injected communicator (IceT style): the small set of point-to-point operations the
// distributed passes need, so that compositing and shadow-map exchange never include
// <mpi.h>. Two implementations: MPI ranks (mpi_communicator.h) and the endpoints of one
// process sharing mailboxes (local_communicator.h), for several devices or for tests.
//
// Contract every implementation keeps:
//  - send() never waits for the receiver (buffered / Isend semantics), so a round in
//    which everyone sends first and receives afterwards cannot deadlock;
//  - messages from one source with one tag arrive in the order they were sent;
//  - recv() and barrier() wait at most timeout_seconds() and then throw dtvr::Error
//    naming this rank and the one it waited for: a dead peer ends the job, never hangs it;
//  - send() and recv() may be called from several threads at once (the brick network
//    multiplexes the bricks of one rank over one rank communicator).
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dtvr {

class Communicator {
 public:
  Communicator();
  virtual ~Communicator() = default;
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  virtual int rank() const = 0;
  virtual int size() const = 0;

  // Copies `bytes` bytes of `data` and returns without waiting for a matching recv.
  virtual void send(int dest, int tag, const void* data, size_t bytes) = 0;
  // The same for a buffer the caller gives up: an implementation that must keep a copy
  // until the transfer completes (MPI) keeps this one instead of copying it.
  virtual void send(int dest, int tag, std::vector<uint8_t>&& data) { send(dest, tag, data.data(), data.size()); }
  // A buffer for that send, with capacity for `bytes`: MPI hands back the buffers of
  // completed sends, whose pages are already mapped (multi-MB buffers fresh from the
  // allocator cost page faults that dominate compositing's copies). Its size is what it
  // last held: resize() it (only growth is zero-filled) or clear() it and append.
  virtual std::vector<uint8_t> send_buffer(size_t bytes) {
    std::vector<uint8_t> v;
    v.reserve(bytes);
    return v;
  }
  // The next message from `src` with `tag`; throws dtvr::Error after timeout_seconds().
  virtual std::vector<uint8_t> recv(int src, int tag) = 0;
  // The same into `buffer`, which only grows (kept from call to call, it costs no fresh
  // pages); returns the message's size, the first bytes of `buffer`.
  virtual size_t recv_into(int src, int tag, std::vector<uint8_t>& buffer) {
    buffer = recv(src, tag);
    return buffer.size();
  }
  // Waits for every rank, at most timeout_seconds().
  virtual void barrier() = 0;
  // Ends the whole group after a failure on this rank: MPI aborts the job; the local
  // group wakes every waiting endpoint with an error carrying `message`.
  virtual void abort(const std::string& message) = 0;

  // How errors name a peer (or this endpoint, peer == rank()): "rank 3" here; a brick
  // endpoint says which brick on which MPI rank, so that a user reading "bad message
  // from brick 5 (rank 2)" knows which process to look at (issue #14).
  virtual std::string peer_name(int peer) const { return "rank " + std::to_string(peer); }

  // Payload bytes this endpoint has passed to send() since it was made.
  uint64_t bytes_sent() const { return bytes_sent_; }

  // From DTVR_COMM_TIMEOUT (seconds) when set at construction, else 60.
  double timeout_seconds() const { return timeout_seconds_; }
  void set_timeout_seconds(double seconds) { timeout_seconds_ = seconds; }

 protected:
  // The message of a timed-out recv, the same for every implementation:
  // "rank R: no message from rank S (tag T) within N s".
  std::string timeout_message(int src, int tag) const;
  // "rank R: barrier not reached by every rank within N s".
  std::string barrier_timeout_message() const;
  // Throws dtvr::Error unless 0 <= peer < size().
  void check_peer(int peer, const char* what) const;

  std::atomic<uint64_t> bytes_sent_{0};

 private:
  double timeout_seconds_;
};

// The timeout in force for new communicators: DTVR_COMM_TIMEOUT (a positive number of
// seconds) or 60. A malformed value is an error rather than silently 60.
double default_comm_timeout_seconds();

}  // namespace dtvr
