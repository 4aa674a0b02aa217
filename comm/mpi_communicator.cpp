// The MPI implementation of Communicator; the only file of dtvr that includes <mpi.h>.
//
// send: MPI_Isend of a private copy; the request and its buffer are kept until MPI
// reports completion (checked on every later call), so send never waits for the
// receiver. recv: MPI_Iprobe polled until the message shows up or the timeout passes,
// then MPI_Get_count for its size and MPI_Irecv, also polled against the same deadline:
// a plain MPI_Recv could still block forever if the sender died mid-transfer.
//
// Threads: MPI is initialised with MPI_THREAD_SERIALIZED and every MPI call of every
// communicator is made under one process-wide mutex, released while waiting, so several threads (the
// bricks of one rank) share it. recv uses the matched probe (MPI_Improbe / MPI_Imrecv),
// so a message one thread has probed cannot be taken by another thread's receive.
#include "comm/mpi_communicator.h"

// dtvr uses MPI's C API only; the deprecated C++ bindings only add warnings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <list>
#include <mutex>
#include <thread>

#include "host/core/error.h"

namespace dtvr {
namespace {

using Clock = std::chrono::steady_clock;

// Around every MPI call that may run beside another thread's (see the top of the file).
std::mutex g_mpi_mutex;

std::string mpi_error_text(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  if (MPI_Error_string(code, text, &length) != MPI_SUCCESS) return "code " + std::to_string(code);
  return std::string(text, length);
}

// Waits politely: yields for the first 2 ms keep latency low for compositing's
// back-to-back messages (Open MPI's shared-memory transfers progress only while both ends
// poll; a yield still hands the core to a runnable rank when ranks are oversubscribed),
// then short sleeps, and longer ones for the waits of whole passes.
class Backoff {
 public:
  void pause() {
    const auto waited = Clock::now() - start_;
    if (waited < std::chrono::milliseconds(2))
      std::this_thread::yield();
    else
      std::this_thread::sleep_for(std::chrono::microseconds(waited < std::chrono::milliseconds(50) ? 20 : 200));
  }

 private:
  Clock::time_point start_ = Clock::now();
};

class MpiCommunicator : public Communicator {
 public:
  MpiCommunicator() {
    check(MPI_Comm_dup(MPI_COMM_WORLD, &comm_), "MPI_Comm_dup");
    check(MPI_Comm_set_errhandler(comm_, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
    check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }

  ~MpiCommunicator() override {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (finalized) return;
    // Messages still in flight must complete before their buffers go; a receiver that
    // never takes them must not hang us either, so give up after the timeout and leak
    // the buffers (MPI may still read them after MPI_Request_free).
    const auto deadline = Clock::now() + seconds(timeout_seconds());
    Backoff backoff;
    try {
      for (;;) {
        {
          std::lock_guard<std::mutex> lock(g_mpi_mutex);
          if (!reap() || Clock::now() >= deadline) break;
        }
        backoff.pause();
      }
    } catch (const Error&) {
      // an MPI error while draining: nothing more to be done than dropping the rest
    }
    if (!pending_.empty()) {
      std::cerr << "rank " << rank_ << ": " << pending_.size()
                << " sent message(s) never received; dropping them\n";
      for (Pending& p : pending_) {
        MPI_Request_free(&p.request);
        new std::vector<uint8_t>(std::move(p.data));  // deliberately leaked, see above
      }
    }
    MPI_Comm_free(&comm_);
  }

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void send(int dest, int tag, const void* data, size_t bytes) override {
    send(dest, tag, std::vector<uint8_t>(static_cast<const uint8_t*>(data), static_cast<const uint8_t*>(data) + bytes));
  }

  void send(int dest, int tag, std::vector<uint8_t>&& data) override {
    check_peer(dest, "send to");
    const size_t bytes = data.size();
    if (bytes > size_t(std::numeric_limits<int>::max()))
      throw Error(where() + "message of " + std::to_string(bytes) + " bytes exceeds MPI's int count");
    Pending p;
    p.data = std::move(data);
    std::lock_guard<std::mutex> lock(g_mpi_mutex);
    pending_.push_back(std::move(p));
    Pending& q = pending_.back();
    check(MPI_Isend(q.data.data(), int(bytes), MPI_BYTE, dest, tag, comm_, &q.request), "MPI_Isend");
    bytes_sent_ += bytes;
    reap();
  }

  std::vector<uint8_t> recv(int src, int tag) override {
    std::vector<uint8_t> message;
    message.resize(recv_into(src, tag, message));
    return message;
  }

  size_t recv_into(int src, int tag, std::vector<uint8_t>& buffer) override {
    check_peer(src, "recv from");
    const auto deadline = Clock::now() + seconds(timeout_seconds());
    MPI_Status status;
    MPI_Message handle = MPI_MESSAGE_NULL;
    Backoff backoff;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(g_mpi_mutex);
        int flag = 0;
        check(MPI_Improbe(src, tag, comm_, &flag, &handle, &status), "MPI_Improbe");
        if (flag) break;
        reap();  // also drives progress of our own sends while we wait
      }
      if (Clock::now() >= deadline) throw Error(timeout_message(src, tag));
      backoff.pause();
    }
    int count = 0;
    MPI_Request request;
    {
      std::lock_guard<std::mutex> lock(g_mpi_mutex);
      check(MPI_Get_count(&status, MPI_BYTE, &count), "MPI_Get_count");
      if (buffer.size() < size_t(count)) buffer.resize(size_t(count));
      check(MPI_Imrecv(buffer.data(), count, MPI_BYTE, &handle, &request), "MPI_Imrecv");
    }
    wait(request, deadline, [&] { return timeout_message(src, tag); });
    return size_t(count);
  }

  std::vector<uint8_t> send_buffer(size_t bytes) override {
    std::vector<uint8_t> v;
    {
      std::lock_guard<std::mutex> lock(g_mpi_mutex);
      reap();
      // The smallest spare that fits, else the largest (it grows once).
      auto fits = [&](const std::vector<uint8_t>& b) { return b.capacity() >= bytes; };
      auto better = [&](const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
        if (fits(a) != fits(b)) return fits(a);
        return fits(a) ? a.capacity() < b.capacity() : a.capacity() > b.capacity();
      };
      auto best = spare_.end();
      for (auto it = spare_.begin(); it != spare_.end(); ++it)
        if (best == spare_.end() || better(*it, *best)) best = it;
      if (best != spare_.end()) {
        v = std::move(*best);
        spare_.erase(best);
      }
    }
    v.reserve(bytes);
    return v;
  }

  void barrier() override {
    const auto deadline = Clock::now() + seconds(timeout_seconds());
    MPI_Request request;
    {
      std::lock_guard<std::mutex> lock(g_mpi_mutex);
      check(MPI_Ibarrier(comm_, &request), "MPI_Ibarrier");
    }
    wait(request, deadline, [&] { return barrier_timeout_message(); });
  }

  void abort(const std::string& message) override {
    // SPEC §5's one line, as the command line prints it, in one write so that the lines of
    // several dying ranks do not interleave; a message that names this rank already
    // (a timeout's "rank R: no message ...") is not prefixed twice.
    const std::string me = "rank " + std::to_string(rank_) + ": ";
    const bool named = message.compare(0, me.size(), me) == 0;
    std::cerr << ("dtvr: error: " + (named ? "" : me) + message + "\n") << std::flush;
#ifdef OPEN_MPI
    // Open MPI 4.1's mpirun can hang or crash (ORTE_ERROR_LOG in show_help.c) when
    // several ranks call MPI_Abort at once, which is exactly what a dead peer causes:
    // every survivor times out together. A rank that exits non-zero without
    // MPI_Finalize makes mpirun kill the whole job just as well, without that path.
    std::_Exit(1);
#else
    MPI_Abort(comm_, 1);
    std::_Exit(1);  // MPI_Abort does not return; this is for an MPI that lets it
#endif
  }

 private:
  struct Pending {
    MPI_Request request = MPI_REQUEST_NULL;
    std::vector<uint8_t> data;
  };

  static std::chrono::nanoseconds seconds(double s) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
  }
  std::string where() const { return "rank " + std::to_string(rank_) + ": "; }

  void check(int code, const char* call) const {
    if (code != MPI_SUCCESS) throw Error(where() + call + " failed: " + mpi_error_text(code));
  }

  // Drops completed sends; returns whether any are still pending. Under g_mpi_mutex.
  bool reap() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int done = 0;
      check(MPI_Test(&it->request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      if (done && spare_.size() < kSpareBuffers && it->data.capacity() >= kSpareMinBytes &&
          spare_bytes() + it->data.capacity() <= kSpareMaxBytes)
        spare_.push_back(std::move(it->data));
      it = done ? pending_.erase(it) : std::next(it);
    }
    return !pending_.empty();
  }

  template <class Message>
  void wait(MPI_Request& request, Clock::time_point deadline, Message message) {
    Backoff backoff;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(g_mpi_mutex);
        int done = 0;
        check(MPI_Test(&request, &done, MPI_STATUS_IGNORE), "MPI_Test");
        if (done) return;
        reap();
        if (Clock::now() >= deadline) {
          MPI_Cancel(&request);
          MPI_Request_free(&request);
          throw Error(message());
        }
      }
      backoff.pause();
    }
  }

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  std::list<Pending> pending_;  // a list: Isend holds pointers into each element's buffer
  // Buffers of completed sends, for send_buffer(): a frame's worth of compositing pieces.
  // At most 8 of them and 128 MB in all, so a huge image cannot pin gigabytes.
  static constexpr size_t kSpareBuffers = 8, kSpareMinBytes = 64 * 1024, kSpareMaxBytes = size_t(128) << 20;
  std::vector<std::vector<uint8_t>> spare_;
  size_t spare_bytes() const {
    size_t total = 0;
    for (const auto& b : spare_) total += b.capacity();
    return total;
  }
};

}  // namespace

bool mpi_launched() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

void mpi_init(int* argc, char*** argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) return;
  // SERIALIZED is what the communicator's mutex needs; a library that gives less still
  // works as long as one thread at a time uses dtvr's MPI communicators.
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
    throw Error("MPI_Init_thread failed");
}

void mpi_finalize() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  if (initialized && !finalized) MPI_Finalize();
}

std::unique_ptr<Communicator> make_mpi_communicator() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) throw Error("make_mpi_communicator: MPI is not initialised (call mpi_init first)");
  return std::make_unique<MpiCommunicator>();
}

}  // namespace dtvr
