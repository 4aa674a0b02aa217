// dtvr-micro — microbenchmarks of every dtvr kernel against the device's measured peak
// and a native C++ baseline, and the tuning sweep of the slice kernels (issue #5).
//   dtvr-micro [run] [--full] [--device D] [--json OUT] [--vector-width N] [--local-size X,Y]
//   dtvr-micro tune [--device D] [--tuning-file PATH] [--json OUT]
// Cases run through Google Benchmark with manual timing (OpenCL profiling events; wall
// time for the native baseline), so --benchmark_filter=REGEX and the other --benchmark_*
// flags work. Reported figures are medians of the timed runs.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "host/cl/cl_runtime.h"
#include "host/core/error.h"
#include "bench/micro_cases.h"
#include "bench/micro_overhead.h"
#include "bench/micro_tune.h"
#include "bench/native_baseline.h"
#include "host/cli/options.h"
#include "host/cli/render_options.h"
#include "host/cl/tuning.h"

namespace dtvr {
namespace {

using nlohmann::json;

// The options of each command (host/cli/options.h); --vector-width and --local-size are
// dtvr's own (host/cli/render_options.h), read here into the slice kernels' tuning.
std::vector<OptionSpec> common_options() {
  return {{"--device", "D", read::text(), "", "device index or name substring (see `dtvr devices`)"},
          {"--json", "OUT", read::text(), "", "also write the results as JSON"}};
}

const std::vector<OptionSpec>& run_options() {
  static const std::vector<OptionSpec> specs = concat(
      concat(common_options(),
             {{"--full", "", nullptr, "", "the size sweep (default: the quick set; --quick says so)"},
              {"--quick", "", nullptr, "", "the quick set, whatever --full says"},
              {"--overhead-frames", "N", read::integer(0, 100), "",
               "timed frames of the launch-overhead measurement\n(default 3; 0: skip)"}}),
      render_options({"--vector-width", "--local-size"}));
  return specs;
}

const std::vector<OptionSpec>& tune_options() {
  static const std::vector<OptionSpec> specs =
      concat(common_options(), {{"--tuning-file", "PATH", read::text(), "",
                                 "where the best settings go (default: $DTVR_TUNING_FILE,\n"
                                 "else ~/.cache/dtvr/tuning.json)"}});
  return specs;
}

std::string usage() {
  return "usage:\n"
         "  dtvr-micro [run] [--full] [options] [--benchmark_filter=REGEX ...]\n"
         "      every kernel at the quick sizes (--full: the size sweep), the device's peak, the\n"
         "      native baseline beside the slice kernels, the launch overhead of a 512^2 frame;\n"
         "      --benchmark_* flags go to Google Benchmark\n" +
         format_options(run_options()) +
         "  dtvr-micro tune [--device D] [--tuning-file PATH] [--json OUT]\n"
         "      sweeps the slice kernels' launch settings and stores the best for the device\n" +
         format_options(tune_options());
}

struct Args {
  bool tune = false;
  MicroOptions micro;
  int vector_width = 0, local_x = 0, local_y = 0;  // 0: from the tuning
  int overhead_frames = 3;
  std::string device, json_out, tuning_file;
  std::vector<std::string> benchmark_flags;
};

bool asks_for_help(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") return true;
  return false;
}

Args parse_args(int argc, char** argv) {
  if (asks_for_help(argc, argv)) {
    std::cout << usage();
    std::exit(0);
  }
  Args a;
  const std::string command = argc > 1 ? argv[1] : "";
  a.tune = command == "tune";
  const OptionValues o = parse_options(a.tune ? tune_options() : run_options(),
                                       arguments(argc, argv, a.tune || command == "run" ? 2 : 1), "dtvr-micro",
                                       "--benchmark_");
  a.micro.full = o.has("--full") && !o.has("--quick");
  RenderOptions render;
  o.set_render_options(render);
  a.vector_width = render.distributed.brick.vector_width;
  a.local_x = render.distributed.brick.local_x;
  a.local_y = render.distributed.brick.local_y;
  a.overhead_frames = o.get<int>("--overhead-frames", a.overhead_frames);
  a.device = o.get<std::string>("--device", "");
  a.json_out = o.get<std::string>("--json", "");
  a.tuning_file = o.get<std::string>("--tuning-file", "");
  a.benchmark_flags = o.passed();
  return a;
}

std::string utc_now() {
  char buf[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// The machine is shared: the load when the run ends says how noisy it was.
double load_average() {
  double l[1] = {0};
  return getloadavg(l, 1) == 1 ? l[0] : -1;
}

json machine_json(const DeviceInfo& d) {
  const char* threads = std::getenv("POCL_MAX_PTHREAD_COUNT");
  return {{"device", d.name},          {"driver", d.driver},         {"platform", d.platform_name},
          {"opencl", d.version},       {"type", d.type},             {"compute_units", d.compute_units},
          {"nproc", sysconf(_SC_NPROCESSORS_ONLN)}, {"native_threads", native_threads()},
          {"POCL_MAX_PTHREAD_COUNT", threads ? threads : ""}, {"date", utc_now()},
          {"load_average_1min", load_average()}};
}

void register_cases(const std::vector<std::shared_ptr<MicroCase>>& cases) {
  for (const auto& c : cases) {
    benchmark::RegisterBenchmark(c->name.c_str(), [c](benchmark::State& st) {
      c->prepare(*c);
      for (auto _ : st) {
        const double s = c->run();
        st.SetIterationTime(s);
        c->seconds.push_back(s);
      }
      if (c->items > 0) st.counters[c->unit + "/s"] = benchmark::Counter(c->items, benchmark::Counter::kIsIterationInvariantRate);
      if (c->bytes > 0) st.SetBytesProcessed(int64_t(c->bytes) * st.iterations());
      if (c->release) c->release();
    })
        ->UseManualTime()
        ->Iterations(c->iterations)
        ->Repetitions(1)
        ->Unit(benchmark::kMillisecond);
  }
}

// The device's measured peaks: the best copy/triad and the best FMA chain.
void measure_peaks(const std::vector<std::shared_ptr<MicroCase>>& cases, double& peak_gbs, double& peak_gflops) {
  peak_gbs = peak_gflops = 0;
  for (const auto& c : cases) {
    const double s = c->median_s();
    if (s <= 0 || c->group != "peak") continue;
    if (c->unit == "bytes") peak_gbs = std::max(peak_gbs, c->bytes / s * 1e-9);
    if (c->unit == "flops") peak_gflops = std::max(peak_gflops, c->flops / s * 1e-9);
  }
}

// One case's row: rates, arithmetic intensity and its place under the roofline.
json case_row(const MicroCase& c, const DeviceInfo& device, double peak_gbs, double peak_gflops) {
  const double s = c.median_s();
  const double gbs = c.bytes / s * 1e-9, gflops = c.flops / s * 1e-9;
  const double ai = c.bytes > 0 ? c.flops / c.bytes : 0;
  // Roofline: the bound is whichever roof is lower at this arithmetic intensity.
  const bool flops_bound = c.bytes <= 0 || (c.flops > 0 && ai * peak_gbs > peak_gflops);
  const double roof = flops_bound ? peak_gflops : peak_gbs;
  const double fraction = roof > 0 ? (flops_bound ? gflops : gbs) / roof : 0;
  return {{"name", c.name},      {"group", c.group}, {"unit", c.unit},  {"items", c.items},
          {"bytes", c.bytes},    {"flops", c.flops}, {"runs", c.seconds.size()},
          {"median_ms", s * 1e3}, {"min_ms", c.min_s() * 1e3}, {"items_per_s", c.items / s}, {"gb_per_s", gbs},
          {"gflop_per_s", gflops}, {"arithmetic_intensity", ai},
          {"bound", flops_bound ? "flops" : "bandwidth"}, {"fraction_of_peak", fraction},
          {"seconds", c.seconds}, {"device", device.name}, {"driver", device.driver}};
}

// The rate against the native case measured beside it (0: none), into the row too.
double add_native_ratio(json& row, const MicroCase& c, const std::vector<std::shared_ptr<MicroCase>>& cases) {
  if (c.native_case.empty()) return 0;
  for (const auto& other : cases) {
    if (other->name != c.native_case || other->median_s() <= 0) continue;
    const double ratio = (c.items / c.median_s()) / (other->items / other->median_s());
    row["native_ratio"] = ratio;
    if (c.min_s() > 0) row["native_ratio_of_min"] = other->min_s() / c.min_s();  // less noise, no median
    return ratio;
  }
  return 0;
}

void print_case_row(const json& r, double ratio) {
  char ratio_text[16] = "";
  if (ratio > 0) std::snprintf(ratio_text, sizeof ratio_text, "%.2f", ratio);
  std::printf("%-44s %9.3f %9.3f %12.4g %9.2f %9.2f %7.3f %9s %6.1f%% %7s\n", r["name"].get<std::string>().c_str(),
              r["median_ms"].get<double>(), r["min_ms"].get<double>(), r["items_per_s"].get<double>(),
              r["gb_per_s"].get<double>(), r["gflop_per_s"].get<double>(), r["arithmetic_intensity"].get<double>(),
              r["bound"].get<std::string>().c_str(), 100 * r["fraction_of_peak"].get<double>(), ratio_text);
}

json summarize(const std::vector<std::shared_ptr<MicroCase>>& cases, const DeviceInfo& device, double& peak_gbs,
               double& peak_gflops) {
  measure_peaks(cases, peak_gbs, peak_gflops);
  json rows = json::array();
  std::printf("\n%-44s %9s %9s %12s %9s %9s %7s %9s %7s %7s\n", "case (median of runs)", "ms", "min ms",
              "items/s", "GB/s", "GFLOP/s", "AI", "bound", "%peak", "xnative");
  for (const auto& c : cases) {
    if (c->median_s() <= 0) continue;
    json r = case_row(*c, device, peak_gbs, peak_gflops);
    const double ratio = add_native_ratio(r, *c, cases);
    rows.push_back(r);
    print_case_row(r, ratio);
  }
  std::printf("measured peak: %.1f GB/s (best copy/triad), %.1f GFLOP/s (best FMA chain)\n", peak_gbs, peak_gflops);
  return rows;
}

// Per voxel type of the quick set, the per-slice eye-plus-light throughput: the samples
// of the middle slice's eye_slice and light_slice launches over their summed median time
// (issue #15's figure), in M samples/s; {type, rate} pairs.
std::vector<std::pair<std::string, double>> eye_plus_light(const json& rows) {
  std::vector<std::pair<std::string, double>> out;
  for (const char* type : {"uint8", "uint16", "float32"}) {
    const std::string tail = std::string("/img512/vol128/") + type + "/";
    const json *eye = nullptr, *light = nullptr;
    for (const json& r : rows) {
      const std::string name = r["name"];
      if (name.rfind("eye_slice" + tail, 0) == 0) eye = &r;
      if (name.rfind("light_slice" + tail, 0) == 0) light = &r;
    }
    if (!eye || !light) continue;
    const double ms = (*eye)["median_ms"].get<double>() + (*light)["median_ms"].get<double>();
    out.push_back({type, ((*eye)["items"].get<double>() + (*light)["items"].get<double>()) / ms * 1e-3});
  }
  return out;
}

// The same figure as a frame runs the kernels (bench/micro_slice_run.h): the slice_run
// rows' samples over their median span, in M samples/s; {label, rate} pairs.
std::vector<std::pair<std::string, double>> run_rates(const json& rows) {
  std::vector<std::pair<std::string, double>> out;
  for (const json& r : rows) {
    const std::string name = r["name"];
    if (r["group"] != "slice_run" || name.find("/img512/vol128/") == std::string::npos) continue;
    const std::string type = name.find("/uint16/") != std::string::npos ? "uint16" : "uint8";
    const std::string mode = name.find("/preintegrated/") != std::string::npos ? "pre-integrated" : "post-classified";
    out.push_back({type + ", " + mode, r["items_per_s"].get<double>() * 1e-6});
  }
  return out;
}

// The targets, from this run's rows and overhead measurement.
json check_targets(const json& rows, const json& overhead) {
  json t = json::array();
  auto add = [&](const std::string& what, double value, double goal, bool below) {
    const bool met = below ? value < goal : value >= goal;
    t.push_back({{"target", what}, {"value", value}, {"goal", goal}, {"met", met}});
    std::printf("  %-58s %8.3f %s %5.2f  %s\n", what.c_str(), value, below ? "< " : ">=", goal,
                met ? "met" : "MISSED");
  };
  std::printf("\ntargets:\n");
  for (const json& r : rows) {
    const std::string name = r["name"];
    if (r.contains("native_ratio") && name.find("/img512/vol128/") != std::string::npos)
      add(name + " vs native", r["native_ratio"].get<double>(), 0.5, false);
    if (r["group"] == "composite" || r["group"] == "shadow")
      add(name + " of peak GB/s", r["fraction_of_peak"].get<double>(), 0.5, false);
  }
  for (const auto& [type, rate] : eye_plus_light(rows))
    add("eye + light slice, " + type + ", M samples/s", rate, 200, false);
  for (const auto& [what, rate] : run_rates(rows)) add("eye + light run, " + what + ", M samples/s", rate, 200, false);
  if (!overhead.is_null()) {
    add("launch overhead: (frame - kernels) / frame", overhead["host_fraction"].get<double>(), 0.1, true);
    add("launch overhead: empty launches / frame", overhead["empty_launch_fraction"].get<double>(), 0.1, true);
  }
  return t;
}

int run(int argc, char** argv) {
  const Args a = parse_args(argc, argv);
  // OpenMP threads that spin at the native baseline's barriers lose whole scheduler
  // quanta on a loaded machine (measured 3-4x slower at load 5 on 2 cores); passive
  // waiting unless the user chose otherwise. Set before OpenMP starts its threads.
  setenv("OMP_WAIT_POLICY", "passive", 0);
  ClDevice device(select_device(a.device));
  const DeviceInfo& info = device.info();
  std::printf("device: %s (%s, driver %s, %u compute units); native baseline: %d threads\n", info.name.c_str(),
              info.type.c_str(), info.driver.c_str(), info.compute_units, native_threads());
  if (a.tune) {
    const std::string path = a.tuning_file.empty() ? tuning_file_path() : a.tuning_file;
    json out = run_tune(device, path);
    out["machine"] = machine_json(info);
    if (!a.json_out.empty()) write_text_atomically(a.json_out, out.dump(2) + "\n");
    return 0;
  }

  MicroOptions o = a.micro;
  o.tuning = tuning_for(info);
  if (a.vector_width) o.tuning.vector_width = a.vector_width;
  if (a.local_x) {
    o.tuning.local_x = a.local_x;
    o.tuning.local_y = a.local_y;
  }
  check_tuning(o.tuning, "dtvr-micro");
  std::vector<std::shared_ptr<MicroCase>> cases;
  add_peak_cases(device, o, cases);
  add_slice_cases(device, o, cases);
  add_buffer_cases(device, o, cases);

  std::vector<std::string> flags = {argv[0]};
  for (const std::string& f : a.benchmark_flags) flags.push_back(f);
  std::vector<char*> bargv;
  for (std::string& f : flags) bargv.push_back(f.data());
  int bargc = int(bargv.size());
  benchmark::Initialize(&bargc, bargv.data());
  register_cases(cases);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();

  double peak_gbs = 0, peak_gflops = 0;
  const json rows = summarize(cases, info, peak_gbs, peak_gflops);
  json overhead;
  if (a.overhead_frames > 0) {
    overhead = measure_launch_overhead(device, 512, a.overhead_frames);
    std::printf("\nlaunch overhead, default scene 512^2: frame %.1f ms, kernels %.1f ms, %d launches, empty launch "
                "%.2f us\n",
                overhead["frame_ms"].get<double>(), overhead["kernel_ms"].get<double>(),
                overhead["launches"].get<int>(), overhead["empty_launch_us"].get<double>());
  }
  const json targets = check_targets(rows, overhead);
  if (!a.json_out.empty()) {
    const json out = {{"machine", machine_json(info)},
                      {"set", o.full ? "full" : "quick"},
                      {"tuning", {{"vector_width", o.tuning.vector_width}, {"local_x", o.tuning.local_x},
                                  {"local_y", o.tuning.local_y}}},
                      {"peak", {{"gb_per_s", peak_gbs}, {"gflop_per_s", peak_gflops}}},
                      {"flops_per_sample", {{"eye_slice", kEyeSampleFlops}, {"light_slice", kLightSampleFlops}}},
                      {"rows", rows},
                      {"launch_overhead", overhead},
                      {"targets", targets}};
    write_text_atomically(a.json_out, out.dump(1) + "\n");
  }
  return 0;
}

}  // namespace
}  // namespace dtvr

int main(int argc, char** argv) {
  try {
    return dtvr::run(argc, argv);
  } catch (const dtvr::Error& e) {
    std::cerr << "dtvr-micro: error: " << e.what() << "\n";
  } catch (const cl::Error& e) {
    std::cerr << "dtvr-micro: error: " << dtvr::cl_error_text(e) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "dtvr-micro: error: " << e.what() << "\n";
  }
  return 1;
}
