// dtvr-composite-bench — pass 3 alone: ordered compositing of pre-rendered layers on MPI
// ranks, every dtvr strategy, backend and wire format, and IceT's ordered strategies
// beside them when IceT was found (DTVR_HAVE_ICET). Run under mpirun:
//
//   mpirun -np N dtvr-composite-bench [--size S] [--reps R] [--overlap F] [--coverage F]
//          [--only SUBSTRING] [--cpu-only] [--whole-layers] [--label L] [--json OUT] [--csv OUT]
//
// Each rank holds one layer of S x S pixels (bench/composite_layers.h: a volume's bricks
// side by side). A repetition runs every method once, in turn, each after a barrier; a
// method's time in a repetition is the slowest rank's wall time of its call, and the
// reported figure is the median over R repetitions (after one warm-up), so noise of the
// shared machine falls on all methods alike. dtvr is given each layer's rectangle, as
// pass 3 gives it the framelet's (--whole-layers: not, as before it did). The root checks each method's image against
// a serial composite (max abs difference, which must stay <= 1e-5, else exit 1).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/composite_layers.h"
#include "bench/median.h"
#include "comm/cl_compose_backend.h"
#include "comm/collectives.h"
#include "comm/compositing.h"
#include "comm/mpi_communicator.h"
#include "host/cl/cl_runtime.h"
#include "host/core/error.h"
#ifdef DTVR_HAVE_ICET
#include "bench/composite_icet.h"
#endif

namespace dtvr::bench {
namespace {

constexpr int kStatsTag = 0x7d00;
constexpr float kTolerance = 1e-5f;

struct Args {
  CompositeLayout layout;
  int reps = 30;
  std::string only, label = "dtvr", json_path, csv_path;
  bool cpu_only = false;
  bool whole_layers = false;  // dtvr without the valid rectangles (what pass 3 did before)
};

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Error(k + " needs a value");
      return argv[++i];
    };
    if (k == "--size") a.layout.width = a.layout.height = std::stoi(value());
    else if (k == "--reps") a.reps = std::stoi(value());
    else if (k == "--overlap") a.layout.overlap = std::stod(value());
    else if (k == "--coverage") a.layout.coverage = std::stod(value());
    else if (k == "--only") a.only = value();
    else if (k == "--label") a.label = value();
    else if (k == "--json") a.json_path = value();
    else if (k == "--csv") a.csv_path = value();
    else if (k == "--cpu-only") a.cpu_only = true;
    else if (k == "--whole-layers") a.whole_layers = true;
    else throw Error("dtvr-composite-bench: unknown argument " + k);
  }
  if (a.layout.width < 1 || a.layout.width > 8192 || a.reps < 1 || a.layout.coverage <= 0 || a.layout.coverage > 1 ||
      a.layout.overlap < 0)
    throw Error("dtvr-composite-bench: --size 1..8192, --reps >= 1, --coverage (0, 1], --overlap >= 0");
  return a;
}

// One contender: runs one composite (every rank), then hands the root's image over.
struct Method {
  std::string name;
  std::function<void()> run;
  std::function<Image()> image;
};

struct Context {
  Context(Communicator& c, Image l, PixelRect r) : comm(c), layer(std::move(l)), rect(r) {}
  Communicator& comm;
  Image layer;
  PixelRect rect;
  int position = 0;
  std::vector<int> rank_at;
  CpuComposeBackend cpu;
  std::unique_ptr<ClDevice> device;
  std::unique_ptr<ClComposeBackend> cl;
  Image last;
  bool whole_layers = false;
#ifdef DTVR_HAVE_ICET
  std::unique_ptr<IcetCompositor> icet;
#endif
};

void add_dtvr_methods(Context& c, std::vector<Method>& methods) {
  std::vector<ComposeBackend*> backends = {&c.cpu};
  if (c.cl) backends.push_back(c.cl.get());
  for (ComposeBackend* backend : backends)
    for (WireFormat wire : {WireFormat::Dense, WireFormat::Sparse})
      for (CompositeStrategy s : all_composite_strategies()) {
        if (s == CompositeStrategy::Root && backend != &c.cpu) continue;  // it composes on the host
        const std::string name = std::string("dtvr/") + composite_strategy_name(s) + "/" + backend->name() + "/" +
                                 wire_format_name(wire);
        methods.push_back({name, [&c, backend, wire, s] {
                             // Into the image of the last repetition: a viewer keeps its
                             // framebuffer, as IceT keeps its own.
                             composite_into(c.last, c.comm, c.layer, c.position, s, 0, *backend, nullptr, wire,
                                            c.whole_layers ? nullptr : &c.rect);
                           },
                           [&c] { return c.last; }});
      }
}

void add_icet_methods(Context& c, std::vector<Method>& methods) {
#ifdef DTVR_HAVE_ICET
  c.icet = std::make_unique<IcetCompositor>(c.layer.width, c.layer.height, c.rank_at);
  for (const IcetStrategy& s : icet_strategies())
    methods.push_back({s.name, [&c, s] { c.icet->composite(s, c.layer, c.rect); },
                       [&c] { return c.icet->last_image(); }});
#else
  (void)c;
  (void)methods;
#endif
}

float max_abs(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size()) return INFINITY;
  float worst = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) worst = std::max(worst, std::fabs(a.rgba[i] - b.rgba[i]));
  return worst;
}

double time_ms(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// times[m][rep]: the slowest rank's ms of method m in repetition rep (on every rank).
std::vector<std::vector<double>> run_reps(Context& c, const std::vector<Method>& methods, int reps) {
  std::vector<std::vector<double>> times(methods.size());
  for (int rep = 0; rep < reps; ++rep) {
    std::vector<double> mine;
    for (const Method& m : methods) {
      c.comm.barrier();
      mine.push_back(time_ms(m.run));
    }
    const auto all = allgather_values<double>(&c.comm, mine, kStatsTag);
    for (size_t m = 0; m < methods.size(); ++m) {
      double slowest = 0;
      for (const auto& r : all) slowest = std::max(slowest, r[m]);
      times[m].push_back(slowest);
    }
  }
  return times;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

void write_outputs(const Args& a, const nlohmann::json& result) {
  if (!a.json_path.empty()) std::ofstream(a.json_path) << result.dump(2) << "\n";
  if (a.csv_path.empty()) return;
  std::ifstream probe(a.csv_path);
  const bool fresh = !probe.good() || probe.peek() == std::ifstream::traits_type::eof();
  std::ofstream csv(a.csv_path, std::ios::app);
  if (fresh) csv << "label,ranks,size,method,median_ms,p25_ms,p75_ms,min_ms,max_abs\n";
  for (const auto& r : result["rows"])
    csv << a.label << "," << result["ranks"] << "," << result["width"] << "," << r["method"].get<std::string>() << ","
        << r["median_ms"] << "," << r["p25_ms"] << "," << r["p75_ms"] << "," << r["min_ms"] << "," << r["max_abs"]
        << "\n";
}

int run(Communicator& comm, const Args& a) {
  CompositeLayout layout = a.layout;
  layout.ranks = comm.size();
  Context c(comm, make_layer(layout, comm.rank()), layer_rect(layout, comm.rank()));
  c.whole_layers = a.whole_layers;
  const std::vector<int> positions = visibility_positions(layout.ranks);
  c.position = positions[comm.rank()];
  c.rank_at.resize(layout.ranks);
  for (int r = 0; r < layout.ranks; ++r) c.rank_at[positions[r]] = r;
  if (!a.cpu_only) {
    c.device = std::make_unique<ClDevice>(select_device(""));
    c.cl = std::make_unique<ClComposeBackend>(*c.device);
  }
  std::vector<Method> methods;
  add_dtvr_methods(c, methods);
  add_icet_methods(c, methods);
  methods.erase(std::remove_if(methods.begin(), methods.end(),
                               [&](const Method& m) { return m.name.find(a.only) == std::string::npos; }),
                methods.end());

  // Warm-up (program builds, IceT's buffers) and the image check.
  const Image expect = comm.rank() == 0 ? reference_composite(layout) : Image();
  std::vector<float> diffs;
  for (const Method& m : methods) {
    comm.barrier();
    m.run();
    if (comm.rank() == 0) diffs.push_back(max_abs(m.image(), expect));
  }
  const auto times = run_reps(c, methods, a.reps);
  if (comm.rank() != 0) return 0;

  nlohmann::json result = {{"label", a.label}, {"ranks", layout.ranks}, {"width", layout.width},
                           {"height", layout.height}, {"coverage", layout.coverage}, {"overlap", layout.overlap},
                           {"reps", a.reps}, {"rows", nlohmann::json::array()}};
  int failures = 0;
  for (size_t m = 0; m < methods.size(); ++m) {
    const bool ok = diffs[m] <= kTolerance;
    failures += ok ? 0 : 1;
    result["rows"].push_back({{"method", methods[m].name}, {"median_ms", median(times[m])},
                              {"p25_ms", percentile(times[m], 0.25)}, {"p75_ms", percentile(times[m], 0.75)},
                              {"min_ms", *std::min_element(times[m].begin(), times[m].end())},
                              {"max_abs", std::isfinite(diffs[m]) ? double(diffs[m]) : -1.0}, {"ok", ok}});
    std::printf("%-34s %2d ranks %5d^2  median %8.3f ms  min %8.3f ms  max|diff| %.2e%s\n", methods[m].name.c_str(),
                layout.ranks, layout.width, median(times[m]), result["rows"].back()["min_ms"].get<double>(),
                double(diffs[m]), ok ? "" : "  FAIL");
  }
  write_outputs(a, result);
  return failures ? 1 : 0;
}

}  // namespace
}  // namespace dtvr::bench

int main(int argc, char** argv) {
  using namespace dtvr;
  int status = 0;
  try {
    const bench::Args args = bench::parse_args(argc, argv);
    mpi_init(&argc, &argv);
    {
      std::unique_ptr<Communicator> comm = make_mpi_communicator();
      try {
        status = bench::run(*comm, args);
      } catch (const Error& e) {
        std::cerr << e.what() << std::endl;
        comm->abort(e.what());
      }
      // Every rank leaves with the root's verdict.
      const auto all = allgather_values<int>(comm.get(), {status}, bench::kStatsTag + 1);
      status = all[0][0];
    }
    mpi_finalize();
  } catch (const Error& e) {
    std::cerr << e.what() << std::endl;
    return 2;
  }
  return status;
}
