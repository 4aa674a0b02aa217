#include "bench/sim/smpi_communicator.h"

#include <deque>
#include <vector>

#include <mpi.h>

#include "host/core/error.h"

namespace dtvr {
namespace {

class SmpiCommunicator : public Communicator {
 public:
  explicit SmpiCommunicator(size_t max_message_bytes) : buffer_(max_message_bytes) {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }

  // Every send completes before its buffer goes (the receivers all take theirs: the frame
  // is a closed exchange).
  ~SmpiCommunicator() override {
    for (Pending& p : pending_) MPI_Wait(&p.request, MPI_STATUS_IGNORE);
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void send(int dest, int tag, const void* data, size_t bytes) override {
    check_peer(dest, "send to");
    pending_.emplace_back();
    Pending& p = pending_.back();
    p.data.assign(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes);
    MPI_Isend(p.data.data(), int(bytes), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &p.request);
    bytes_sent_ += bytes;
    reap();
  }

  std::vector<uint8_t> recv(int src, int tag) override {
    check_peer(src, "recv from");
    MPI_Status status;
    MPI_Recv(buffer_.data(), int(buffer_.size()), MPI_BYTE, src, tag, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_BYTE, &count);
    reap();
    return std::vector<uint8_t>(buffer_.begin(), buffer_.begin() + count);
  }

  void barrier() override { MPI_Barrier(MPI_COMM_WORLD); }

  void abort(const std::string&) override { MPI_Abort(MPI_COMM_WORLD, 1); }

 private:
  struct Pending {
    MPI_Request request = MPI_REQUEST_NULL;
    std::vector<uint8_t> data;
  };

  // Drops the oldest sends while they have completed, so the copies do not pile up over
  // a frame. Only from the front: sends complete about in order, and testing every
  // pending one on every call would cost O(n) per message at hundreds of ranks.
  void reap() {
    while (!pending_.empty()) {
      int done = 0;
      MPI_Test(&pending_.front().request, &done, MPI_STATUS_IGNORE);
      if (!done) return;
      pending_.pop_front();
    }
  }

  std::vector<uint8_t> buffer_;  // every receive lands here first (see the header)
  int rank_ = 0, size_ = 1;
  // A deque: MPI holds pointers into each element's buffer, which moving the element
  // keeps (the vector's heap block stays); push_back and pop_front move none.
  std::deque<Pending> pending_;
};

}  // namespace

std::unique_ptr<Communicator> make_smpi_communicator(size_t max_message_bytes) {
  return std::make_unique<SmpiCommunicator>(max_message_bytes);
}

double simulated_ms() { return 1000.0 * MPI_Wtime(); }

}  // namespace dtvr
