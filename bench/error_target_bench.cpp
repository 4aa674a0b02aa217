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
#include "host/core/error.h"
#include "host/cli/options.h"
#include "host/cli/progress.h"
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

constexpr int kSize = 64, kRepeats = 3;
constexpr double kReferenceStep = 0.125;  // in voxels
const std::vector<double> kTargets = {0.03, 0.01, 0.003};
// The grid beside the chosen points: slice spacing (voxels) x light resolution.
const std::vector<double> kGridSpacings = {2.0, 1.0, 0.5, 0.25};
const std::vector<int> kGridLights = {64, 128, 256, 512};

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

// The grid of spacing x light resolution, measured as it stands.
void add_grid_rows(json& grid, const Scene& scene, const Volume& volume, const Image& reference, int repeats,
                   double voxel, Progress& progress, int& done) {
  for (double h : kGridSpacings)
    for (int l : kGridLights) {
      Scene s = scene;
      s.quality.slice_spacing = h * voxel;
      s.quality.light_resolution = l;
      json row = measure(s, volume, reference, repeats);
      row["slice_spacing_voxels"] = h;
      grid.push_back(row);
      progress.update(++done);
    }
}

// What the pilot chooses for `target`, measured.
json chosen_row(const Scene& scene, const Volume& volume, const Image& reference, int repeats, double voxel,
                double target) {
  Scene s = scene;
  s.quality.error_target = target;
  RenderOptions o;
  o.distributed.calibrate = false;
  const QualityChoice c = choose_quality(s, volume, o);
  s.quality.slice_spacing = c.slice_spacing;
  s.quality.light_resolution = c.light_resolution;
  json row = measure(s, volume, reference, repeats);
  row["slice_spacing_voxels"] = c.slice_spacing / voxel;
  row["error_target"] = target;
  row["predicted_rms"] = c.predicted_rms;
  row["target_met_predicted"] = c.target_met;
  row["target_met"] = row["rmse"].get<double>() <= target;
  row["pilot"] = c.report["pilot"];
  return row;
}

void print_chosen_row(const json& row) {
  const double voxels = row["slice_spacing_voxels"];
  std::printf("target %.3g: spacing %.3g voxel, light %d -> predicted %.3g, measured %.3g (%s), %.1f ms, "
              "pilot %.0f ms\n",
              row["error_target"].get<double>(), voxels, row["light_resolution"].get<int>(),
              row["predicted_rms"].get<double>(), row["rmse"].get<double>(),
              row["target_met"].get<bool>() ? "met" : "MISSED", row["time_ms"].get<double>(),
              row["pilot"]["ms"].get<double>());
}

int run_error_target_bench(const OptionValues& args) {
  const std::string scene_path = args.get<std::string>("--scene", "");
  const int size = args.get<int>("--size", kSize), repeats = args.get<int>("--repeats", kRepeats);
  const double reference_step = args.get<double>("--reference-step", kReferenceStep);
  const std::vector<double> targets = args.get<std::vector<double>>("--targets", kTargets);
  Scene scene = scene_path.empty() ? default_scene() : load_scene_file(scene_path);
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);
  scene.image.width = scene.image.height = size;
  scene.quality.light_resolution_given = false;
  scene.quality.slice_spacing_auto = true;
  const double voxel = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});

  std::fprintf(stderr, "dtvr-bench error-target: reference (%dx%d, step %.3g voxel) ...\n", size, size,
               reference_step);
  ReferenceOptions ro;
  ro.eye_step = ro.light_step = reference_step * voxel;
  const Image reference = render_reference(scene, volume, ro);

  Progress progress("dtvr-bench error-target", "rows",
                    int(kGridSpacings.size() * kGridLights.size() + targets.size()));
  int done = 0;
  json grid = json::array(), chosen = json::array();
  add_grid_rows(grid, scene, volume, reference, repeats, voxel, progress, done);
  for (double t : targets) {
    chosen.push_back(chosen_row(scene, volume, reference, repeats, voxel, t));
    progress.clear();
    print_chosen_row(chosen.back());
    progress.update(++done);
  }
  progress.clear();
  std::printf("%-8s %-6s %10s %10s\n", "spacing", "light", "time_ms", "rmse");
  for (const json& r : grid)
    std::printf("%-8.2f %-6d %10.1f %10.2e\n", r["slice_spacing_voxels"].get<double>(),
                r["light_resolution"].get<int>(), r["time_ms"].get<double>(), r["rmse"].get<double>());
  const json out = {{"scene", scene_path.empty() ? "(default scene)" : scene_path},
                    {"image", {size, size}},
                    {"reference_step_voxels", reference_step},
                    {"grid", grid},
                    {"chosen", chosen}};
  const std::string json_out = args.get<std::string>("--json", "");
  if (!json_out.empty()) write_text_atomically(json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

BenchCommand error_target_bench_command() {
  return {"error-target",
          "[--scene S.json] [--size N] [--targets a,b,..] [--repeats R]\n"
          "                    [--reference-step H] [--json OUT]",
          "      quality.error_target checked: the pilot's choice per target, its error against\n"
          "      the reference and its time, beside a spacing x light resolution grid\n",
          {{"--scene", "S.json", read::text(), "", "the scene (default: the embedded one)"},
           {"--size", "N", read::integer(8, 1024), "", "image width and height (default 64)"},
           {"--targets", "a,b,..", read::numbers_between(',', 0, 1), "",
            "the RMS errors to aim for (default 0.03,0.01,0.003)"},
           {"--repeats", "R", read::integer(1, 100), "", "timed frames per point (default 3)"},
           {"--reference-step", "H", read::number(), "", "the reference's step in voxels (default 0.125)"},
           {"--json", "OUT", read::text(), "", "also write the rows as JSON"}},
          run_error_target_bench};
}

}  // namespace dtvr
