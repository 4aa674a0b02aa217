// The compositing strategies against a serial front-to-back composite: every strategy,
// odd and even group sizes (n = 1..8), random visibility orders and roots, on the
// in-process communicator with one thread per rank; both compose backends; the byte
// counts the header documents; and a rank that never takes part.
#include <catch2/catch.hpp>

#include "tests/serial_composite.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <thread>

#include "comm/cl_compose_backend.h"
#include "comm/compositing.h"
#include "host/core/error.h"
#include "comm/local_communicator.h"
#include "comm/partition.h"

using namespace dtvr;

namespace {

// A premultiplied layer with transparent, opaque and in-between pixels.
Image random_layer(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image im(w, h);
  for (size_t i = 0; i < im.rgba.size(); i += 4) {
    const float pick = u(rng);
    const float a = pick < 0.2f ? 0.0f : pick > 0.9f ? 1.0f : u(rng);
    for (int c = 0; c < 3; ++c) im.rgba[i + c] = a * u(rng);
    im.rgba[i + 3] = a;
  }
  return im;
}

Image reference(const std::vector<Image>& layers, const std::vector<int>& order) {
  return dtvr::testing::serial_composite(layers, order);
}

float max_difference(const Image& a, const Image& b) {
  float d = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) d = std::max(d, std::fabs(a.rgba[i] - b.rgba[i]));
  return d;
}

// Runs fn(rank, comm) on n threads over one local group; returns each rank's error
// message ("" when none). Catch2's macros are not thread-safe: callers check afterwards.
std::vector<std::string> run_group(int n, const std::function<void(int, Communicator&)>& fn) {
  auto group = make_local_group(n);
  std::vector<std::string> errors(n);
  std::vector<std::thread> threads;
  for (int r = 0; r < n; ++r)
    threads.emplace_back([&, r] {
      try {
        fn(r, *group[r]);
      } catch (const std::exception& e) {
        errors[r] = e.what();
        group[r]->abort(e.what());  // so the others fail at once instead of timing out
      }
    });
  for (auto& t : threads) t.join();
  return errors;
}

struct Outcome {
  std::vector<Image> results;
  std::vector<CompositeStats> stats;
  std::vector<std::string> errors;
  uint64_t total_bytes() const {
    uint64_t b = 0;
    for (const CompositeStats& s : stats) b += s.bytes_sent;
    return b;
  }
};

using BackendFactory = std::function<std::unique_ptr<ComposeBackend>()>;

Outcome run_composite(const std::vector<Image>& layers, const std::vector<int>& order,
                      CompositeStrategy strategy, int root, const BackendFactory& make_backend,
                      WireFormat wire = WireFormat::Dense) {
  const int n = int(layers.size());
  Outcome out;
  out.results.resize(n);
  out.stats.resize(n);
  out.errors = run_group(n, [&](int r, Communicator& comm) {
    std::unique_ptr<ComposeBackend> backend = make_backend();
    out.results[r] = composite(comm, layers[r], order[r], strategy, root, *backend, &out.stats[r], wire);
  });
  return out;
}

BackendFactory cpu_backend() {
  return [] { return std::make_unique<CpuComposeBackend>(); };
}

// Each thread gets its own ClDevice: a device's queue and program cache are not shared
// safely between threads. The holder is the first base so the device outlives the
// backend's buffers and kernel.
struct DeviceHolder {
  std::unique_ptr<ClDevice> device;
};
struct ClBackendWithDevice : DeviceHolder, ClComposeBackend {
  explicit ClBackendWithDevice(const DeviceInfo& info)
      : DeviceHolder{std::make_unique<ClDevice>(info)}, ClComposeBackend(*device) {}
};
BackendFactory cl_backend() {
  static const DeviceInfo info = select_device("");
  return [] { return std::make_unique<ClBackendWithDevice>(info); };
}

void check_composite(int n, int w, int h, CompositeStrategy strategy, const BackendFactory& backend,
                     uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Image> layers;
  for (int r = 0; r < n; ++r) layers.push_back(random_layer(w, h, seed * 131 + r));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const int root = int(rng() % n);
  INFO("strategy " << composite_strategy_name(strategy) << ", n = " << n << ", " << w << "x" << h
                   << ", root " << root << ", seed " << seed);
  const Outcome out = run_composite(layers, order, strategy, root, backend);
  for (int r = 0; r < n; ++r) REQUIRE(out.errors[r] == "");
  const Image expect = reference(layers, order);
  REQUIRE(out.results[root].width == w);
  REQUIRE(out.results[root].height == h);
  CHECK(max_difference(out.results[root], expect) <= 1e-5f);
  for (int r = 0; r < n; ++r)
    if (r != root) CHECK(out.results[r].rgba.empty());
  const int pos = order[root];
  if (strategy == CompositeStrategy::ParallelPipeline && n <= 16)
    CHECK(out.total_bytes() == pipeline_bytes(w, h, n, pos));
  if (strategy == CompositeStrategy::DirectSend) CHECK(out.total_bytes() == direct_send_bytes(w, h, n, root));
  if (strategy == CompositeStrategy::Root) CHECK(out.total_bytes() == root_bytes(w, h, n));
}

}  // namespace

TEST_CASE("strategy names round-trip", "[comm]") {
  for (CompositeStrategy s : all_composite_strategies())
    CHECK(parse_composite_strategy(composite_strategy_name(s)) == s);
  CHECK(parse_composite_strategy("binary-swap") == CompositeStrategy::BinarySwap);
  CHECK_THROWS_WITH(parse_composite_strategy("tree"), Catch::Contains("auto, pipeline, direct, binary-swap or root"));
}

TEST_CASE("auto picks root up to 6 framelets, then binary swap at powers of two, else direct send", "[comm]") {
  CHECK(parse_composite_strategy("auto") == CompositeStrategy::Auto);
  for (int n : {1, 2, 4, 6}) CHECK(resolve_strategy(CompositeStrategy::Auto, n) == CompositeStrategy::Root);
  for (int n : {8, 16, 1024}) CHECK(resolve_strategy(CompositeStrategy::Auto, n) == CompositeStrategy::BinarySwap);
  for (int n : {7, 12, 17, 1000}) CHECK(resolve_strategy(CompositeStrategy::Auto, n) == CompositeStrategy::DirectSend);
  for (CompositeStrategy s : all_composite_strategies()) CHECK(resolve_strategy(s, 3) == s);
  // A composite asked for auto runs what it resolves to: root's bytes at 3, binary
  // swap's image at 8 (the same pixels as binary swap asked for by name).
  std::vector<Image> layers;
  for (int r = 0; r < 8; ++r) layers.push_back(random_layer(9, 7, 500 + r));
  const std::vector<Image> three(layers.begin(), layers.begin() + 3);
  const Outcome small = run_composite(three, {2, 0, 1}, CompositeStrategy::Auto, 1, cpu_backend());
  for (const std::string& e : small.errors) REQUIRE(e == "");
  CHECK(small.total_bytes() == root_bytes(9, 7, 3));
  const std::vector<int> order = {3, 5, 0, 2, 7, 1, 4, 6};
  const Outcome eight = run_composite(layers, order, CompositeStrategy::Auto, 0, cpu_backend());
  const Outcome swap = run_composite(layers, order, CompositeStrategy::BinarySwap, 0, cpu_backend());
  for (int r = 0; r < 8; ++r) REQUIRE((eight.errors[r] + swap.errors[r]) == "");
  CHECK(eight.total_bytes() == swap.total_bytes());
  CHECK(max_difference(eight.results[0], swap.results[0]) == 0.0f);
}

TEST_CASE("every strategy matches the serial front-to-back composite (CPU backend)", "[comm]") {
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {1, 2, 3, 4, 5, 7, 8})
      for (uint32_t seed = 1; seed <= 3; ++seed) {
        check_composite(n, 13, 11, s, cpu_backend(), seed + 10 * n);
        check_composite(n, 5, 3, s, cpu_backend(), seed + 10 * n);  // n > H: empty strips
      }
}

TEST_CASE("every strategy matches the serial composite on the OpenCL backend", "[comm][device]") {
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {1, 2, 3, 4, 5})
      check_composite(n, 17, 9, s, cl_backend(), 7 + n);
}

TEST_CASE("the OpenCL backend composes like the host one, both ways", "[comm][device]") {
  const Image a = random_layer(33, 7, 1), b = random_layer(33, 7, 2);
  const size_t n = 33 * 7;
  for (bool front : {false, true}) {
    CpuComposeBackend cpu;
    auto cl = cl_backend()();
    for (ComposeBackend* be : {static_cast<ComposeBackend*>(&cpu), cl.get()}) {
      be->load_layer(a.rgba.data(), n);
      be->compose(5, b.rgba.data(), n - 11, front);  // an offset piece, not the whole layer
    }
    Image x(33, 7), y(33, 7);
    cpu.read(0, n, x.rgba.data());
    cl->read(0, n, y.rgba.data());
    CHECK(max_difference(x, y) <= 1e-6f);
    CHECK(max_difference(x, a) > 0.01f);  // it did compose something
  }
}

TEST_CASE("binary swap on a power of two moves (m-1) images in the rounds", "[comm]") {
  // 16x8 = 128 pixels halve exactly for m up to 8: rounds move (m-1) S, the gather
  // S - S/m (the root keeps its own piece), plus the headers.
  for (int n : {2, 4, 8}) {
    std::vector<Image> layers;
    for (int r = 0; r < n; ++r) layers.push_back(random_layer(16, 8, 50 + r));
    std::vector<int> order(n);
    std::iota(order.rbegin(), order.rend(), 0);
    const Outcome out = run_composite(layers, order, CompositeStrategy::BinarySwap, 0, cpu_backend());
    const uint64_t S = 16 * 8 * 16;
    CHECK(out.total_bytes() == header_bytes(n) + (n - 1) * S + S - S / n);
    int log2n = 0;
    while ((1 << log2n) < n) ++log2n;
    CHECK(out.stats[0].steps == log2n + 1);
  }
}

TEST_CASE("pipeline steps: n-1 ring steps and the gather", "[comm]") {
  std::vector<Image> layers;
  for (int r = 0; r < 5; ++r) layers.push_back(random_layer(8, 8, r));
  const auto start = std::chrono::steady_clock::now();
  const Outcome out = run_composite(layers, {4, 2, 0, 1, 3}, CompositeStrategy::ParallelPipeline, 2,
                                    cpu_backend());
  const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  for (const CompositeStats& s : out.stats) {
    CHECK(s.steps == 5);
    // Each rank's own call, timed: some time passed, and no more than the whole run took.
    CHECK(s.ms > 0.0);
    CHECK(s.ms <= wall_ms);
  }
}

TEST_CASE("groups of more than 16 share headers by allgather and send only reached pieces", "[comm]") {
  // Beyond 16 ranks the headers take ceil(log2 n) rounds and direct send no longer
  // carries them in a piece to every rank; images and bytes must not change.
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {17, 23, 33}) {
      check_composite(n, 13, 40, s, cpu_backend(), 60 + n);
      check_composite(n, 7, 5, s, cpu_backend(), 70 + n);  // n > H: empty strips
    }
  // Framelets that reach a few strips: most pieces are empty and not sent, and each rank
  // must expect exactly the others it gets.
  const int n = 20, w = 16, h = 2 * n + 3;
  std::vector<Image> layers;
  for (int r = 0; r < n; ++r) {
    Image im(w, h);
    const Image full = random_layer(w, h, 800 + r);
    for (int y = 2 * r; y < 2 * r + 3; ++y) std::copy_n(full.pixel(0, y), size_t(w) * 4, im.pixel(0, y));
    layers.push_back(im);
  }
  std::vector<int> order(n);
  std::iota(order.rbegin(), order.rend(), 0);
  std::vector<PixelRect> windows;
  for (int r = 0; r < n; ++r) windows.push_back(PixelRect{0, 2 * r, w, 2 * r + 3});
  std::vector<Image> results(n);
  const auto errors = run_group(n, [&](int r, Communicator& comm) {
    CpuComposeBackend backend;
    results[r] = composite(comm, layers[r], order[r], CompositeStrategy::DirectSend, 0, backend, nullptr,
                           WireFormat::Dense, &windows[r]);
  });
  for (int r = 0; r < n; ++r) REQUIRE(errors[r] == "");
  CHECK(max_difference(results[0], reference(layers, order)) <= 1e-5f);
  const std::vector<Image> bad(n, Image(4, 4));
  std::vector<int> twice(n);
  std::iota(twice.begin(), twice.end(), 0);
  twice[7] = 3;
  for (CompositeStrategy s : all_composite_strategies()) {
    const Outcome out = run_composite(bad, twice, s, 0, cpu_backend());
    for (const std::string& e : out.errors) CHECK_THAT(e, Catch::Contains("both have order 3"));
  }
}

TEST_CASE("composite rejects orders that are not a permutation, on every rank", "[comm]") {
  std::vector<Image> layers(3, Image(4, 4));
  const Outcome out = run_composite(layers, {0, 2, 2}, CompositeStrategy::DirectSend, 0, cpu_backend());
  for (const std::string& e : out.errors) CHECK_THAT(e, Catch::Contains("both have order 2"));
  std::vector<Image> sizes = {Image(4, 4), Image(4, 5)};
  const Outcome bad = run_composite(sizes, {0, 1}, CompositeStrategy::BinarySwap, 0, cpu_backend());
  for (const std::string& e : bad.errors) CHECK_THAT(e, Catch::Contains("layer"));
}

TEST_CASE("the root strategy fails bad orders on every rank, by the root's verdict", "[comm]") {
  // Only the root sees the headers; without its verdict the others would return as if
  // all were well.
  std::vector<Image> layers(3, Image(4, 4));
  for (int root : {0, 2}) {
    const Outcome out = run_composite(layers, {1, 0, 1}, CompositeStrategy::Root, root, cpu_backend());
    for (const std::string& e : out.errors) CHECK_THAT(e, Catch::Contains("both have order 1"));
  }
}

TEST_CASE("composite_into rewrites every pixel of the root's image it reuses", "[comm]") {
  // Frame 0's windows are larger than frame 1's and the root's image is kept: what
  // frame 0 left outside frame 1's windows must not survive.
  const int w = 40, h = 24, n = 3;
  const std::vector<int> order = {2, 0, 1};
  for (CompositeStrategy s : all_composite_strategies()) {
    INFO(composite_strategy_name(s));
    std::vector<std::vector<Image>> layers(2);
    std::vector<std::vector<PixelRect>> windows(2);
    for (int r = 0; r < n; ++r) {
      windows[0].push_back(PixelRect{2 * r, 1, 30 + 3 * r, 22});
      windows[1].push_back(PixelRect{5 + 4 * r, 6, 15 + 4 * r, 12});
      for (int f = 0; f < 2; ++f) {
        Image im(w, h);
        const Image full = random_layer(w, h, 70 + 10 * f + r);
        for (int y = windows[f][r].y0; y < windows[f][r].y1; ++y)
          for (int x = windows[f][r].x0; x < windows[f][r].x1; ++x) std::copy_n(full.pixel(x, y), 4, im.pixel(x, y));
        layers[f].push_back(im);
      }
    }
    std::vector<Image> kept(n);
    std::vector<const float*> first_pixels(n);
    std::vector<std::vector<Image>> results(2, std::vector<Image>(n));
    const auto errors = run_group(n, [&](int r, Communicator& comm) {
      CpuComposeBackend backend;
      for (int f = 0; f < 2; ++f) {
        composite_into(kept[r], comm, layers[f][r], order[r], s, 1, backend, nullptr, WireFormat::Sparse,
                       &windows[f][r]);
        if (f == 0) first_pixels[r] = kept[r].rgba.data();
        results[f][r] = kept[r];
      }
    });
    for (int r = 0; r < n; ++r) REQUIRE(errors[r] == "");
    for (int f = 0; f < 2; ++f) CHECK(max_difference(results[f][1], reference(layers[f], order)) <= 1e-5f);
    CHECK(kept[1].rgba.data() == first_pixels[1]);  // the same pages, not a fresh image
    CHECK(kept[0].rgba.empty());
  }
}

TEST_CASE("a rank that never takes part makes the others fail within the timeout", "[comm]") {
  setenv("DTVR_COMM_TIMEOUT", "1", 1);
  auto group = make_local_group(3);
  unsetenv("DTVR_COMM_TIMEOUT");
  std::vector<std::string> errors(3);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int r : {0, 2})  // rank 1 is dead: it never calls composite
    threads.emplace_back([&, r] {
      try {
        CpuComposeBackend backend;
        composite(*group[r], Image(4, 4), r, CompositeStrategy::ParallelPipeline, 0, backend);
      } catch (const Error& e) {
        errors[r] = e.what();
      }
    });
  for (auto& t : threads) t.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  CHECK(errors[0] == "rank 0: no message from rank 1 (tag 896) within 1 s");
  CHECK_THAT(errors[2], Catch::Contains("rank 2: no message from rank 1"));
  CHECK(s < 3.0);
}

TEST_CASE("sparse wire formats composite the same image with bytes that follow the content", "[comm][wire]") {
  // Each layer covers only its own 6x5 window of a 40x30 image, as a brick's framelet does.
  const int w = 40, h = 30;
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {2, 3, 4}) {
      std::vector<Image> layers;
      for (int r = 0; r < n; ++r) {
        const Image full = random_layer(w, h, 300 + r);
        Image im(w, h);
        for (int y = 4 + 3 * r; y < 9 + 3 * r; ++y)
          for (int x = 5 + 7 * r; x < 11 + 7 * r; ++x)
            for (int c = 0; c < 4; ++c) im.rgba[(size_t(y) * w + x) * 4 + c] = full.rgba[(size_t(y) * w + x) * 4 + c];
        layers.push_back(im);
      }
      std::vector<int> order(n);
      std::iota(order.rbegin(), order.rend(), 0);
      INFO(composite_strategy_name(s) << ", n = " << n);
      const Image expect = reference(layers, order);
      const Outcome dense = run_composite(layers, order, s, 0, cpu_backend(), WireFormat::Dense);
      const Outcome sparse = run_composite(layers, order, s, 0, cpu_backend(), WireFormat::Sparse);
      const Outcome half = run_composite(layers, order, s, 0, cpu_backend(), WireFormat::Sparse16);
      for (int r = 0; r < n; ++r) REQUIRE((dense.errors[r] + sparse.errors[r] + half.errors[r]) == "");
      CHECK(max_difference(sparse.results[0], dense.results[0]) == 0.0f);  // lossless
      CHECK(max_difference(sparse.results[0], expect) <= 1e-5f);
      CHECK(max_difference(half.results[0], expect) <= 2e-3f);  // a few half roundings
      CHECK(max_difference(half.results[0], expect) > 0.0f);
      // n windows of 30 pixels out of 1200: the sparse messages carry a small fraction.
      CHECK(sparse.total_bytes() < dense.total_bytes() / 4);
      CHECK(half.total_bytes() < sparse.total_bytes());
    }
}

namespace {

// Layer r of `frame`: random pixels inside its window, zero outside; windows move
// between frames, so a backend reused across frames must clear what it dirtied before.
PixelRect test_window(int r, int frame) {
  return PixelRect{3 + 6 * r + frame, 2 + 3 * r + 2 * frame, 13 + 6 * r + frame, 9 + 3 * r + 3 * frame};
}
Image windowed_layer(int w, int h, const PixelRect& win, uint32_t seed) {
  const Image full = random_layer(w, h, seed);
  Image im(w, h);
  for (int y = win.y0; y < win.y1; ++y)
    for (int x = win.x0; x < win.x1; ++x)
      std::copy_n(full.pixel(x, y), 4, im.pixel(x, y));
  return im;
}

// Two frames on the same backends: each rank passes its window, or nothing (whole layers).
std::vector<Outcome> run_windowed(int n, CompositeStrategy s, const BackendFactory& make_backend, bool windows,
                                  WireFormat wire, std::vector<Image>* expect) {
  const int w = 48, h = 30;
  std::vector<Outcome> frames(2);
  for (Outcome& o : frames) o.results.resize(n), o.stats.resize(n);
  std::vector<int> order(n);
  std::iota(order.rbegin(), order.rend(), 0);
  std::swap(order[0], order[n - 1]);  // the ring and the visibility order differ
  std::vector<std::vector<Image>> layers(2);
  for (int f = 0; f < 2; ++f)
    for (int r = 0; r < n; ++r) layers[f].push_back(windowed_layer(w, h, test_window(r, f), 900 + 10 * f + r));
  const auto errors = run_group(n, [&](int r, Communicator& comm) {
    std::unique_ptr<ComposeBackend> backend = make_backend();
    for (int f = 0; f < 2; ++f) {
      const PixelRect win = test_window(r, f);
      frames[f].results[r] = composite(comm, layers[f][r], order[r], s, 1, *backend, &frames[f].stats[r], wire,
                                       windows ? &win : nullptr);
    }
  });
  for (int r = 0; r < n; ++r) REQUIRE(errors[r] == "");
  if (expect)
    for (int f = 0; f < 2; ++f) expect->push_back(reference(layers[f], order));
  return frames;
}

}  // namespace

TEST_CASE("valid rectangles give the same image bit for bit and send only what they reach", "[comm]") {
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {2, 3, 4, 5})
      for (WireFormat wire : {WireFormat::Dense, WireFormat::Sparse}) {
        INFO(composite_strategy_name(s) << ", n = " << n << ", " << wire_format_name(wire));
        std::vector<Image> expect;
        const auto whole = run_windowed(n, s, cpu_backend(), false, wire, &expect);
        const auto rects = run_windowed(n, s, cpu_backend(), true, wire, nullptr);
        for (int f = 0; f < 2; ++f) {
          CHECK(max_difference(rects[f].results[1], whole[f].results[1]) == 0.0f);
          CHECK(max_difference(rects[f].results[1], expect[f]) <= 1e-5f);
          // Dense: the windows cover a fifth of the image or less, and only binary swap's
          // row-clipped ranges carry the columns beside them.
          if (wire == WireFormat::Dense)
            CHECK(rects[f].total_bytes() < whole[f].total_bytes() / (s == CompositeStrategy::BinarySwap ? 1 : 3));
        }
      }
}

TEST_CASE("valid rectangles on the OpenCL backend, reused across frames", "[comm][device]") {
  for (CompositeStrategy s : all_composite_strategies())
    for (int n : {2, 3}) {
      INFO(composite_strategy_name(s) << ", n = " << n);
      std::vector<Image> expect;
      const auto rects = run_windowed(n, s, cl_backend(), true, WireFormat::Sparse, &expect);
      for (int f = 0; f < 2; ++f) CHECK(max_difference(rects[f].results[1], expect[f]) <= 1e-5f);
    }
}

TEST_CASE("composite_rect takes a framelet's packed pixels like the layer they come from", "[comm]") {
  const int w = 20, h = 12, n = 3;
  std::vector<Image> layers;
  std::vector<std::vector<float>> packed(n);
  for (int r = 0; r < n; ++r) {
    const PixelRect win = test_window(r, 0);
    layers.push_back(windowed_layer(w, h, intersect(win, whole_image(w, h)), 40 + r));
    const PixelRect v = intersect(win, whole_image(w, h));
    for (int y = v.y0; y < v.y1; ++y) packed[r].insert(packed[r].end(), layers[r].pixel(v.x0, y), layers[r].pixel(v.x1, y));
  }
  const std::vector<int> order = {2, 0, 1};
  std::vector<Image> out(n);
  const auto errors = run_group(n, [&](int r, Communicator& comm) {
    CpuComposeBackend backend;
    const PixelRect v = intersect(test_window(r, 0), whole_image(w, h));
    out[r] = composite_rect(comm, w, h, v, packed[r].data(), size_t(v.w()) * 4, order[r],
                            CompositeStrategy::ParallelPipeline, 0, backend);
  });
  for (int r = 0; r < n; ++r) REQUIRE(errors[r] == "");
  CHECK(max_difference(out[0], reference(layers, order)) <= 1e-5f);
  const auto bad = run_group(n, [&](int r, Communicator& comm) {
    CpuComposeBackend backend;
    const PixelRect v{0, 0, w + 1, 2};  // wider than the layer: refused on every rank
    composite(comm, layers[r], order[r], CompositeStrategy::DirectSend, 0, backend, nullptr, WireFormat::Dense, &v);
  });
  for (const std::string& e : bad) CHECK_THAT(e, Catch::Contains("valid rectangle outside"));
}
