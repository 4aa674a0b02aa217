// A library's reader in a child process (host/io/isolated_read.h). The pipe carries
// frames: a tag byte, a 64-bit size, then that many bytes. Tags: 'M' a message, 'V'
// voxel bytes, 'P' progress (no bytes), 'E' the child's error line, 'D' done.
#include "host/io/isolated_read.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <new>
#include <utility>

#include "host/core/error.h"

#if defined(__SANITIZE_ADDRESS__)
#define DTVR_ISOLATED_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DTVR_ISOLATED_ASAN 1
#endif
#endif
#ifdef DTVR_ISOLATED_ASAN
#include <sanitizer/common_interface_defs.h>
#endif

namespace dtvr {
namespace {

std::atomic<long long> g_timeout_ms{120000};

constexpr uint64_t kMaxMessage = 1 << 20;  // a header or an error line; anything longer is corrupt

// --- the child ---

// Default actions, nothing blocked: a crash ends the child by its signal, which the
// parent reports, rather than in a handler the parent installed (Open MPI's backtrace
// printer, atomic_file's unlink of the parent's temporary).
void reset_signals() {
  sigset_t none;
  sigemptyset(&none);
  pthread_sigmask(SIG_SETMASK, &none, nullptr);
  for (int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXFSZ, SIGALRM})
    std::signal(s, SIG_DFL);
#ifdef DTVR_ISOLATED_ASAN
  // A sanitizer report in the library ends the child like a crash; libFuzzer's death
  // callback, inherited, would otherwise save the parent's input as a crash of its own.
  __sanitizer_set_death_callback(nullptr);
#endif
}

// stdout and stderr to /dev/null, every other descriptor but the pipe closed: the
// library's printing is not dtvr's error line, and another thread's pipe must see its
// end of file when its own child exits, not when this one does.
void detach_descriptors(int keep) {
  const int nul = ::open("/dev/null", O_WRONLY);
  if (nul >= 0) {
    ::dup2(nul, STDOUT_FILENO);
    ::dup2(nul, STDERR_FILENO);
  }
  if (keep > 3) ::close_range(3, unsigned(keep - 1), 0);
  ::close_range(unsigned(keep + 1), ~0U, 0);
}

uint64_t address_space_bytes() {
  unsigned long long pages = 0;
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (f && std::fscanf(f, "%llu", &pages) != 1) pages = 0;
  if (f) std::fclose(f);
  return uint64_t(pages) * uint64_t(::sysconf(_SC_PAGESIZE));
}

void limit_address_space(uint64_t limit) {
#ifndef DTVR_ISOLATED_ASAN
  rlimit r{};
  if (::getrlimit(RLIMIT_AS, &r) != 0) return;
  r.rlim_cur = r.rlim_max == RLIM_INFINITY ? rlim_t(limit) : std::min(r.rlim_max, rlim_t(limit));
  ::setrlimit(RLIMIT_AS, &r);
#else
  (void)limit;
#endif
}

struct ChildSetup {
  const std::string& context;
  const std::string& library;
  uint64_t headroom;
};

[[noreturn]] void child_main(int fd, const ChildSetup& setup, ChildChannel& channel, const IsolatedRead::Work& work) {
  reset_signals();
  detach_descriptors(fd);
  channel.vm_at_start = address_space_bytes();
  channel.allow_memory(setup.headroom);
  std::string line;
  try {
    work(channel);
    channel.send_frame('D', nullptr, 0);
    ::_exit(0);
  } catch (const Error& e) {
    line = e.what();
  } catch (const std::bad_alloc&) {
    line = setup.context + ": " + setup.library + " ran out of memory reading it (the file is damaged?)";
  } catch (const std::exception& e) {
    line = setup.context + ": " + e.what();
  }
  channel.send_frame('E', line.data(), line.size());
  ::_exit(0);
}

void write_all(int fd, const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(4);  // the parent is gone or gave up
    p += n;
    size -= size_t(n);
  }
}

// --- the parent ---

std::string signal_name(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

// The child's line, as one printable line however the child's memory was damaged.
std::string printable_line(std::string text) {
  for (char& c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  return text;
}

}  // namespace

void ChildChannel::send_frame(char tag, const void* data, size_t size) {
  uint8_t head[9];
  head[0] = uint8_t(tag);
  const uint64_t n = size;
  std::memcpy(head + 1, &n, sizeof n);
  write_all(fd_, head, sizeof head);
  if (size) write_all(fd_, data, size);
}

void ChildChannel::send_message(const std::string& bytes) { send_frame('M', bytes.data(), bytes.size()); }

void ChildChannel::send_voxels(const uint8_t* data, size_t size) { send_frame('V', data, size); }

void ChildChannel::allow_memory(uint64_t bytes) { limit_address_space(vm_at_start + bytes); }

IsolatedRead::IsolatedRead(std::string context, std::string library, const Work& work, size_t shared_bytes,
                           uint64_t memory_headroom)
    : context_(std::move(context)), library_(std::move(library)) {
  if (shared_bytes > 0) {
    void* m = ::mmap(nullptr, shared_bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) fail("cannot map " + std::to_string(shared_bytes) + " bytes to read it into");
    shared_ = static_cast<uint8_t*>(m);
    shared_size_ = shared_bytes;
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) fail("cannot make a pipe to read it: " + std::string(std::strerror(errno)));
  ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);  // fewer wake-ups per MiB of voxels; a hint only
  pid_ = ::fork();
  if (pid_ == 0) {
    ::close(fds[0]);
    ChildChannel channel(fds[1]);
    channel.set_shared(shared_, shared_size_);
    child_main(fds[1], ChildSetup{context_, library_, memory_headroom}, channel, work);
  }
  ::close(fds[1]);
  fd_ = fds[0];
  if (pid_ < 0) fail("cannot start a process to read it: " + std::string(std::strerror(errno)));
}

IsolatedRead::~IsolatedRead() {
  if (fd_ >= 0) ::close(fd_);
  reap(true);
  release_shared();
}

void IsolatedRead::release_shared() {
  if (shared_) ::munmap(shared_, shared_size_);
  shared_ = nullptr;
}

void IsolatedRead::reap(bool kill_first) {
  if (pid_ <= 0) return;
  if (kill_first) ::kill(pid_, SIGKILL);
  while (::waitpid(pid_, &status_, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
}

void IsolatedRead::fail(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  reap(true);
  release_shared();
  throw Error(context_ + ": " + why);
}

// End of file before the child was done: it died or exited. Say how.
void IsolatedRead::fail_ended() {
  reap(false);
  if (WIFSIGNALED(status_))
    fail(library_ + " crashed reading it (" + signal_name(WTERMSIG(status_)) + "); the file is damaged");
  if (WIFEXITED(status_) && WEXITSTATUS(status_) != 0)
    fail(library_ + " failed reading it (its process exited with status " + std::to_string(WEXITSTATUS(status_)) +
         "); the file is damaged");
  fail(library_ + " ended without reading it (the file is damaged?)");
}

void IsolatedRead::read_exact(void* out, size_t size) {
  // After a failure the pipe is closed: a caller that goes on gets the error again at once
  // (poll would wait out the whole timeout on a closed descriptor).
  if (fd_ < 0) throw Error(context_ + ": " + library_ + "'s reader has already failed");
  auto* p = static_cast<uint8_t*>(out);
  while (size > 0) {
    pollfd pfd{fd_, POLLIN, 0};
    const long long timeout = g_timeout_ms.load();
    const int ready = ::poll(&pfd, 1, int(std::min<long long>(timeout, 1 << 30)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%g", double(timeout) / 1000.0);
      fail(library_ + " made no progress reading it for " + seconds + " s; the file is damaged (or its disk stalled)");
    }
    const ssize_t n = ::read(fd_, p, size);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) fail_ended();
    p += n;
    size -= size_t(n);
  }
}

void IsolatedRead::fail_child_error(uint64_t size) {
  if (size > kMaxMessage) fail(library_ + "'s reader sent a corrupt answer (the file is damaged)");
  std::string line(size_t(size), '\0');
  read_exact(line.data(), line.size());
  ::close(fd_);
  fd_ = -1;
  reap(false);
  throw Error(printable_line(line));
}

// The next frame but progress frames, which only restart the timeout.
char IsolatedRead::next_frame(uint64_t& size) {
  uint8_t head[9];
  do {
    read_exact(head, sizeof head);
    std::memcpy(&size, head + 1, sizeof size);
  } while (head[0] == 'P' && size == 0);
  if (head[0] == 'E') fail_child_error(size);
  return char(head[0]);
}

std::string IsolatedRead::message() {
  uint64_t size = 0;
  if (next_frame(size) != 'M' || size > kMaxMessage)
    fail(library_ + "'s reader sent a corrupt answer (the file is damaged)");
  std::string bytes(size_t(size), '\0');
  read_exact(bytes.data(), bytes.size());
  return bytes;
}

void IsolatedRead::voxels(uint8_t* out, size_t size) {
  while (size > 0) {
    uint64_t n = 0;
    if (next_frame(n) != 'V' || n > size)
      fail(library_ + "'s reader sent a corrupt voxel stream (the file is damaged)");
    read_exact(out, size_t(n));
    out += n;
    size -= size_t(n);
  }
}

void IsolatedRead::finish() {
  uint64_t size = 0;
  if (next_frame(size) != 'D' || size != 0) fail(library_ + "'s reader sent more than was asked (the file is damaged)");
  reap(false);
  if (!WIFEXITED(status_) || WEXITSTATUS(status_) != 0) fail_ended();
}

std::chrono::milliseconds isolated_read_timeout() { return std::chrono::milliseconds(g_timeout_ms.load()); }

void set_isolated_read_timeout(std::chrono::milliseconds timeout) { g_timeout_ms = timeout.count(); }

}  // namespace dtvr
