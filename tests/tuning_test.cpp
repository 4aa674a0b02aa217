// The tuning file of host/tuning.h (round trip, fallback, malformed files, the renderer's
// hook) and the kernels dtvr-micro times: each produces the right output on a small size
// (conversions round-trip, compositing and the shadow multiply against their formulas,
// the peak probes, and the per-slice kernels against the native baseline).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "host/slicing/brick.h"
#include "host/slicing/brick_renderer.h"
#include "host/cl/cl_runtime.h"
#include "host/core/error.h"
#include "bench/bench_kernels.h"
#include "bench/micro_slice.h"
#include "bench/micro_slice_run.h"
#include "host/io/procedural.h"
#include "host/cl/tuning.h"

using namespace dtvr;

namespace {

// A fresh path in the temporary folder, removed at the end of the scope.
struct TempPath {
  std::string path;
  explicit TempPath(const std::string& name)
      : path((std::filesystem::temp_directory_path() /
              ("dtvr_tuning_test_" + std::to_string(::getpid()) + "_" + name))
                 .string()) {
    std::filesystem::remove_all(path);
  }
  ~TempPath() { std::filesystem::remove_all(path); }
};

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Sets DTVR_TUNING_FILE for the scope, restoring the previous value.
struct TuningFileEnv {
  std::string old;
  bool had;
  explicit TuningFileEnv(const std::string& path) {
    const char* o = std::getenv("DTVR_TUNING_FILE");
    had = o != nullptr;
    if (had) old = o;
    setenv("DTVR_TUNING_FILE", path.c_str(), 1);
  }
  ~TuningFileEnv() { had ? setenv("DTVR_TUNING_FILE", old.c_str(), 1) : unsetenv("DTVR_TUNING_FILE"); }
};

DeviceInfo fake_device(const std::string& type) {
  DeviceInfo d;
  d.name = "Test Device";
  d.driver = "9.9";
  d.type = type;
  return d;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("tuning file: entries round-trip and keep each other", "[tuning]") {
  TempPath t("roundtrip");
  const std::string path = t.path + "/sub/tuning.json";  // the folder is created
  const KernelTuning a{8, 32, 4}, b{1, 64, 2}, c{16, 128, 1};
  store_tuning(path, "A | 1", a);
  store_tuning(path, "B | 2", b);
  CHECK(read_tuning(path, "A | 1") == std::optional<KernelTuning>(a));
  CHECK(read_tuning(path, "B | 2") == std::optional<KernelTuning>(b));
  store_tuning(path, "A | 1", c);  // replaces A, keeps B
  CHECK(read_tuning(path, "A | 1") == std::optional<KernelTuning>(c));
  CHECK(read_tuning(path, "B | 2") == std::optional<KernelTuning>(b));
  CHECK_FALSE(read_tuning(path, "C | 3").has_value());
}

TEST_CASE("tuning file: missing file or entry falls back to the defaults", "[tuning]") {
  TempPath t("fallback.json");
  CHECK_FALSE(read_tuning(t.path, "X | 1").has_value());
  TuningFileEnv env(t.path);
  CHECK(tuning_file_path() == t.path);
  CHECK(tuning_for(fake_device("CPU")) == (KernelTuning{16, 16, 8}));
  CHECK(tuning_for(fake_device("GPU")) == (KernelTuning{1, 16, 8}));
  const DeviceInfo cpu = fake_device("CPU");
  store_tuning(t.path, tuning_key(cpu), KernelTuning{4, 64, 2});
  CHECK(tuning_for(cpu) == (KernelTuning{4, 64, 2}));
  DeviceInfo updated = cpu;
  updated.driver = "10.0";  // a new driver is a new key: defaults until tuned again
  CHECK(tuning_for(updated) == (KernelTuning{16, 16, 8}));
}

TEST_CASE("tuning file: malformed files are one clear error", "[tuning]") {
  TempPath t("malformed.json");
  write_file(t.path, "{\"devices\": {\"X | 1\": {\"vector_width\": 8,");
  std::string e = error_of([&] { read_tuning(t.path, "X | 1"); });
  CHECK(e.find(t.path) != std::string::npos);
  CHECK(e.find("not valid JSON") != std::string::npos);
  CHECK(e.find('\n') == std::string::npos);

  write_file(t.path, "[1, 2]");
  CHECK(error_of([&] { read_tuning(t.path, "X | 1"); }).find("expected {\"devices\"") != std::string::npos);

  write_file(t.path, R"({"devices": {"X | 1": {"vector_width": 3, "local_x": 16, "local_y": 8}}})");
  CHECK(error_of([&] { read_tuning(t.path, "X | 1"); }).find("vector_width must be 1, 4, 8 or 16") !=
        std::string::npos);
  write_file(t.path, R"({"devices": {"X | 1": {"vector_width": 4, "local_x": "16", "local_y": 8}}})");
  CHECK(error_of([&] { read_tuning(t.path, "X | 1"); }).find("local_x: expected an integer") != std::string::npos);
  // An entry of another device is not checked against this one, but the file is parsed.
  CHECK_FALSE(read_tuning(t.path, "Y | 2").has_value());
  CHECK(error_of([&] { store_tuning(t.path, "X | 1", KernelTuning{16, 0, 8}); }).find("local_x must be") !=
        std::string::npos);
}

TEST_CASE("BrickRenderer reads the tuning file only for settings left to auto", "[tuning][device]") {
  TempPath t("hook.json");
  write_file(t.path, "not json");
  TuningFileEnv env(t.path);
  ClDevice device(select_device(""));
  const Volume volume = make_procedural("sphere", glm::ivec3(8));
  const Brick brick = make_bricks(volume, glm::ivec3(1))[0];
  BrickRendererOptions given;
  given.vector_width = 4;
  given.local_x = 16;
  given.local_y = 4;
  CHECK_NOTHROW(BrickRenderer(device, volume, brick, given));
  BrickRendererOptions automatic;  // 0 = auto: reads the (broken) file
  CHECK(error_of([&] { BrickRenderer(device, volume, brick, automatic); }).find("not valid JSON") !=
        std::string::npos);
  given.local_y = 0;
  CHECK(error_of([&] { BrickRenderer(device, volume, brick, given); }).find("not valid JSON") != std::string::npos);
}

namespace {

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

// Runs `k` over n work-items (rounded up to 64) and waits.
void run1d(ClDevice& d, cl::Kernel& k, size_t n) {
  d.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(round_up(n, 64)), cl::NDRange(64));
  d.queue().finish();
}

cl::Buffer upload(ClDevice& d, const void* data, size_t bytes) {
  return cl::Buffer(d.context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data));
}

template <class T>
std::vector<T> download(ClDevice& d, cl::Buffer& b, size_t n) {
  std::vector<T> out(n);
  d.queue().enqueueReadBuffer(b, CL_TRUE, 0, n * sizeof(T), out.data());
  return out;
}

std::vector<float> random_floats(size_t n, float lo, float hi, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

}  // namespace

TEST_CASE("conversion kernels: RGBA8 quantisation and half round trip", "[micro][device]") {
  ClDevice d(select_device(""));
  const int n = 1000;  // not a multiple of the work-group: the bounds check matters
  std::vector<float> planes[4];
  for (int c = 0; c < 4; ++c) planes[c] = random_floats(n, -0.5f, 1.5f, 10 + c);  // outside [0, 1] too
  planes[0][0] = 0.5f / 255.0f;  // a tie: rounds up
  cl::Buffer in[4];
  for (int c = 0; c < 4; ++c) in[c] = upload(d, planes[c].data(), n * 4);
  std::vector<uint8_t> sentinel(round_up(n, 64) * 4, 77);
  cl::Buffer rgba = upload(d, sentinel.data(), sentinel.size());
  cl::Kernel k = bench_kernel(d, "convert.cl", "", "planes_to_rgba8");
  for (int c = 0; c < 4; ++c) k.setArg(c, in[c]);
  k.setArg(4, rgba);
  k.setArg(5, n);
  run1d(d, k, n);
  const std::vector<uint8_t> out = download<uint8_t>(d, rgba, sentinel.size());
  int wrong = 0;
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 4; ++c) {
      const float v = std::min(std::max(planes[c][i], 0.0f), 1.0f) * 255.0f;
      wrong += out[4 * i + c] != uint8_t(std::floor(v + 0.5f));
    }
  CHECK(wrong == 0);
  CHECK(out[0] == 1);
  CHECK(out[4 * n] == 77);  // nothing written past n

  // float -> half -> float: within half precision (2^-11 relative), exact for halves.
  std::vector<float> values = random_floats(n, -1000.0f, 1000.0f, 3);
  values[1] = 0.5f;
  values[2] = -2.0f;
  cl::Buffer f = upload(d, values.data(), n * 4);
  cl::Buffer h(d.context(), CL_MEM_READ_WRITE, n * 2);
  cl::Buffer back(d.context(), CL_MEM_READ_WRITE, n * 4);
  cl::Kernel to_half = bench_kernel(d, "convert.cl", "", "float_to_half");
  to_half.setArg(0, f);
  to_half.setArg(1, h);
  to_half.setArg(2, n);
  run1d(d, to_half, n);
  cl::Kernel from_half = bench_kernel(d, "convert.cl", "", "half_to_float");
  from_half.setArg(0, h);
  from_half.setArg(1, back);
  from_half.setArg(2, n);
  run1d(d, from_half, n);
  const std::vector<float> r = download<float>(d, back, n);
  double worst = 0;
  for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(double(r[i]) - values[i]) / std::abs(values[i]));
  CHECK(worst <= 1.0 / 2048);
  CHECK(worst > 0);  // random floats are not all halves: the conversion really rounds
  CHECK(r[1] == 0.5f);
  CHECK(r[2] == -2.0f);
}

TEST_CASE("conversion kernels: voxels to float", "[micro][device]") {
  ClDevice d(select_device(""));
  const int n = 300;
  std::vector<uint16_t> v(n);
  for (int i = 0; i < n; ++i) v[i] = uint16_t(i * 217);
  cl::Buffer in = upload(d, v.data(), n * 2);
  cl::Buffer out(d.context(), CL_MEM_READ_WRITE, n * 4);
  cl::Kernel k = bench_kernel(d, "convert.cl", "-DVOXEL_T=ushort", "voxels_to_float");
  k.setArg(0, in);
  k.setArg(1, out);
  k.setArg(2, 0.5f);
  k.setArg(3, 1.0f);
  k.setArg(4, n);
  run1d(d, k, n);
  const std::vector<float> r = download<float>(d, out, n);
  int wrong = 0;
  for (int i = 0; i < n; ++i) wrong += r[i] != float(v[i]) * 0.5f + 1.0f;
  CHECK(wrong == 0);
}

TEST_CASE("compose_into and multiply_rect match their formulas", "[micro][device]") {
  ClDevice d(select_device(""));
  const int n = 500, offset = 37, layer_px = 600;
  std::vector<float> layer = random_floats(layer_px * 4, 0.0f, 1.0f, 5), incoming = random_floats(n * 4, 0.0f, 1.0f, 6);
  for (int front : {0, 1}) {
    cl::Buffer l = upload(d, layer.data(), layer.size() * 4), in = upload(d, incoming.data(), incoming.size() * 4);
    cl::Kernel k = d.kernel("composite.cl", "", "compose_into");
    k.setArg(0, l);
    k.setArg(1, offset);
    k.setArg(2, in);
    k.setArg(3, n);
    k.setArg(4, front);
    run1d(d, k, n);
    const std::vector<float> r = download<float>(d, l, layer.size());
    double worst = 0;
    for (int p = 0; p < layer_px; ++p)
      for (int c = 0; c < 4; ++c) {
        const float old = layer[4 * p + c];
        float want = old;
        if (p >= offset && p < offset + n) {
          const float* A = front ? &incoming[4 * (p - offset)] : &layer[4 * p];
          const float* B = front ? &layer[4 * p] : &incoming[4 * (p - offset)];
          want = A[c] + (1.0f - A[3]) * B[c];
        }
        worst = std::max(worst, double(std::abs(r[4 * p + c] - want)));
      }
    CHECK(worst < 1e-6);
  }

  const int lw = 70, lh = 40, x0 = 5, y0 = 7, w = 33, h = 21;
  std::vector<float> light = random_floats(lw * lh, 0.0f, 1.0f, 7), map = random_floats(w * h, 0.0f, 1.0f, 8);
  cl::Buffer lb = upload(d, light.data(), light.size() * 4), mb = upload(d, map.data(), map.size() * 4);
  cl::Kernel m = d.kernel("shadow.cl", "", "multiply_rect");
  m.setArg(0, lb);
  m.setArg(1, lw);
  m.setArg(2, mb);
  m.setArg(3, x0);
  m.setArg(4, y0);
  m.setArg(5, w);
  m.setArg(6, h);
  d.queue().enqueueNDRangeKernel(m, cl::NullRange, cl::NDRange(round_up(w, 16), round_up(h, 8)), cl::NDRange(16, 8));
  const std::vector<float> r = download<float>(d, lb, light.size());
  int wrong = 0;
  for (int j = 0; j < lh; ++j)
    for (int i = 0; i < lw; ++i) {
      const bool inside = i >= x0 && i < x0 + w && j >= y0 && j < y0 + h;
      const float want = inside ? light[j * lw + i] * map[(j - y0) * w + (i - x0)] : light[j * lw + i];
      wrong += r[j * lw + i] != want;
    }
  CHECK(wrong == 0);
}

TEST_CASE("peak probes compute what they claim", "[micro][device]") {
  ClDevice d(select_device(""));
  const int n = 256;  // float4 elements
  std::vector<float> a = random_floats(n * 4, -1.0f, 1.0f, 1), b = random_floats(n * 4, -1.0f, 1.0f, 2);
  cl::Buffer ba = upload(d, a.data(), a.size() * 4), bb = upload(d, b.data(), b.size() * 4);
  cl::Buffer bc(d.context(), CL_MEM_READ_WRITE, a.size() * 4);
  cl::Kernel triad = bench_kernel(d, "peak.cl", "-DT=float4", "triad");
  triad.setArg(0, ba);
  triad.setArg(1, bb);
  triad.setArg(2, bc);
  triad.setArg(3, 3.0f);
  run1d(d, triad, n);
  std::vector<float> c = download<float>(d, bc, a.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, double(std::abs(c[i] - (a[i] + 3.0f * b[i]))));
  CHECK(worst < 1e-6);
  cl::Kernel copy = bench_kernel(d, "peak.cl", "-DT=float4", "copy");
  copy.setArg(0, bb);
  copy.setArg(1, bc);
  run1d(d, copy, n);
  CHECK(download<float>(d, bc, a.size()) == b);

  // 8 chains x = x * m + c, 16 iterations, summed; work-item i starts at i .. i + 7.
  cl::Kernel fma = bench_kernel(d, "peak.cl", "-DT=float -DFMA_ITERATIONS=16", "fma_chain");
  fma.setArg(0, bc);
  fma.setArg(1, 0.5f);
  fma.setArg(2, 1.0f);
  run1d(d, fma, 64);
  c = download<float>(d, bc, 64);
  worst = 0;
  for (int i = 0; i < 64; ++i) {
    double sum = 0;
    for (int chain = 0; chain < 8; ++chain) {
      double x = i + chain;
      for (int k = 0; k < 16; ++k) x = x * 0.5 + 1.0;
      sum += x;
    }
    worst = std::max(worst, std::abs(c[i] - sum) / sum);
  }
  CHECK(worst < 1e-5);
}

TEST_CASE("per-slice kernels match the native baseline", "[micro][device]") {
  ClDevice d(select_device(""));
  for (VoxelType type : {VoxelType::UInt8, VoxelType::Float32}) {
    SliceFixture f(d, SliceCaseSpec{48, 32, type});
    const int k = f.middle_slice();
    for (int vw : {1, 16}) {
      const KernelTuning t{vw, 16, 8};
      f.run_eye(k, t);
      f.run_native_eye(k);
      double worst = 0, alpha_sum = 0;
      for (int c = 0; c < 4; ++c) {
        const std::vector<float> dev = f.device_eye(c);
        const std::vector<float>& nat = f.native_eye(c);
        REQUIRE(dev.size() == nat.size());
        for (size_t i = 0; i < dev.size(); ++i) worst = std::max(worst, double(std::abs(dev[i] - nat[i])));
        if (c == 3)
          for (float a : nat) alpha_sum += a;
      }
      INFO("type " << voxel_type_name(type) << ", " << vw << " lanes");
      CHECK(alpha_sum > 0.5);  // the slice does show material
      CHECK(worst < 1e-4);
      CHECK(f.eye_samples(k, t) > 0);

      f.run_light(k, t);
      f.run_native_light(k);
      const std::vector<float> dev = f.device_light();
      const std::vector<float>& nat = f.native_light();
      double lworst = 0, attenuated = 0;
      for (size_t i = 0; i < dev.size(); ++i) {
        lworst = std::max(lworst, double(std::abs(dev[i] - nat[i])));
        attenuated += 1.0 - nat[i];
      }
      CHECK(attenuated > 0.1);
      CHECK(lworst < 1e-5);
    }
  }
}

// dtvr-micro's slice_run rows (bench/micro_slice_run.h): the timed launches are every plane's
// eye and light launch after the first, in queue order (bench/slice_threads.py reads them
// as disjoint windows), the span covers them, and the samples counted are the timed
// planes' only: with one timed plane, those that plane takes from the start values (one
// plane before it cannot terminate a ray on this phantom), whatever the classification.
TEST_CASE("slice runs time and count the planes after the first", "[micro][device]") {
  ClDevice d(select_device(""));
  SliceFixture f(d, SliceCaseSpec{48, 32, VoxelType::UInt8});
  const KernelTuning t{16, 16, 8};
  const int first = f.middle_slice() - 4;
  for (bool pre : {false, true}) {
    INFO((pre ? "pre-integrated" : "post-classified"));
    SliceRun run(d, f, t, pre, first, 5);
    const double s = run.run();
    const auto& l = run.last_launches();
    REQUIRE(l.size() == 8);
    for (size_t i = 0; i < l.size(); ++i) {
      CHECK(l[i].first <= l[i].second);
      if (i + 1 < l.size()) CHECK(l[i].second <= l[i + 1].first);
    }
    CHECK(s == Approx((l.back().second - l.front().first) * 1e-9).epsilon(1e-6));
    CHECK(run.last_eye_s() + run.last_light_s() <= s * (1 + 1e-9));
    SliceRun one(d, f, t, pre, first + 3, 2);
    CHECK(one.eye_samples() == f.eye_samples(first + 4, t));
    CHECK(one.light_samples() == f.light_samples(first + 4, t));
    CHECK(one.eye_samples() > 0);
    CHECK(one.light_samples() > 0);
  }
}
