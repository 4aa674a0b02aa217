// Crash isolation for a library that parses untrusted files (libhdf5: issue #14). A
// library that is not dtvr's can crash, hang, write out of bounds or allocate without
// limit on a corrupt file, and dtvr cannot fix its parser; so the library runs in a
// forked child process, and the parent, which never calls the library, turns whatever
// the child does into one dtvr::Error line.
//
// The child runs `work`, which sends back messages (the header: small, fixed-size,
// validated again by the parent) and a stream of voxel bytes through a pipe (or writes
// them into a shared mapping the parent sized), then
// _exit()s: no atexit handler, no stdio flush and no library clean-up of the parent's
// state runs twice. The parent reads the voxels straight into the buffer it sized after
// validating the header, so the child can never write outside it, and nothing the size
// of the volume is held twice. The parent waits at most isolated_read_timeout() for each
// next byte: a child that stops making progress is killed.
//
// In the child: stdout and stderr go to /dev/null (the library's own printing is not an
// error line), every inherited descriptor but the pipe is closed, crash and termination
// signals have their default action (a handler of Open MPI or dtvr's atomic file must not
// run there), and its address space is limited to what it had plus `memory_headroom`
// (not under AddressSanitizer, which reserves terabytes), so a huge allocation fails in
// the child instead of waking the OOM killer.
//
// Thread-safe: each IsolatedRead is its own child and pipe. The child of a multithreaded
// parent inherits every lock as it was at the fork, so it may rely only on fork-safe
// ones: glibc's malloc and stdio reset theirs; libhdf5's is never held, since the library
// never runs in the parent. A lock of another library held by another thread would stall
// the child, which the timeout then turns into an error line, not a hang. gcc 12's
// AddressSanitizer allocator is not fork-safe in this way (a child blocked in malloc was
// seen under ASan with 8 reading threads): a sanitized build may time out where a release
// build does not. A fork server started while the process is single-threaded would remove
// both limits.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace dtvr {

// The child's end of the pipe.
class ChildChannel {
 public:
  explicit ChildChannel(int fd) : fd_(fd) {}
  void send_message(const std::string& bytes);
  void send_voxels(const uint8_t* data, size_t size);
  // The mapping shared with the parent (IsolatedRead's shared_bytes), and a frame that
  // says the child made progress writing it (the parent's timeout restarts).
  uint8_t* shared() const { return shared_; }
  size_t shared_size() const { return shared_size_; }
  void send_progress() { send_frame('P', nullptr, 0); }
  // Sets the child's address-space limit to its size at the start plus `bytes` (a
  // reader that now knows how much it will buffer widens the default headroom).
  void allow_memory(uint64_t bytes);

  // Used by IsolatedRead only.
  void send_frame(char tag, const void* data, size_t size);
  void set_shared(uint8_t* data, size_t size) {
    shared_ = data;
    shared_size_ = size;
  }
  uint64_t vm_at_start = 0;

 private:
  int fd_;
  uint8_t* shared_ = nullptr;
  size_t shared_size_ = 0;
};

class IsolatedRead {
 public:
  using Work = std::function<void(ChildChannel&)>;
  // Forks the child that runs `work`. `context` starts every error line ("path: dataset
  // '/density'"), `library` names what ran there ("libhdf5").
  // `shared_bytes` > 0: a MAP_SHARED anonymous mapping of that size, made before the
  // fork, that the child fills (a box whose size the parent knows) instead of streaming
  // it down the pipe: no copy through the kernel, one wake-up rather than one per pipe
  // buffer. The child cannot write outside it.
  IsolatedRead(std::string context, std::string library, const Work& work, size_t shared_bytes = 0,
               uint64_t memory_headroom = uint64_t(1) << 30);
  ~IsolatedRead();  // kills and reaps a child still running (after an error in the parent)
  IsolatedRead(const IsolatedRead&) = delete;
  IsolatedRead& operator=(const IsolatedRead&) = delete;

  // The next message the child sent. Throws the child's dtvr::Error, or one saying how the
  // child ended (a signal, an exit status, silence past the timeout).
  std::string message();
  // Exactly `size` bytes of the voxel stream into `out`.
  void voxels(uint8_t* out, size_t size);
  // The child said it is done and exited with status 0.
  void finish();
  // The shared mapping: what the child wrote there, once finish() returned.
  const uint8_t* shared() const { return shared_; }

 private:
  void read_exact(void* out, size_t size);
  char next_frame(uint64_t& size);
  [[noreturn]] void fail_child_error(uint64_t size);
  [[noreturn]] void fail_ended();
  [[noreturn]] void fail(const std::string& why);
  void reap(bool kill_first);
  void release_shared();

  std::string context_, library_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int status_ = 0;
  uint8_t* shared_ = nullptr;
  size_t shared_size_ = 0;
};

// How long the parent waits for the child's next byte (default 120 s; tests and fuzz
// targets shorten it). The clock restarts with each byte, so a large volume read slab
// by slab never times out while the library makes progress.
std::chrono::milliseconds isolated_read_timeout();
void set_isolated_read_timeout(std::chrono::milliseconds timeout);

}  // namespace dtvr
