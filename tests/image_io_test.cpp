// Tests of image output (SPEC §5): exact float EXR round trips, PNG compositing over the
// background with the sRGB curve, and atomic writes that leave no partial or temporary
// file behind on success, failure (a full disk as `ulimit -f`), SIGINT or SIGTERM.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "host/core/error.h"
#include "host/core/image.h"
#include "host/io/atomic_file.h"
#include "host/io/image_io.h"
#include "tests/test_images.h"

namespace fs = std::filesystem;

using dtvr::testing::read_png;
using dtvr::testing::set_pixel;
using TempDir = dtvr::testing::TempDir;
using Png = dtvr::testing::Pixels8;

TEST_CASE("EXR round-trips float RGBA exactly", "[image]") {
  TempDir dir;
  const dtvr::Image image = dtvr::testing::awkward_floats();
  const std::string path = dir.file("out.exr");
  dtvr::write_exr(image, path);
  CHECK(dtvr::testing::same_floats(dtvr::read_exr(path), image));
  CHECK(dir.listing() == std::set<std::string>{"out.exr"});
}

TEST_CASE("read_exr rejects missing files and missing channels", "[image]") {
  TempDir dir;
  const std::string missing = dir.file("missing.exr");
  CHECK_THROWS_WITH(dtvr::read_exr(missing), Catch::StartsWith(missing + ": cannot read EXR"));

  // An RGB file without alpha, written directly with OpenEXR.
  const std::string rgb = dir.file("rgb.exr");
  std::vector<float> pixels(2 * 2 * 3, 0.5f);
  Imf::Header header(2, 2);
  Imf::FrameBuffer frame;
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data() + c),
                                      3 * sizeof(float), 6 * sizeof(float)));
  }
  {
    Imf::OutputFile out(rgb.c_str(), header);
    out.setFrameBuffer(frame);
    out.writePixels(2);
  }
  CHECK_THROWS_WITH(dtvr::read_exr(rgb), Catch::StartsWith(rgb + ": cannot read EXR") &&
                                             Catch::Contains("missing channel A"));
}

TEST_CASE("PNG composites over the background and encodes sRGB", "[image]") {
  TempDir dir;
  dtvr::Image image(3, 2);
  set_pixel(image, 0, 0, 0.2f, 0.1f, 0.0f, 0.5f);    // premultiplied, half covered
  set_pixel(image, 1, 0, 0.002f, 0.0f, 1.0f, 1.0f);  // linear segment of the curve
  set_pixel(image, 0, 1, 2.0f, 2.0f, 2.0f, 1.0f);    // clamped; row 1 is the second row
  // Pixel (2, 0) stays transparent: the background shows.
  const glm::dvec4 background(0.4, 0.2, 0.6, 1.0);
  const std::string path = dir.file("out.png");
  dtvr::write_png(image, background, path);

  const Png png = read_png(path);
  REQUIRE(png.width == 3);
  REQUIRE(png.height == 2);
  // rgb = C + (1 - A) * bg = (0.4, 0.2, 0.3) -> sRGB 170, 124, 149.
  const unsigned char* p = png.pixel(0, 0);
  CHECK(int(p[0]) == 170);
  CHECK(int(p[1]) == 124);
  CHECK(int(p[2]) == 149);
  CHECK(int(p[3]) == 255);
  p = png.pixel(1, 0);
  CHECK(int(p[0]) == 7);  // 12.92 * 0.002 * 255 = 6.59
  CHECK(int(p[1]) == 0);
  CHECK(int(p[2]) == 255);
  p = png.pixel(2, 0);
  CHECK(int(p[0]) == 170);
  CHECK(int(p[1]) == 124);
  p = png.pixel(0, 1);
  CHECK(int(p[0]) == 255);
  CHECK(int(p[3]) == 255);
  CHECK(dir.listing() == std::set<std::string>{"out.png"});
}

TEST_CASE("PNG over a transparent background keeps coverage in alpha", "[image]") {
  TempDir dir;
  dtvr::Image image(1, 1);
  set_pixel(image, 0, 0, 0.3f, 0.0f, 0.0f, 0.6f);  // straight colour 0.5 at 60% coverage
  const std::string path = dir.file("clear.png");
  dtvr::write_png(image, glm::dvec4(0.0), path);
  const Png png = read_png(path);
  CHECK(int(png.pixel(0, 0)[0]) == 188);  // sRGB(0.5) * 255 = 187.5
  CHECK(int(png.pixel(0, 0)[3]) == 153);  // 0.6 * 255
}

TEST_CASE("write_image picks the format by extension", "[image]") {
  TempDir dir;
  dtvr::Image image(2, 2);
  set_pixel(image, 1, 1, 0.25f, 0.5f, 0.75f, 1.0f);
  dtvr::write_image(image, glm::dvec4(0, 0, 0, 1), dir.file("a.EXR"));
  CHECK(dtvr::read_exr(dir.file("a.EXR")).pixel(1, 1)[1] == 0.5f);
  dtvr::write_image(image, glm::dvec4(0, 0, 0, 1), dir.file("b.Png"));
  CHECK(read_png(dir.file("b.Png")).width == 2);

  const std::string jpg = dir.file("c.jpg");
  CHECK_THROWS_WITH(dtvr::write_image(image, glm::dvec4(0), jpg),
                    jpg + ": unsupported image extension (use .exr or .png)");
  CHECK(dir.listing() == std::set<std::string>{"a.EXR", "b.Png"});
}

TEST_CASE("failed writes throw and leave no file behind", "[image]") {
  TempDir dir;
  dtvr::Image image(2, 2);
  for (const std::string name : {"out.exr", "out.png"}) {
    INFO(name);
    // A folder that does not exist: the temporary cannot even be created.
    const std::string nowhere = dir.file("no_such_folder/" + name);
    CHECK_THROWS_WITH(dtvr::write_image(image, glm::dvec4(0), nowhere),
                      Catch::StartsWith(nowhere + ": cannot write "));
    CHECK_FALSE(fs::exists(nowhere));

    // A folder in the way of the target: the temporary is written, the rename fails,
    // and the temporary must be removed.
    const std::string blocked = dir.file("blocked_" + name);
    fs::create_directory(blocked);
    CHECK_THROWS_WITH(dtvr::write_image(image, glm::dvec4(0), blocked),
                      Catch::StartsWith(blocked + ": cannot write "));
    CHECK(fs::is_directory(blocked));

    // An empty image is refused before anything is written.
    const std::string empty = dir.file("empty_" + name);
    CHECK_THROWS_AS(dtvr::write_image(dtvr::Image(), glm::dvec4(0), empty), dtvr::Error);
    CHECK_FALSE(fs::exists(empty));
  }
  CHECK(dir.listing() == std::set<std::string>{"blocked_out.exr", "blocked_out.png"});
}

TEST_CASE("a successful write replaces an existing file", "[image]") {
  TempDir dir;
  const std::string path = dir.file("again.exr");
  dtvr::Image first(1, 1), second(1, 1);
  set_pixel(second, 0, 0, 1, 2, 3, 1);
  dtvr::write_exr(first, path);
  dtvr::write_exr(second, path);
  CHECK(dtvr::read_exr(path).pixel(0, 0)[2] == 3.0f);
  CHECK(dir.listing() == std::set<std::string>{"again.exr"});
}

namespace {

// Runs fn in a forked child; returns its wait status. The child ends with _exit(0) if
// fn returns, or 1 if fn throws, so a signal is the only other ending.
int in_child(const std::function<void()>& fn) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    // As in dtvr, which has no handlers of its own (Catch's would report the signal).
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    try {
      fn();
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

TEST_CASE("SIGINT or SIGTERM during a write removes the temporary and ends the process", "[image]") {
  for (const int sig : {SIGINT, SIGTERM}) {
    INFO("signal " << sig);
    TempDir dir;
    const std::string path = dir.file("out.bin");
    const int status = in_child([&] {
      dtvr::write_atomically(path, "test", [&](const std::string& temporary) {
        std::ofstream(temporary) << "half of the bytes";
        REQUIRE(fs::exists(temporary));
        ::raise(sig);  // as if Ctrl-C (or mpirun passing it on) came now
      });
    });
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);
    CHECK(dir.listing().empty());
  }
  // Outside a write the process's own handling stands: ignored stays ignored.
  TempDir dir;
  const int status = in_child([&] {
    std::signal(SIGTERM, SIG_IGN);
    dtvr::write_text_atomically(dir.file("a.txt"), "a");
    ::raise(SIGTERM);
  });
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  CHECK(dir.listing() == std::set<std::string>{"a.txt"});
}

TEST_CASE("a write past ulimit -f fails with the reason and leaves no file", "[image]") {
  TempDir dir;
  const std::string path = dir.file("big.exr");
  std::string error;
  const int status = in_child([&] {
    const rlimit limit{4096, 4096};  // bytes: far less than the image
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &limit) == 0);
    try {
      dtvr::Image noise(128, 128);  // does not compress below the limit
      for (size_t i = 0; i < noise.rgba.size(); ++i) noise.rgba[i] = float((i * 2654435761u) % 1000) / 1000.0f;
      dtvr::write_image(noise, glm::dvec4(0), path);
    } catch (const dtvr::Error& e) {
      const bool said_why = std::string(e.what()) == path + ": cannot write EXR: File too large";
      ::_exit(said_why ? 3 : 4);
    }
  });
  CHECK(WIFEXITED(status));  // not killed by SIGXFSZ
  CHECK(WEXITSTATUS(status) == 3);
  CHECK(dir.listing().empty());
}
