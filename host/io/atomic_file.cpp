#include "host/io/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "host/core/error.h"

namespace dtvr {

namespace {

// The temporary being written, for the signal handler below: a fixed buffer, since a
// handler may not allocate, and a flag set only once the path in it is complete.
char in_flight_path[4096];
volatile std::sig_atomic_t in_flight = 0;

// SIGINT or SIGTERM (Ctrl-C, or mpirun passing either on) while a temporary exists:
// remove it, then die of the signal as if no handler were there (SA_RESETHAND restored
// the default action; the raised signal arrives once the handler returns).
extern "C" void remove_in_flight_and_die(int sig) {
  if (in_flight) ::unlink(in_flight_path);
  ::raise(sig);
}

// While one temporary exists: the handler on SIGINT and SIGTERM where they would kill
// the process (a process that ignores them, as dtvr view's other ranks do, or handles
// them itself keeps its own way), and SIGXFSZ ignored, so that a write past
// `ulimit -f` fails with EFBIG, which is reported, instead of killing dtvr with the
// temporary left behind. One at a time (the mutex): the handler knows a single path.
class InFlightTemporary {
 public:
  explicit InFlightTemporary(const std::string& path) : lock_(mutex()) {
    std::snprintf(in_flight_path, sizeof in_flight_path, "%s", path.c_str());
    in_flight = path.size() < sizeof in_flight_path;  // a longer path is not cut to another
    struct sigaction remove {};
    remove.sa_handler = remove_in_flight_and_die;
    remove.sa_flags = SA_RESETHAND;
    sigemptyset(&remove.sa_mask);
    for (int i = 0; i < 2; ++i) {
      ::sigaction(kSignals[i], nullptr, &old_[i]);
      const bool default_action = !(old_[i].sa_flags & SA_SIGINFO) && old_[i].sa_handler == SIG_DFL;
      if (default_action) ::sigaction(kSignals[i], &remove, nullptr);
    }
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    ::sigaction(SIGXFSZ, &ignore, &old_[2]);
  }
  ~InFlightTemporary() {
    for (int i = 0; i < 3; ++i) ::sigaction(kSignals[i], &old_[i], nullptr);
    in_flight = 0;
  }
  InFlightTemporary(const InFlightTemporary&) = delete;
  InFlightTemporary& operator=(const InFlightTemporary&) = delete;

 private:
  static constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGXFSZ};
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  struct sigaction old_[3];
};

}  // namespace

void write_atomically(const std::string& path, const char* what,
                      const std::function<void(const std::string&)>& write_to) {
  // pid and counter keep concurrent writers (threads, MPI ranks on a shared disk) apart.
  static std::atomic<unsigned> counter{0};
  const std::string temporary =
      path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const std::string failed = path + ": cannot write " + what + ": ";
  std::error_code ignored;
  const InFlightTemporary guard(temporary);
  try {
    write_to(temporary);
  } catch (const std::exception& e) {
    std::filesystem::remove(temporary, ignored);
    throw Error(failed + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ignored);
    throw Error(failed + ec.message());
  }
}

void write_bytes_atomically(const std::string& path, const char* what,
                            const std::function<std::string()>& make_bytes) {
  write_atomically(path, what, [&](const std::string& temporary) {
    const std::string bytes = make_bytes();
    std::FILE* file = std::fopen(temporary.c_str(), "wb");
    if (!file) throw Error(std::strerror(errno));
    bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() &&
                   std::fflush(file) == 0;
    int error = errno;
    // A full disk may show only at close, so its result counts too.
    if (std::fclose(file) != 0 && written) written = false, error = errno;
    if (!written) throw Error(std::strerror(error));
  });
}

void write_text_atomically(const std::string& path, const std::string& text) {
  write_bytes_atomically(path, "file", [&] { return text; });
}

}  // namespace dtvr
