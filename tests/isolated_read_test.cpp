// Tests of crash isolation (host/io/isolated_read.h): whatever the child does — crash by
// a signal, abort, hang, exit early, throw, send too few or too many voxels, print, run
// out of address space — the parent gets one dtvr::Error line naming the context, and the
// parent's own signal handlers never run in the child.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "host/core/error.h"
#include "host/io/isolated_read.h"
#include "tests/error_of.h"
#include "tests/temp_dir.h"

using namespace dtvr;
using dtvr::testing::error_of;

namespace {

// The parent's side of one read of 8 voxel bytes after a header message.
std::string read_eight(const IsolatedRead::Work& work) {
  return error_of([&] {
    IsolatedRead child("f.h5: dataset '/d'", "libtest", work);
    const std::string header = child.message();
    CHECK(header == "header");
    uint8_t out[8] = {};
    child.voxels(out, sizeof out);
    child.finish();
  });
}

void send_header(ChildChannel& c) { c.send_message("header"); }

// Restores the timeout when a test that shortened it ends.
struct Timeout {
  std::chrono::milliseconds before = isolated_read_timeout();
  explicit Timeout(std::chrono::milliseconds t) { set_isolated_read_timeout(t); }
  ~Timeout() { set_isolated_read_timeout(before); }
};

}  // namespace

TEST_CASE("isolated read: a child that sends what was asked is read back", "[isolated]") {
  std::vector<uint8_t> got(1 << 22);
  IsolatedRead child("ctx", "libtest", [](ChildChannel& c) {
    std::vector<uint8_t> v(1 << 22);
    for (size_t i = 0; i < v.size(); ++i) v[i] = uint8_t(i * 7);
    c.send_message("header");
    c.send_voxels(v.data(), v.size() / 2);  // two frames, as a slab reader sends them
    c.send_voxels(v.data() + v.size() / 2, v.size() / 2);
  });
  const std::string header = child.message();
  CHECK(header == "header");
  child.voxels(got.data(), got.size());
  child.finish();
  size_t wrong = 0;
  for (size_t i = 0; i < got.size(); ++i) wrong += got[i] != uint8_t(i * 7);
  CHECK(wrong == 0);
}

TEST_CASE("isolated read: a box written into the shared mapping is read back after finish", "[isolated]") {
  const size_t n = 3 << 20;
  IsolatedRead child(
      "ctx", "libtest",
      [&](ChildChannel& c) {
        REQUIRE(c.shared_size() == n);
        for (size_t i = 0; i < n; ++i) c.shared()[i] = uint8_t(i * 13);
        c.send_progress();
      },
      n);
  child.finish();
  size_t wrong = 0;
  for (size_t i = 0; i < n; ++i) wrong += child.shared()[i] != uint8_t(i * 13);
  CHECK(wrong == 0);
  // A child that crashes after writing it: an error, and nothing to read.
  IsolatedRead crashed(
      "ctx", "libtest",
      [](ChildChannel& c) {
        c.shared()[0] = 1;
        std::raise(SIGBUS);
      },
      16);
  CHECK(error_of([&] { crashed.finish(); }) == "ctx: libtest crashed reading it (SIGBUS); the file is damaged");
  CHECK(crashed.shared() == nullptr);
}

TEST_CASE("isolated read: a crash, an abort or an exit of the child is one error line", "[isolated]") {
  CHECK(read_eight([](ChildChannel& c) {
          send_header(c);
          std::raise(SIGSEGV);
        }) == "f.h5: dataset '/d': libtest crashed reading it (SIGSEGV); the file is damaged");
  CHECK(read_eight([](ChildChannel&) { std::abort(); }) ==
        "f.h5: dataset '/d': libtest crashed reading it (SIGABRT); the file is damaged");
  CHECK(read_eight([](ChildChannel&) { ::_exit(3); }) ==
        "f.h5: dataset '/d': libtest failed reading it (its process exited with status 3); the file is damaged");
  CHECK(read_eight([](ChildChannel& c) {
          send_header(c);
          throw Error("f.h5: dataset '/d': no such\nthing");
        }) == "f.h5: dataset '/d': no such thing");  // the child's line, kept on one line
  CHECK(read_eight([](ChildChannel& c) {
          send_header(c);
          throw std::runtime_error("odd");
        }) == "f.h5: dataset '/d': odd");
}

TEST_CASE("isolated read: too few or too many voxels are an error", "[isolated]") {
  const uint8_t v[16] = {};
  CHECK(read_eight([&](ChildChannel& c) {
          send_header(c);
          c.send_voxels(v, 4);
        }).find("libtest's reader sent a corrupt voxel stream") != std::string::npos);
  CHECK(read_eight([&](ChildChannel& c) {
          send_header(c);
          c.send_voxels(v, 16);
        }).find("libtest's reader sent a corrupt voxel stream") != std::string::npos);
  CHECK(read_eight([&](ChildChannel& c) {
          send_header(c);
          c.send_voxels(v, 8);
          c.send_voxels(v, 1);
        }).find("libtest's reader sent more than was asked") != std::string::npos);
}

TEST_CASE("isolated read: a call after a failure fails at once", "[isolated]") {
  IsolatedRead child("ctx", "libtest", [](ChildChannel&) { std::abort(); });
  CHECK(error_of([&] { child.message(); }).find("(SIGABRT)") != std::string::npos);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(error_of([&] { child.finish(); }) == "ctx: libtest's reader has already failed");
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1));
}

TEST_CASE("isolated read: a child that hangs is killed after the timeout", "[isolated]") {
  const Timeout shorter(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(read_eight([](ChildChannel& c) {
          send_header(c);
          for (;;) ::pause();
        }) == "f.h5: dataset '/d': libtest made no progress reading it for 0.3 s; the file is damaged (or its disk stalled)");
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5));
  // Progress restarts the clock: 6 slabs 100 ms apart take longer than one timeout.
  CHECK(error_of([] {
          IsolatedRead child("ctx", "libtest", [](ChildChannel& c) {
            const uint8_t v[1] = {1};
            for (int i = 0; i < 6; ++i) {
              std::this_thread::sleep_for(std::chrono::milliseconds(100));
              c.send_voxels(v, 1);
            }
          });
          uint8_t out[6];
          child.voxels(out, 6);
          child.finish();
        }) == "(no error)");
}

namespace {
volatile sig_atomic_t g_parent_handler_ran = 0;
std::string g_marker;
void parent_handler(int) {
  // A handler of the parent's (Open MPI's backtrace printer, atomic_file's unlink) leaves
  // a mark if it runs in the child.
  const int fd = ::open(g_marker.c_str(), O_WRONLY | O_CREAT, 0600);
  if (fd >= 0) ::close(fd);
  g_parent_handler_ran = 1;
  ::_exit(9);
}
}  // namespace

TEST_CASE("isolated read: the parent's handlers and stderr stay out of the child", "[isolated]") {
  dtvr::testing::TempDir dir;
  g_marker = dir.file("handler_ran");
  struct sigaction mine {}, old_segv {}, old_term {};
  mine.sa_handler = parent_handler;
  sigaction(SIGSEGV, &mine, &old_segv);
  sigaction(SIGTERM, &mine, &old_term);
  // stderr to a file while the child prints there and crashes.
  const std::string err_file = dir.file("stderr.txt");
  std::fflush(stderr);
  const int saved = ::dup(STDERR_FILENO), file = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(file, STDERR_FILENO);
  const std::string message = read_eight([](ChildChannel&) {
    std::fprintf(stderr, "HDF5-DIAG: noise\n");
    ::write(STDERR_FILENO, "more noise\n", 11);
    std::raise(SIGSEGV);
  });
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  ::close(file);
  sigaction(SIGSEGV, &old_segv, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  CHECK(message.find("crashed reading it (SIGSEGV)") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(g_marker));
  CHECK(std::filesystem::file_size(err_file) == 0);
}

#if !defined(__SANITIZE_ADDRESS__)
TEST_CASE("isolated read: a huge allocation fails in the child, not in the machine", "[isolated]") {
  // 8 GiB past the 1 GiB headroom, never touched (so harmless where the limit would not
  // hold): refused by the child's address-space limit, whatever the overcommit policy.
  CHECK(read_eight([](ChildChannel& c) {
          send_header(c);
          std::unique_ptr<uint8_t[]> huge(new uint8_t[size_t(9) << 30]);
          c.send_voxels(huge.get(), 8);
        }) == "f.h5: dataset '/d': libtest ran out of memory reading it (the file is damaged?)");
}
#endif
