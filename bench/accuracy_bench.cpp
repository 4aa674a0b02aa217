// `dtvr-bench accuracy --scene S --json OUT`: sweeps the slicer's quality settings
// (slice spacing x light resolution, then early termination, TF table size and bricks at
// the middle setting) and, for each, measures frame time (median of repeats; wall and
// device) and the error against the reference integrator of SPEC §2 (RMS, max and PSNR
// over RGBA). The reference's own error is estimated by halving its step. Images are
// small (default 64x64) because the reference costs O(eye steps x light steps) a pixel.
// bench/accuracy_chart.py draws error against time (Pareto front marked), error against
// slice spacing and error against light resolution from the JSON.
#include "bench/accuracy_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "host/core/error.h"
#include "host/cli/options.h"
#include "host/cli/progress.h"
#include "host/io/scene_file.h"
#include "host/methods/reference.h"
#include "host/methods/render.h"
#include "host/core/scene.h"
#include "bench/timed_render.h"
#include "host/io/volume_io.h"

namespace dtvr {
namespace {

using json = nlohmann::json;

constexpr int kSize = 64, kRepeats = 3;
constexpr double kReferenceStep = 0.5;  // in units of the smallest voxel spacing

double psnr(double rms) { return rms > 0 ? 20.0 * std::log10(1.0 / rms) : 999.0; }

struct Point {
  double spacing;  // in units of the smallest voxel spacing
  int light_resolution;
  bool early_termination;
  int tf_table_size;
  glm::ivec3 bricks;
  bool half_buffers = false;  // 16-bit eye and light buffers (its rows: method "slicing-float16")
  bool preintegrated = false;  // quality.preintegrated (its rows: method "slicing-preintegrated")
};

std::string method_name(const Point& p) {
  return p.half_buffers ? "slicing-float16" : p.preintegrated ? "slicing-preintegrated" : "slicing";
}

json measure(const Scene& base, const Volume& volume, const Image& reference, const Point& p, int repeats,
             double min_spacing) {
  Scene s = base;
  s.quality.slice_spacing = p.spacing * min_spacing;
  s.quality.light_resolution = p.light_resolution;
  s.quality.early_termination = p.early_termination;
  s.quality.tf_table_size = p.tf_table_size;
  s.quality.preintegrated = p.preintegrated;
  s.distribution.bricks = p.bricks;
  RenderOptions o;
  o.distributed.calibrate = false;
  o.distributed.brick.half_buffers = p.half_buffers;
  const TimedFrames t = time_frames(s, volume, o, repeats);
  const ReferenceError e = image_difference(t.last.image, reference);
  return {{"method", method_name(p)},
          {"buffer_precision", p.half_buffers ? "float16" : "float32"},
          {"slice_spacing_voxels", p.spacing},
          {"light_resolution", p.light_resolution},
          {"early_termination", p.early_termination},
          {"preintegrated", p.preintegrated},
          {"tf_table_size", p.tf_table_size},
          {"bricks", {p.bricks.x, p.bricks.y, p.bricks.z}},
          {"time_ms", t.median_wall_ms()},
          {"device_ms", t.median_device_ms()},
          {"rmse", e.rms},
          {"max_abs", e.max_abs},
          {"psnr_db", psnr(e.rms)}};
}

// --- Rows of the second method, `--method lightvolume` (ray casting with a 3D light
// volume, host/lightvolume_renderer.h): the same scene, reference and metrics; the step
// is the slice spacing (equal sample distances along the eye ray), and the light volume's
// texels per side stand where the slicer's light resolution does (both are texels across
// the light's footprint). Chart filters read bricks/tf_table_size/early_termination, so
// these rows carry them too.
struct LightVolumePoint {
  double spacing;  // in units of the smallest voxel spacing
  int resolution;  // light volume texels per side
  bool early_termination;
};

json measure_lightvolume(const Scene& base, const Volume& volume, const Image& reference,
                         const LightVolumePoint& p, int repeats, double min_spacing) {
  Scene s = base;
  s.quality.slice_spacing = p.spacing * min_spacing;
  s.quality.early_termination = p.early_termination;
  RenderOptions o;
  o.method = Method::LightVolume;
  o.light_volume_resolution = p.resolution;
  const TimedFrames t = time_frames(s, volume, o, repeats);
  const RenderResult& res = t.last;
  const ReferenceError e = image_difference(res.image, reference);
  return {{"method", "lightvolume"},
          {"slice_spacing_voxels", p.spacing},
          {"light_resolution", p.resolution},
          {"light_volume_resolution", res.stats["light_volume"]["resolution"]},
          {"light_volume_bytes", res.stats["light_volume"]["bytes"]},
          {"device_bytes", res.stats["device_bytes"]},
          {"early_termination", p.early_termination},
          {"tf_table_size", s.quality.tf_table_size},
          {"bricks", {1, 1, 1}},
          {"time_ms", t.median_wall_ms()},
          {"device_ms", t.median_device_ms()},
          {"device_ms_light_sweep", res.stats["device_ms_light_sweep"]},
          {"device_ms_ray_cast", res.stats["device_ms_ray_cast"]},
          {"samples", res.stats["samples"]},
          {"rmse", e.rms},
          {"max_abs", e.max_abs},
          {"psnr_db", psnr(e.rms)}};
}

std::vector<LightVolumePoint> lightvolume_points() {
  std::vector<LightVolumePoint> points;
  for (double spacing : {2.0, 1.0, 0.5, 0.25})
    for (int res : {32, 64, 128, 256}) points.push_back({spacing, res, false});
  // Finer light volumes only at fine steps, where they can pay (384: ~0.25 GB, 512: ~0.6 GB).
  points.push_back({0.5, 384, false});
  points.push_back({0.25, 384, false});
  points.push_back({0.25, 512, false});
  points.push_back({0.5, 128, true});
  return points;
}

void print_lightvolume_row(const LightVolumePoint& p, const json& r) {
  const json& g = r["light_volume_resolution"];
  const std::string grid = std::to_string(g[0].get<int>()) + "x" + std::to_string(g[1].get<int>()) + "x" +
                           std::to_string(g[2].get<int>());
  std::printf("%-8.2f %-6d %-3d %-14s %10.1f %10.1f %10.2e %10.2e %8.1f\n", p.spacing, p.resolution,
              int(p.early_termination), grid.c_str(), r["light_volume_bytes"].get<double>() / 1048576.0,
              r["time_ms"].get<double>(), r["rmse"].get<double>(), r["max_abs"].get<double>(),
              r["psnr_db"].get<double>());
}

void add_lightvolume_rows(json& rows, const Scene& scene, const Volume& volume, const Image& reference, int repeats,
                          double min_spacing, Progress& progress) {
  progress.clear();
  std::printf("lightvolume:\n%-8s %-6s %-3s %-14s %10s %10s %10s %10s %8s\n", "step", "res", "ET", "grid", "MiB",
              "time_ms", "rmse", "max_abs", "psnr");
  for (const LightVolumePoint& p : lightvolume_points()) {
    progress.clear();
    std::fprintf(stderr, "  lightvolume: step %.2f, light volume %d, ET %d\n", p.spacing, p.resolution,
                 int(p.early_termination));
    const json r = measure_lightvolume(scene, volume, reference, p, repeats, min_spacing);
    progress.clear();
    print_lightvolume_row(p, r);
    rows.push_back(r);
    progress.update(int(rows.size()));
  }
}

// With translucency (light.scattering) the rows that do not render it yet are left out:
// splits and the light-volume method (docs/translucency.md).
std::vector<Point> slicing_points(bool scattering) {
  std::vector<Point> points;
  for (double spacing : {2.0, 1.0, 0.5, 0.25})
    for (int res : {64, 128, 256, 512}) points.push_back({spacing, res, false, 4096, {1, 1, 1}});
  points.push_back({0.5, 256, true, 4096, {1, 1, 1}});
  points.push_back({0.5, 256, false, 256, {1, 1, 1}});
  points.push_back({0.5, 256, false, 64, {1, 1, 1}});
  if (!scattering) points.push_back({0.5, 256, false, 4096, {2, 2, 2}});
  for (double spacing : {1.0, 0.5, 0.25})
    for (int res : {256, 512}) points.push_back({spacing, res, false, 4096, {1, 1, 1}, true});
  return points;
}

// `--sweep defaults`: what the default quality's settings buy, as they are used (early
// termination on, light 512): spacing 1..1/8 voxel post-classified and pre-integrated,
// beside early termination off and a 2048 light buffer at the default spacing.
std::vector<Point> default_quality_points() {
  std::vector<Point> points;
  for (bool pre : {false, true})
    for (double spacing : {1.0, 0.5, 0.25, 0.125}) points.push_back({spacing, 512, true, 4096, {1, 1, 1}, false, pre});
  for (bool pre : {false, true}) points.push_back({0.5, 512, false, 4096, {1, 1, 1}, false, pre});
  points.push_back({0.5, 2048, true, 4096, {1, 1, 1}});
  return points;
}

void print_slicing_rows(const json& rows) {
  std::printf("%-8s %-6s %-3s %-3s %-5s %-6s %10s %10s %10s %8s\n", "spacing", "light", "ET", "pre", "TF", "bricks",
              "time_ms", "rmse", "max_abs", "psnr");
  for (const json& r : rows)
    std::printf("%-8.3f %-6d %-3d %-3d %-5d %dx%dx%d  %10.1f %10.2e %10.2e %8.1f\n", r["slice_spacing_voxels"].get<double>(),
                r["light_resolution"].get<int>(), int(r["early_termination"].get<bool>()),
                int(r["preintegrated"].get<bool>()),
                r["tf_table_size"].get<int>(), r["bricks"][0].get<int>(), r["bricks"][1].get<int>(),
                r["bricks"][2].get<int>(), r["time_ms"].get<double>(), r["rmse"].get<double>(),
                r["max_abs"].get<double>(), r["psnr_db"].get<double>());
}

// The reference at step h and h/2: the finer is the ground truth, their difference
// estimates its own error (second order: about a third of that difference).
struct References {
  ReferenceOptions fine, coarse;
  Image image;
  double ms = 0, self_rms = 0;
};

References reference_images(const Scene& scene, const Volume& volume, double step) {
  References r;
  r.fine.eye_step = r.fine.light_step = r.fine.scattering.step = step;
  r.coarse.eye_step = r.coarse.light_step = r.coarse.scattering.step = 2 * step;
  const auto t0 = std::chrono::steady_clock::now();
  r.image = render_reference(scene, volume, r.fine);
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.self_rms = image_difference(r.image, render_reference(scene, volume, r.coarse)).rms;
  return r;
}

int run_accuracy_bench(const OptionValues& args) {
  const std::string scene_path = args.get<std::string>("--scene", "");
  const int size = args.get<int>("--size", kSize), repeats = args.get<int>("--repeats", kRepeats);
  Scene scene = scene_path.empty() ? default_scene() : load_scene_file(scene_path);
  const Volume volume = load_volume(scene.volume);
  resolve_scene(scene, volume);
  scene.image.width = scene.image.height = size;
  const double min_spacing = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});

  std::fprintf(stderr, "dtvr-bench accuracy: reference integrals (%dx%d) ...\n", size, size);
  const References ref =
      reference_images(scene, volume, args.get<double>("--reference-step", kReferenceStep) * min_spacing);
  const bool scattering = scene.light.scattering.on();
  const std::string sweep = args.get<std::string>("--sweep", "all");
  const bool all = sweep == "all";
  const std::vector<Point> points = all ? slicing_points(scattering) : default_quality_points();
  const size_t lightvolume_rows = scattering || !all ? 0 : lightvolume_points().size();
  Progress progress("dtvr-bench accuracy", "rows", int(points.size() + lightvolume_rows));
  json rows = json::array();
  for (const Point& p : points) {
    progress.clear();
    std::fprintf(stderr, "  spacing %.2f, light %d, ET %d, TF %d, bricks %dx%dx%d%s\n", p.spacing,
                 p.light_resolution, int(p.early_termination), p.tf_table_size, p.bricks.x, p.bricks.y,
                 p.bricks.z, p.half_buffers ? ", float16 buffers" : "");
    rows.push_back(measure(scene, volume, ref.image, p, repeats, min_spacing));
    progress.update(int(rows.size()));
  }
  json out = {{"scene", scene_path.empty() ? "(default scene)" : scene_path},
              {"image", {size, size}},
              {"reference", {{"eye_step", ref.fine.eye_step}, {"light_step", ref.fine.light_step},
                             {"time_ms", ref.ms},
                             {"rms_change_when_halving_step", ref.self_rms},
                             {"estimated_rms_error", ref.self_rms / 3.0}}},
              {"scattering", scattering},
              {"rows", rows}};
  progress.clear();
  print_slicing_rows(rows);
  std::printf("reference: step %.3g, its RMS change when halving %.2e (estimated error %.2e)\n", ref.fine.eye_step,
              ref.self_rms, ref.self_rms / 3.0);
  if (!scattering && all) add_lightvolume_rows(out["rows"], scene, volume, ref.image, repeats, min_spacing, progress);
  progress.clear();
  const std::string json_out = args.get<std::string>("--json", "");
  if (!json_out.empty()) write_text_atomically(json_out, out.dump(2) + "\n");
  return 0;
}

}  // namespace

BenchCommand accuracy_bench_command() {
  return {"accuracy",
          "[--scene S.json] [--size N] [--repeats R] [--reference-step H] [--sweep all|defaults] [--json OUT]",
          "      error against the reference integrator (SPEC section 2) and frame time for a sweep of\n"
          "      slice spacing x light resolution, early termination, TF table size, bricks and\n"
          "      16-bit buffers, and of --method lightvolume's step x light volume resolution\n",
          {{"--scene", "S.json", read::text(), "", "the scene (default: the embedded one)"},
           {"--size", "N", read::integer(8, 1024), "", "image width and height (default 64)"},
           {"--repeats", "R", read::integer(1, 100), "", "timed frames per point (default 3)"},
           {"--reference-step", "H", read::number(), "",
            "the reference's step, in units of the smallest voxel\nspacing (default 0.5)"},
           {"--sweep", "all|defaults", read::one_of({"all", "defaults"}), "",
            "all (default): the sweep above; defaults: spacing 1..1/8 voxel at\nlight 512 with early termination, post-classified and pre-integrated"},
           {"--json", "OUT", read::text(), "", "also write the rows as JSON"}},
          run_accuracy_bench};
}

}  // namespace dtvr
