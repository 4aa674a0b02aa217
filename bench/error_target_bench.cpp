// `dtvr-bench error-target --scene S [--size N] [--targets a,b,c] [--json OUT]`: does
// quality.error_target deliver? For each target it runs the pilot (host/quality_planner.h)
// at the bench's image size, renders with the chosen settings and measures the error
// against the reference integrator of SPEC §2 and the frame time; beside them, the grid
// of spacing x light resolution, so the chosen points can be placed against the
// Pareto front (bench/accuracy_chart.py draws them).
#include "bench/error_target_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "bench/bench_options.h"
#include "host/core/error.h"
#include "host/cli/option_values.h"
#include "host/io/scene_file.h"
#include "host/methods/quality_planner.h"
#include "host/methods/reference.h"
#include "host/methods/render.h"
#include "host/core/scene.h"
#include "bench/timed_render.h"
#include "host/io/volume_io.h"

namespace dtvr {
namespace {

using json = nlohmann::json;

struct Args {
  std::string scene;
  int size = 64;
  int repeats = 3;
  double reference_step = 0.125;  // in voxels
  std::vector<double> targets = {0.03, 0.01, 0.003};
  std::string json_out;
};

Args parse_args(int argc, char** argv) {
  Args a;
  for_each_option(argc, argv, [&](const std::string& name, const std::string& value) {
    if (name == "--scene") a.scene = value;
    else if (name == "--size") a.size = parse_int(name, value, 8, 1024);
    else if (name == "--repeats") a.repeats = parse_int(name, value, 1, 100);
    else if (name == "--reference-step") a.reference_step = parse_double(name, value);
    else if (name == "--json") a.json_out = value;
    else if (name == "--targets") {
      a.targets = parse_double_list(name, value, ',');
      for (double t : a.targets)
        if (!(t > 0 && t < 1)) throw Error(name + ": targets must lie in (0, 1)");
    } else throw Error(name + ": unknown option");
  });
  return a;
}

// Median frame time and the error of the last image.
json measure(const Scene& s, const Volume& volume, const Image& reference, int repeats) {
  RenderOptions o;
  o.distributed.calibrate = false;
  const TimedFrames t = time_frames(s, volume, o, repeats);
  const ReferenceError e = image_difference(t.last.image, reference);
  return {{"slice_spacing", s.quality.slice_spacing},
          {"light_resolution", s.quality.light_resolution},
          {"time_ms", t.median_wall_ms()},
          {"rmse", e.rms},
          {"max_abs", e.max_abs}};
}

}  // namespace

int run_error_target_bench(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  Scene scene = args.scene.empty() ? default_scene() : load_scene_file(args.scene);
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);
  scene.image.width = scene.image.height = args.size;
  scene.quality.light_resolution_given = false;
  scene.quality.slice_spacing_auto = true;
  const double voxel = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});

  std::fprintf(stderr, "dtvr-bench error-target: reference (%dx%d, step %.3g voxel) ...\n", args.size,
               args.size, args.reference_step);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = args.reference_step * voxel;
  const Image reference = render_reference(scene, volume, ro);

  json grid = json::array(), chosen = json::array();
  for (double h : {2.0, 1.0, 0.5, 0.25})
    for (int l : {64, 128, 256, 512}) {
      Scene s = scene;
      s.quality.slice_spacing = h * voxel;
      s.quality.light_resolution = l;
      json row = measure(s, volume, reference, args.repeats);
      row["slice_spacing_voxels"] = h;
      grid.push_back(row);
    }
  for (double t : args.targets) {
    Scene s = scene;
    s.quality.error_target = t;
    RenderOptions o;
    o.distributed.calibrate = false;
    const QualityChoice c = choose_quality(s, volume, o);
    s.quality.slice_spacing = c.slice_spacing;
    s.quality.light_resolution = c.light_resolution;
    json row = measure(s, volume, reference, args.repeats);
    row["slice_spacing_voxels"] = c.slice_spacing / voxel;
    row["error_target"] = t;
    row["predicted_rms"] = c.predicted_rms;
    row["target_met_predicted"] = c.target_met;
    row["target_met"] = row["rmse"].get<double>() <= t;
    json pilot = c.report["pilot"];
    row["pilot"] = pilot;
    chosen.push_back(row);
    std::printf("target %.3g: spacing %.3g voxel, light %d -> predicted %.3g, measured %.3g (%s), %.1f ms, "
                "pilot %.0f ms\n",
                t, c.slice_spacing / voxel, c.light_resolution, c.predicted_rms, row["rmse"].get<double>(),
                row["target_met"].get<bool>() ? "met" : "MISSED", row["time_ms"].get<double>(),
                pilot["ms"].get<double>());
  }
  std::printf("%-8s %-6s %10s %10s\n", "spacing", "light", "time_ms", "rmse");
  for (const json& r : grid)
    std::printf("%-8.2f %-6d %10.1f %10.2e\n", r["slice_spacing_voxels"].get<double>(),
                r["light_resolution"].get<int>(), r["time_ms"].get<double>(), r["rmse"].get<double>());
  const json out = {{"scene", args.scene.empty() ? "(default scene)" : args.scene},
                    {"image", {args.size, args.size}},
                    {"reference_step_voxels", args.reference_step},
                    {"grid", grid},
                    {"chosen", chosen}};
  if (!args.json_out.empty()) write_text_atomically(args.json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace dtvr
