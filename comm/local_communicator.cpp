// Mailboxes behind make_local_group(): one FIFO per (source, destination, tag), guarded by
// one mutex. One condition variable serves every waiter: groups are small (a few devices
// or test threads), so waking all of them on each message costs less than bookkeeping.
#include "comm/local_communicator.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "host/core/error.h"

namespace dtvr {
namespace {

struct SharedState {
  explicit SharedState(int n) : n(n) {}
  const int n;
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::tuple<int, int, int>, std::deque<std::vector<uint8_t>>> mail;  // (src, dst, tag)
  // Barrier: the generation counter tells a woken waiter that its own barrier completed,
  // even when the next barrier has already started counting.
  int barrier_count = 0;
  uint64_t barrier_generation = 0;
  bool aborted = false;
  std::string abort_message;
};

class LocalCommunicator : public Communicator {
 public:
  LocalCommunicator(std::shared_ptr<SharedState> state, int rank)
      : state_(std::move(state)), rank_(rank) {}

  int rank() const override { return rank_; }
  int size() const override { return state_->n; }

  void send(int dest, int tag, const void* data, size_t bytes) override {
    check_peer(dest, "send to");
    const uint8_t* p = static_cast<const uint8_t*>(data);
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      throw_if_aborted();
      state_->mail[{rank_, dest, tag}].emplace_back(p, p + bytes);
    }
    bytes_sent_ += bytes;
    state_->cv.notify_all();
  }

  std::vector<uint8_t> recv(int src, int tag) override {
    check_peer(src, "recv from");
    std::unique_lock<std::mutex> lock(state_->mutex);
    auto& box = state_->mail[{src, rank_, tag}];
    const bool arrived = state_->cv.wait_for(lock, timeout(), [&] {
      return !box.empty() || state_->aborted;
    });
    throw_if_aborted();
    if (!arrived) throw Error(timeout_message(src, tag));
    std::vector<uint8_t> message = std::move(box.front());
    box.pop_front();
    return message;
  }

  void barrier() override {
    std::unique_lock<std::mutex> lock(state_->mutex);
    throw_if_aborted();
    const uint64_t generation = state_->barrier_generation;
    if (++state_->barrier_count == state_->n) {
      state_->barrier_count = 0;
      ++state_->barrier_generation;
      state_->cv.notify_all();
      return;
    }
    const bool done = state_->cv.wait_for(lock, timeout(), [&] {
      return state_->barrier_generation != generation || state_->aborted;
    });
    throw_if_aborted();
    if (!done) {
      --state_->barrier_count;  // leave, so a later barrier still counts correctly
      throw Error(barrier_timeout_message());
    }
  }

  void abort(const std::string& message) override {
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      if (!state_->aborted) {
        state_->aborted = true;
        state_->abort_message = "rank " + std::to_string(rank_) + " aborted the group: " + message;
      }
    }
    state_->cv.notify_all();
  }

 private:
  std::chrono::duration<double> timeout() const {
    return std::chrono::duration<double>(timeout_seconds());
  }
  // Called with the mutex held.
  void throw_if_aborted() const {
    if (state_->aborted) throw Error("rank " + std::to_string(rank_) + ": " + state_->abort_message);
  }

  std::shared_ptr<SharedState> state_;
  const int rank_;
};

}  // namespace

std::vector<std::unique_ptr<Communicator>> make_local_group(int n) {
  if (n < 1) throw Error("make_local_group: need at least one endpoint, got " + std::to_string(n));
  auto state = std::make_shared<SharedState>(n);
  std::vector<std::unique_ptr<Communicator>> group;
  for (int r = 0; r < n; ++r) group.push_back(std::make_unique<LocalCommunicator>(state, r));
  return group;
}

}  // namespace dtvr
