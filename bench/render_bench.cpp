// dtvr-bench — frame-time benchmark of the half-angle slicer on real scenes.
//   dtvr-bench render [--scene S.json ...] [--frames N] [--size WxH] [--device D] [--json OUT]
// Per scene: load and resolve once, one warm-up render (kernel build, first-launch
// compiles of PoCL), N timed renders, then one extra render with sample counting on
// (counting adds atomics to the kernels, so it must not share a run with the timing).
// Prints a table and optionally writes JSON atomically (host/atomic_file.h).
// Also dtvr-bench's main: the table of its commands (bench/bench_command.h), each with
// its declared options, from which the usage and each command's parsing come.
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/accuracy_bench.h"
#include "bench/bench_command.h"
#include "bench/compare_images.h"
#include "bench/error_target_bench.h"
#include "bench/stability_bench.h"
#include "bench/timed_render.h"
#include "host/cl/cl_runtime.h"
#include "host/cli/options.h"
#include "host/cli/progress.h"
#include "host/cli/render_options.h"
#include "host/core/error.h"
#include "host/core/scene.h"
#include "host/io/atomic_file.h"
#include "host/io/scene_file.h"
#include "host/io/volume_io.h"
#include "host/methods/render.h"

#ifndef DTVR_SOURCE_DIR
#define DTVR_SOURCE_DIR "."
#endif

namespace dtvr {
namespace {

using nlohmann::json;

constexpr int kFrames = 5;  // timed frames per scene unless --frames says

// "" stands for the embedded default scene; engine.json only where the tree has it, so
// the benchmark still runs from a checkout without the shared data.
std::vector<std::string> default_scenes() {
  std::vector<std::string> scenes = {""};
  const std::string engine = std::string(DTVR_SOURCE_DIR) + "/scenes/engine.json";
  if (std::filesystem::exists(engine)) scenes.push_back(engine);
  return scenes;
}

json bench_scene(const std::string& path, const OptionValues& args) {
  Scene scene = path.empty() ? default_scene() : load_scene_file(path);
  args.override_scene(scene);  // --size, --preintegrated
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);

  RenderOptions options;
  args.set_render_options(options);  // --device, --vector-width, --skip-empty, --buffer-precision
  const int frames = args.get<int>("--frames", kFrames);
  const TimedFrames timed = time_frames(scene, volume, options, frames);
  const std::vector<double>& frame_ms = timed.wall_ms;
  const json& last = timed.last.stats;

  RenderOptions counting = options;
  counting.distributed.brick.count_samples = true;
  const json counted = render(scene, volume, counting).stats;
  const uint64_t samples = counted["samples"].get<uint64_t>();
  const uint64_t eye_samples = counted["render_pass"]["eye_samples"].get<uint64_t>();

  const double med = timed.median_wall_ms();
  json r;
  r["scene"] = path.empty() ? std::string("(default scene)")
                            : std::filesystem::path(path).filename().string();
  r["scene_path"] = path;
  r["width"] = scene.image.width;
  r["height"] = scene.image.height;
  r["frames"] = frames;
  r["frame_ms_median"] = med;
  r["frame_ms_min"] = *std::min_element(frame_ms.begin(), frame_ms.end());
  r["frame_ms_all"] = frame_ms;
  r["device_ms_median"] = timed.median_device_ms();
  r["slices"] = last["slices"];
  r["slice_spacing"] = last["slice_spacing"];
  r["light_resolution"] = last["light_resolution"];
  r["bricks"] = last["bricks"];
  r["early_termination"] = scene.quality.early_termination;
  r["samples"] = samples;
  r["eye_samples"] = eye_samples;
  r["samples_per_s"] = med > 0 ? double(samples) / (med * 1e-3) : 0.0;
  r["device"] = last["device"];
  const BrickRendererOptions& brick = options.distributed.brick;
  r["options"] = {{"vector_width", brick.vector_width}, {"skip_empty", brick.skip_empty},
                  {"half_buffers", brick.half_buffers}, {"preintegrated", scene.quality.preintegrated}};
  return r;
}

std::string today_utc() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

json machine_info(const std::string& device_spec) {
  const DeviceInfo d = select_device(device_spec);
  json m;
  m["device"] = d.name;
  m["platform"] = d.platform_name;
  m["device_version"] = d.version;
  m["driver"] = d.driver;
  m["compute_units"] = d.compute_units;
  m["nproc"] = std::thread::hardware_concurrency();
  struct utsname u {};
  if (uname(&u) == 0) m["os"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) m["host"] = host;
  if (const char* v = std::getenv("POCL_MAX_PTHREAD_COUNT")) m["POCL_MAX_PTHREAD_COUNT"] = v;
  m["date"] = today_utc();
  return m;
}

void print_table(const json& machine, const json& results) {
  std::printf("device: %s (driver %s), %u hardware threads, %s\n",
              machine["device"].get<std::string>().c_str(),
              machine["driver"].get<std::string>().c_str(), machine["nproc"].get<unsigned>(),
              machine["date"].get<std::string>().c_str());
  std::printf("%-18s %9s %9s %9s %9s %6s %7s %6s %12s %10s\n", "scene", "size", "med ms", "min ms",
              "dev ms", "slices", "spacing", "light", "samples", "Msamples/s");
  for (const json& r : results) {
    const std::string size = std::to_string(r["width"].get<int>()) + "x" + std::to_string(r["height"].get<int>());
    std::printf("%-18s %9s %9.1f %9.1f %9.1f %6d %7.3f %6d %12llu %10.1f\n",
                r["scene"].get<std::string>().c_str(), size.c_str(), r["frame_ms_median"].get<double>(),
                r["frame_ms_min"].get<double>(), r["device_ms_median"].get<double>(),
                r["slices"].get<int>(), r["slice_spacing"].get<double>(),
                r["light_resolution"].get<int>(), (unsigned long long)r["samples"].get<uint64_t>(),
                r["samples_per_s"].get<double>() * 1e-6);
  }
}

int run_render_bench(const OptionValues& args) {
  std::vector<std::string> scenes = args.all<std::string>("--scene");
  if (scenes.empty()) scenes = default_scenes();
  json out;
  out["machine"] = machine_info(args.get<std::string>("--device", ""));
  out["frames_per_scene"] = args.get<int>("--frames", kFrames);
  out["note"] = "medians over the timed frames after one warm-up; samples from a separate counting run";
  out["results"] = json::array();
  Progress progress("dtvr-bench render", "scenes", int(scenes.size()));
  for (const std::string& s : scenes) {
    progress.clear();
    std::fprintf(stderr, "dtvr-bench: %s ...\n", s.empty() ? "(default scene)" : s.c_str());
    out["results"].push_back(bench_scene(s, args));
    progress.update(int(out["results"].size()));
  }
  progress.clear();
  print_table(out["machine"], out["results"]);
  const std::string json_out = args.get<std::string>("--json", "");
  if (!json_out.empty()) write_text_atomically(json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

BenchCommand render_bench_command() {
  return {"render",
          "[--scene S.json ...] [--frames N] [--size WxH] [--device D] [--json OUT] [options]",
          "      frame time of the slicer; no --scene: the embedded default scene and\n"
          "      scenes/engine.json of the source tree\n",
          concat({{"--scene", "S.json", read::text(), "", "a scene to time; repeat for several"},
                  {"--frames", "N", read::integer(1, 100000), "",
                   "timed frames per scene after one warm-up frame (default 5)"},
                  {"--json", "OUT", read::text(), "", "also write the results as JSON"}},
                 render_options({"--size", "--device", "--vector-width", "--skip-empty", "--preintegrated",
                                 "--buffer-precision"})),
          run_render_bench};
}

namespace {

const std::vector<BenchCommand>& commands() {
  static const std::vector<BenchCommand> all = {render_bench_command(), accuracy_bench_command(),
                                                error_target_bench_command(), stability_bench_command()};
  return all;
}

std::string usage() {
  std::string u = "usage:\n";
  for (const BenchCommand& c : commands())
    u += "  dtvr-bench " + c.name + " " + c.synopsis + "\n" + c.description + format_options(c.options);
  return u +
         "  dtvr-bench compare A.exr B.exr\n"
         "      RMS and maximum difference over RGBA of two images, as JSON\n"
         "On a terminal, the commands show their progress on stderr (rows done, time to go).\n";
}

int run_command(int argc, char** argv) {
  const std::string command = argc > 1 ? argv[1] : "";
  for (const BenchCommand& c : commands())
    if (c.name == command) return c.run(parse_options(c.options, arguments(argc, argv, 2), "dtvr-bench"));
  if (command == "compare") return run_compare_images(argc, argv);
  if (command == "--help" || command == "-h" || command == "help") {
    std::fputs(usage().c_str(), stdout);
    return 0;
  }
  std::fputs(usage().c_str(), stderr);
  std::fprintf(stderr, "dtvr-bench: error: %s\n",
               command.empty() ? "no command given" : ("unknown command " + command).c_str());
  return 2;
}

}  // namespace
}  // namespace dtvr

int main(int argc, char** argv) {
  try {
    return dtvr::run_command(argc, argv);
  } catch (const dtvr::Error& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", e.what());
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", dtvr::cl_error_text(e).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", e.what());
  }
  return 1;
}
