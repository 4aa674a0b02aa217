// Peak probes and the buffer kernels of dtvr-micro: each case owns its device buffers
// from prepare() to release(), so that a full sweep never holds more than one case's.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "bench/bench_kernels.h"
#include "bench/median.h"
#include "bench/micro_cases.h"

namespace dtvr {

const double kEyeSampleFlops = 154, kLightSampleFlops = 70;

double MicroCase::median_s() const { return median(seconds); }

double MicroCase::min_s() const {
  return seconds.empty() ? 0 : *std::min_element(seconds.begin(), seconds.end());
}

namespace {

// Device time of one profiled launch of `k` over `global` (NullRange local: the runtime picks).
double timed_launch(ClDevice& d, cl::Kernel& k, const cl::NDRange& global,
                    const cl::NDRange& local = cl::NullRange) {
  cl::Event e;
  d.queue().enqueueNDRangeKernel(k, cl::NullRange, global, local, nullptr, &e);
  e.wait();
  return event_span_ms(e, e) * 1e-3;
}

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

// Work-group size of the 1D kernels. Left to the runtime, PoCL picks tiny groups for
// large ranges, and at ~7 ns per group (../shared/POCL.md) that alone halves the copy's
// bandwidth; 256 is also a good size on GPUs.
constexpr size_t kGroup = 256;

// State shared by a case's prepare, run and release.
struct Buffers {
  std::vector<cl::Buffer> b;
  cl::Kernel k;
  cl::NDRange global, local = cl::NullRange;
  std::vector<float> host;
};

std::shared_ptr<MicroCase> make_case(const std::string& name, const std::string& group,
                                     const std::string& unit, int iterations) {
  auto c = std::make_shared<MicroCase>();
  c->name = name;
  c->group = group;
  c->unit = unit;
  c->iterations = iterations;
  return c;
}

// A kernel case over `n` elements whose buffers `sizes` (bytes) prepare() allocates,
// filled with `fill`, the kernel's arguments set by `args`.
void kernel_case(ClDevice& d, std::shared_ptr<MicroCase> c, const std::string& file,
                 const std::string& defines, const std::string& kernel, std::vector<size_t> sizes,
                 std::function<void(Buffers&)> args, cl::NDRange global, cl::NDRange local,
                 std::vector<std::shared_ptr<MicroCase>>& out) {
  auto s = std::make_shared<Buffers>();
  c->prepare = [&d, s, file, defines, kernel, sizes, args, global, local](MicroCase&) {
    s->k = bench_kernel(d, file, defines, kernel);
    for (size_t bytes : sizes) {
      s->b.emplace_back(d.context(), CL_MEM_READ_WRITE, bytes);
      d.queue().enqueueFillBuffer(s->b.back(), 0.5f, 0, bytes / 4 * 4);
    }
    args(*s);
    s->global = global;
    s->local = local;
    timed_launch(d, s->k, s->global, s->local);  // warm-up
  };
  c->run = [&d, s] { return timed_launch(d, s->k, s->global, s->local); };
  c->release = [s] { *s = Buffers(); };
  out.push_back(c);
}

const char* type_name(int lanes) { return lanes == 1 ? "float" : lanes == 4 ? "float4" : "float16"; }

// The gather probe (bench/kernels/gather.cl) at the slice kernels' vector width: 256
// lookups per lane at random positions of a 64 KiB table (the four TF tables' size) and
// of a 2 MiB one (a 128^3 uint8 volume). Lookups/s over the lookups per sample (eye 16,
// light 6) is the ceiling the slice kernels' gathers set, for random, not coherent,
// positions.
void add_gather_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const int vw = o.tuning.vector_width, lookups = 256;
  const size_t items = size_t(1) << 15;  // work-items, each vw lanes
  for (size_t bytes : {size_t(64) << 10, size_t(2) << 20}) {
    auto c = make_case("peak_gather/vw" + std::to_string(vw) + "/KiB" + std::to_string(bytes >> 10), "gather",
                       "lookups", 10);
    c->items = double(items) * vw * lookups;
    c->bytes = 4.0 * c->items;
    kernel_case(d, c, "gather.cl", "-DVW=" + std::to_string(vw) + " -DLOOKUPS=" + std::to_string(lookups),
                "gather", {bytes, items * vw * 4},
                [bytes](Buffers& s) {
                  s.k.setArg(0, s.b[0]);
                  s.k.setArg(1, int(bytes / 4 - 1));
                  s.k.setArg(2, s.b[1]);
                },
                cl::NDRange(items), cl::NDRange(std::min<size_t>(kGroup, 4096 / vw)), out);
  }
}

}  // namespace

void add_peak_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const bool gpu = d.info().type == "GPU";
  // Arrays of 16 MiB (the working set of the 1024^2 buffer kernels) and 64 MiB (beyond
  // the caches of most CPUs; 256 MiB too with --full or on a GPU), clipped to the
  // device's largest allocation; the peak is the best of them.
  std::vector<size_t> sizes = {16u << 20, 64u << 20};
  if (gpu || o.full) sizes.push_back(256u << 20);
  const size_t unit = 64 * kGroup;  // whole work-groups of float16: no bounds check needed
  for (size_t& s : sizes) s = std::min<size_t>(s, d.info().max_alloc / 2) / unit * unit;
  for (size_t bytes : sizes)
  for (int lanes : {1, 4, 16}) {
    const std::string T = std::string("-DT=") + type_name(lanes);
    const std::string suffix = std::string(type_name(lanes)) + "/MiB" + std::to_string(bytes >> 20);
    const size_t n = bytes / (4 * lanes);
    auto copy = make_case("peak_copy/" + suffix, "peak", "bytes", 10);
    copy->items = copy->bytes = 2.0 * bytes;
    kernel_case(d, copy, "peak.cl", T, "copy", {bytes, bytes},
                [](Buffers& s) { s.k.setArg(0, s.b[0]); s.k.setArg(1, s.b[1]); },
                cl::NDRange(round_up(n, kGroup)), cl::NDRange(kGroup), out);
    auto triad = make_case("peak_triad/" + suffix, "peak", "bytes", 10);
    triad->items = triad->bytes = 3.0 * bytes;
    kernel_case(d, triad, "peak.cl", T, "triad", {bytes, bytes, bytes},
                [](Buffers& s) {
                  s.k.setArg(0, s.b[0]);
                  s.k.setArg(1, s.b[1]);
                  s.k.setArg(2, s.b[2]);
                  s.k.setArg(3, 3.0f);
                },
                cl::NDRange(round_up(n, kGroup)), cl::NDRange(kGroup), out);
  }
  // FMA chains: 16 flops per iteration and lane; ~4 GFLOP per launch on a CPU, 64x
  // more iterations on a GPU so that the launch is not too short to time.
  const int iterations = gpu ? 4096 : 64;
  for (int lanes : {1, 4, 16}) {
    const size_t items = (size_t(1) << 22) / lanes;
    auto c = make_case(std::string("peak_fma/") + type_name(lanes), "peak", "flops", 10);
    c->flops = c->items = 16.0 * iterations * lanes * double(items);
    kernel_case(d, c, "peak.cl",
                std::string("-DT=") + type_name(lanes) + " -DFMA_ITERATIONS=" + std::to_string(iterations),
                "fma_chain", {items * lanes * 4},
                [](Buffers& s) {
                  s.k.setArg(0, s.b[0]);
                  s.k.setArg(1, 0.999f);
                  s.k.setArg(2, 0.001f);
                },
                cl::NDRange(round_up(items, kGroup)), cl::NDRange(kGroup), out);
  }
  add_gather_cases(d, o, out);
}

namespace {

// compose_into as ClComposeBackend launches it (work-groups of 64).
void add_compose_case(ClDevice& d, int side, std::vector<std::shared_ptr<MicroCase>>& out) {
  const size_t n = size_t(side) * side;
  const std::string px = "/img" + std::to_string(side);
  auto comp = make_case("compose_into" + px, "composite", "pixels", 20);
  comp->items = double(n);
  comp->bytes = 48.0 * n;  // reads two float4, writes one
  comp->flops = 9.0 * n;   // 1 - a, then four FMAs
  kernel_case(d, comp, "composite.cl", "", "compose_into", {n * 16, n * 16},
              [n](Buffers& s) {
                s.k.setArg(0, s.b[0]);
                s.k.setArg(1, 0);
                s.k.setArg(2, s.b[1]);
                s.k.setArg(3, int(n));
                s.k.setArg(4, 1);
              },
              cl::NDRange(round_up(n, 64)), cl::NDRange(64), out);
}

// multiply_rect over a whole light buffer in one-row groups (128x1, as
// BrickRenderer::render launches it) and in the slice kernels' 16x8 groups (what it
// used before: 3-4x slower here, eight short row segments per group).
void add_multiply_cases(ClDevice& d, int side, std::vector<std::shared_ptr<MicroCase>>& out) {
  const size_t n = size_t(side) * side;
  const std::string px = "/img" + std::to_string(side);
  for (const auto& [gx, gy] : {std::pair<int, int>{128, 1}, std::pair<int, int>{16, 8}}) {
    auto mul = make_case("multiply_rect" + px + "/" + std::to_string(gx) + "x" + std::to_string(gy), "shadow",
                         "texels", 20);
    mul->items = double(n);
    mul->bytes = 12.0 * n;
    mul->flops = 1.0 * n;
    kernel_case(d, mul, "shadow.cl", "", "multiply_rect", {n * 4, n * 4},
                [side](Buffers& s) {
                  s.k.setArg(0, s.b[0]);
                  s.k.setArg(1, side);
                  s.k.setArg(2, s.b[1]);
                  s.k.setArg(3, 0);
                  s.k.setArg(4, 0);
                  s.k.setArg(5, side);
                  s.k.setArg(6, side);
                },
                cl::NDRange(round_up(side, gx), round_up(side, gy)), cl::NDRange(gx, gy), out);
  }
}

// Conversions of a whole image: planes to RGBA8, float to half and back.
void add_conversion_cases(ClDevice& d, int side, std::vector<std::shared_ptr<MicroCase>>& out) {
  const size_t n = size_t(side) * side;
  const std::string px = "/img" + std::to_string(side);
  auto rgba = make_case("planes_to_rgba8" + px, "convert", "pixels", 20);
  rgba->items = double(n);
  rgba->bytes = 20.0 * n;
  rgba->flops = 12.0 * n;
  kernel_case(d, rgba, "convert.cl", "", "planes_to_rgba8", {n * 4, n * 4, n * 4, n * 4, n * 4},
              [n](Buffers& s) {
                for (int i = 0; i < 5; ++i) s.k.setArg(i, s.b[i]);
                s.k.setArg(5, int(n));
              },
              cl::NDRange(round_up(n, kGroup)), cl::NDRange(kGroup), out);
  // float <-> half: n elements in, n out, 6 bytes each way in all.
  const std::pair<const char*, std::vector<size_t>> halves[] = {{"float_to_half", {n * 4, n * 2}},
                                                                {"half_to_float", {n * 2, n * 4}}};
  for (const auto& [name, sizes] : halves) {
    auto c = make_case(name + px, "convert", "elements", 20);
    c->items = double(n);
    c->bytes = 6.0 * n;
    kernel_case(d, c, "convert.cl", "", name, sizes,
                [n](Buffers& s) {
                  s.k.setArg(0, s.b[0]);
                  s.k.setArg(1, s.b[1]);
                  s.k.setArg(2, int(n));
                },
                cl::NDRange(round_up(n, kGroup)), cl::NDRange(kGroup), out);
  }
}

// Voxel conversions over whole volumes.
void add_voxel_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const std::vector<int> volumes = o.full ? std::vector<int>{64, 128, 256} : std::vector<int>{128};
  const std::pair<const char*, int> types[] = {{"uchar", 1}, {"ushort", 2}, {"float", 4}};
  for (int side : volumes)
    for (const auto& [type, size] : types) {
      const size_t n = size_t(side) * side * side;
      auto c = make_case("voxels_to_float/vol" + std::to_string(side) + "/" + type, "convert", "voxels", 10);
      c->items = double(n);
      c->bytes = double(size + 4) * n;
      c->flops = 2.0 * n;
      kernel_case(d, c, "convert.cl", std::string("-DVOXEL_T=") + type, "voxels_to_float",
                  {round_up(n * size, 4), n * 4},
                  [n](Buffers& s) {
                    s.k.setArg(0, s.b[0]);
                    s.k.setArg(1, s.b[1]);
                    s.k.setArg(2, 1.0f / 255.0f);
                    s.k.setArg(3, 0.0f);
                    s.k.setArg(4, int(n));
                  },
                  cl::NDRange(round_up(n, kGroup)), cl::NDRange(kGroup), out);
    }
}

// Host <-> device transfers (blocking, from ordinary pageable host memory, as dtvr does).
void add_transfer_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const std::vector<size_t> sizes = o.full ? std::vector<size_t>{1u << 20, 16u << 20, 64u << 20}
                                           : std::vector<size_t>{16u << 20};
  for (size_t bytes : sizes)
    for (bool write : {true, false}) {
      auto c = make_case(std::string(write ? "write_buffer" : "read_buffer") + "/MiB" +
                             std::to_string(bytes >> 20),
                         "transfer", "bytes", 10);
      c->items = c->bytes = double(bytes);
      auto s = std::make_shared<Buffers>();
      c->prepare = [&d, s, bytes](MicroCase&) {
        s->b.emplace_back(d.context(), CL_MEM_READ_WRITE, bytes);
        s->host.assign(bytes / 4, 0.25f);
        d.queue().enqueueWriteBuffer(s->b[0], CL_TRUE, 0, bytes, s->host.data());
      };
      c->run = [&d, s, bytes, write] {
        cl::Event e;
        if (write)
          d.queue().enqueueWriteBuffer(s->b[0], CL_TRUE, 0, bytes, s->host.data(), nullptr, &e);
        else
          d.queue().enqueueReadBuffer(s->b[0], CL_TRUE, 0, bytes, s->host.data(), nullptr, &e);
        return event_span_ms(e, e) * 1e-3;
      };
      c->release = [s] { *s = Buffers(); };
      out.push_back(c);
    }
}

}  // namespace

void add_buffer_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const std::vector<int> images = o.full ? std::vector<int>{256, 512, 1024, 2048} : std::vector<int>{1024};
  for (int side : images) {
    add_compose_case(d, side, out);
    add_multiply_cases(d, side, out);
    add_conversion_cases(d, side, out);
  }
  add_voxel_cases(d, o, out);
  add_transfer_cases(d, o, out);
}

}  // namespace dtvr
