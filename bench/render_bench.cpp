// dtvr-bench — frame-time benchmark of the half-angle slicer on real scenes.
//   dtvr-bench render [--scene S.json ...] [--frames N] [--size WxH] [--device D] [--json OUT]
// Per scene: load and resolve once, one warm-up render (kernel build, first-launch
// compiles of PoCL), N timed renders, then one extra render with sample counting on
// (counting adds atomics to the kernels, so it must not share a run with the timing).
// Prints a table and optionally writes JSON atomically (host/atomic_file.h).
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
#include "bench/bench_options.h"
#include "bench/compare_images.h"
#include "bench/error_target_bench.h"
#include "bench/timed_render.h"
#include "host/io/atomic_file.h"
#include "host/cl/cl_runtime.h"
#include "host/core/error.h"
#include "host/cli/option_values.h"
#include "host/io/scene_file.h"
#include "host/methods/render.h"
#include "host/core/scene.h"
#include "bench/stability_bench.h"
#include "host/io/volume_io.h"

#ifndef DTVR_SOURCE_DIR
#define DTVR_SOURCE_DIR "."
#endif

namespace dtvr {
namespace {

using nlohmann::json;

const char* const kUsage =
    "usage:\n"
    "  dtvr-bench render [--scene S.json ...] [--frames N] [--size WxH] [--device D]\n"
    "                    [--vector-width N] [--skip-empty on|off] [--preintegrated on|off]\n"
    "                    [--buffer-precision float32|float16] [--json OUT]\n"
    "      (no --scene: the embedded default scene and scenes/engine.json of the source tree)\n"
    "    --scene S.json   a scene to time; repeat for several\n"
    "    --frames N       timed frames per scene after one warm-up frame (default 5)\n"
    "    --size WxH       overrides image.width and image.height of every scene\n"
    "    --device D       device index or name substring (see `dtvr devices`)\n"
    "    --vector-width N pixels per work-item of the slice kernels (1, 4, 8, 16)\n"
    "    --skip-empty S   empty-space skipping by 8^3 cells, on (default) or off\n"
    "    --preintegrated S  overrides quality.preintegrated of every scene (on or off)\n"
    "    --buffer-precision P  eye and light buffers as float32 (default) or float16\n"
    "    --json OUT       also write the results as JSON\n"
    "  dtvr-bench accuracy [--scene S.json] [--size N] [--repeats R] [--reference-step H] [--json OUT]\n"
    "      error against the reference integrator (SPEC section 2) and frame time for a sweep of\n"
    "      slice spacing x light resolution, early termination, TF table size, bricks and\n"
    "      16-bit buffers, and of --method lightvolume's step x light volume resolution\n"
    "  dtvr-bench error-target [--scene S.json] [--size N] [--targets a,b,..] [--repeats R]\n"
    "                    [--reference-step H] [--json OUT]\n"
    "      quality.error_target checked: the pilot's choice per target, its error against\n"
    "      the reference and its time, beside a spacing x light resolution grid\n"
    "  dtvr-bench compare A.exr B.exr\n"
    "      RMS and maximum difference over RGBA of two images, as JSON\n"
    "  dtvr-bench stability [--size N] [--case NAME ...] [--json OUT]\n"
    "      sweeps of the cases where half-angle slicing fails (bench/stability_chart.py charts them)\n";

struct Args {
  std::vector<std::string> scenes;
  int frames = 5;
  int width = 0, height = 0;  // 0: the scene's own size
  std::string device;
  int vector_width = 0;  // 0: the renderer's default for the device
  bool skip_empty = true;
  bool half_buffers = false;
  int preintegrated = -1;  // -1: the scene's quality.preintegrated, else 0 / 1
  std::string json_out;
};

Args parse_args(int argc, char** argv) {
  Args a;
  for_each_option(argc, argv, [&](const std::string& name, const std::string& value) {
    if (name == "--scene") {
      a.scenes.push_back(value);
    } else if (name == "--frames") {
      a.frames = parse_int(name, value, 1, 100000);
    } else if (name == "--size") {
      const size_t x = value.find('x');
      if (x == std::string::npos) throw Error("--size: expected WxH, got \"" + value + "\"");
      a.width = parse_int(name, value.substr(0, x), 1, 16384);
      a.height = parse_int(name, value.substr(x + 1), 1, 16384);
    } else if (name == "--device") {
      a.device = value;
    } else if (name == "--vector-width") {
      a.vector_width = parse_int(name, value, 1, 16);
    } else if (name == "--skip-empty") {
      if (value != "on" && value != "off") throw Error("--skip-empty: expected on or off");
      a.skip_empty = value == "on";
    } else if (name == "--preintegrated") {
      if (value != "on" && value != "off") throw Error("--preintegrated: expected on or off");
      a.preintegrated = value == "on";
    } else if (name == "--buffer-precision") {
      if (value != "float32" && value != "float16") throw Error("--buffer-precision: expected float32 or float16");
      a.half_buffers = value == "float16";
    } else if (name == "--json") {
      a.json_out = value;
    } else {
      throw Error(name + ": unknown option (see `dtvr-bench --help`)");
    }
  });
  if (a.scenes.empty()) {
    // "" stands for the embedded default scene; engine.json only where the tree has it,
    // so the benchmark still runs from a checkout without the shared data.
    a.scenes.push_back("");
    const std::string engine = std::string(DTVR_SOURCE_DIR) + "/scenes/engine.json";
    if (std::filesystem::exists(engine)) a.scenes.push_back(engine);
  }
  return a;
}

json bench_scene(const std::string& path, const Args& args) {
  Scene scene = path.empty() ? default_scene() : load_scene_file(path);
  if (args.width > 0) {
    scene.image.width = args.width;
    scene.image.height = args.height;
  }
  if (args.preintegrated >= 0) scene.quality.preintegrated = args.preintegrated == 1;
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);

  RenderOptions options;
  options.distributed.devices = args.device;
  options.distributed.brick.vector_width = args.vector_width;
  options.distributed.brick.skip_empty = args.skip_empty;
  options.distributed.brick.half_buffers = args.half_buffers;
  const TimedFrames timed = time_frames(scene, volume, options, args.frames);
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
  r["frames"] = args.frames;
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
  r["options"] = {{"vector_width", args.vector_width}, {"skip_empty", args.skip_empty},
                  {"half_buffers", args.half_buffers}, {"preintegrated", scene.quality.preintegrated}};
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

int run_render_bench(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  json out;
  out["machine"] = machine_info(args.device);
  out["frames_per_scene"] = args.frames;
  out["note"] = "medians over the timed frames after one warm-up; samples from a separate counting run";
  out["results"] = json::array();
  for (const std::string& s : args.scenes) {
    std::fprintf(stderr, "dtvr-bench: %s ...\n", s.empty() ? "(default scene)" : s.c_str());
    out["results"].push_back(bench_scene(s, args));
  }
  print_table(out["machine"], out["results"]);
  if (!args.json_out.empty()) write_text_atomically(args.json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace
}  // namespace dtvr

int main(int argc, char** argv) {
  try {
    const std::string command = argc > 1 ? argv[1] : "";
    if (command == "render") return dtvr::run_render_bench(argc, argv);
    if (command == "accuracy") return dtvr::run_accuracy_bench(argc, argv);
    if (command == "stability") return dtvr::run_stability_bench(argc, argv);
    if (command == "error-target") return dtvr::run_error_target_bench(argc, argv);
    if (command == "compare") return dtvr::run_compare_images(argc, argv);
    if (command == "--help" || command == "-h" || command == "help") {
      std::fputs(dtvr::kUsage, stdout);
      return 0;
    }
    std::fputs(dtvr::kUsage, stderr);
    std::fprintf(stderr, "dtvr-bench: error: %s\n",
                 command.empty() ? "no command given" : ("unknown command " + command).c_str());
    return 2;
  } catch (const dtvr::Error& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", e.what());
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", dtvr::cl_error_text(e).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dtvr-bench: error: %s\n", e.what());
  }
  return 1;
}
