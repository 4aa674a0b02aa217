// `dtvr-bench stability --json OUT`: sweeps the cases where half-angle slicing is known
// to fail (the scenes of tests/test_scenes.h that tests/stability_cases_test.cpp bounds)
// and writes one JSON row per point; bench/stability_chart.py draws one panel per case.
//   angle       light 0..180 deg from the view in 1 deg steps (plus fractions near 0 and
//               180): error against the reference, image change per degree
//   grazing     thin slab at 0..89.5 deg from its normal x spacing: error, high-frequency
//               energy against the reference's (slice-aliasing stripes)
//   opaque      near-opaque TF x spacing: error, early termination on/off, NaN/inf
//   transparent near-transparent TF, very fine slicing, front to back and back to front:
//               float32 accumulation against the double reference
//   spike       narrow TF spike x spacing: error and frame time, post-classified and with
//               quality.preintegrated (the slicer's kernels), lit and unlit; beside them
//               the host emulation of pre-integration (double, eye rays only) that led to
//               adding it, to show what its float tables lose against exact integration
//   bricks      16x1x1 and other splits, with and without empty bricks: difference to
//               the single-brick image
//   close       perspective eye 1 .. 0.1 diagonals from the box and inside it x spacing
// Images are small (default 40x40) because the reference costs eye x light steps a pixel.
#include "bench/stability_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/io/atomic_file.h"
#include "host/core/error.h"
#include "host/cli/options.h"
#include "host/cli/progress.h"
#include "host/slicing/slice_geometry.h"
#include "tests/test_scenes.h"
#include "bench/timed_render.h"

namespace dtvr {
namespace {

using json = nlohmann::json;
using namespace dtvr::testing;

const std::vector<std::string> kCases = {"angle", "grazing", "opaque", "transparent", "spike", "bricks", "close"};

constexpr int kSize = 40;

struct Timed {
  Image image;
  json stats;     // of the last render
  double ms = 0;  // median wall_ms.frame of the timed renders
};

// Slicer image (early termination off unless asked) and, with repeats > 0, the median
// frame time after one warm-up render.
Timed slice(Scene s, const Volume& v, double spacing, int light_res, bool et = false, int repeats = 0) {
  s.quality.slice_spacing = spacing;
  s.quality.light_resolution = light_res;
  s.quality.early_termination = et;
  RenderOptions o;
  o.distributed.calibrate = false;
  TimedFrames f = time_frames(s, v, o, repeats);
  Timed t;
  t.image = std::move(f.last.image);
  t.stats = std::move(f.last.stats);
  t.ms = f.median_wall_ms();
  return t;
}

Image reference(const Scene& s, const Volume& v, double eye_step, double light_step) {
  ReferenceOptions o;
  o.eye_step = eye_step;
  o.light_step = light_step;
  return render_reference(s, v, o);
}

json error_fields(const Image& img, const Image& ref) {
  const ReferenceError e = image_difference(img, ref);
  return {{"rmse", e.rms}, {"max_abs", e.max_abs}, {"rel_rmse", relative_rms(img, ref)},
          {"finite", all_finite(img)}};
}

json row(const std::string& case_name, json fields) {
  fields["case"] = case_name;
  return fields;
}

// The rows of the sweeps as they come, and the progress on a terminal: cases done of
// those asked for (how many rows a case makes is its own business), rows so far.
struct Rows {
  json list = json::array();
  Progress progress;
  int cases_done = 0;
  explicit Rows(int cases) : progress("dtvr-bench stability", "cases", cases) {}
  void begin(const char* what) {
    progress.clear();
    std::fprintf(stderr, "dtvr-bench stability: %s ...\n", what);
  }
  void push_back(json r) {
    list.push_back(std::move(r));
    progress.update(cases_done, std::to_string(list.size()) + " rows");
  }
};

void sweep_angle(Rows& rows, int size) {
  rows.begin("light angle 0..180 deg");
  const Volume volume = stability_blobs(24);
  std::vector<double> angles = {0.25, 0.5, 179.5, 179.75};
  for (int d = 0; d <= 180; ++d) angles.push_back(d);
  std::sort(angles.begin(), angles.end());
  Image previous;
  double previous_deg = -1;
  for (double deg : angles) {
    const Scene s = light_angle_scene(volume, deg, size);
    const Image img = slice(s, volume, 1.0, 96).image;
    json f = error_fields(img, reference(s, volume, 0.25, 0.25));
    f["angle_deg"] = deg;
    f["slice_spacing"] = 1.0;
    f["front_to_back"] = deg > 90.0;
    // Image change against the previous whole degree (the 90-degree switch test's measure).
    if (deg == std::floor(deg) && previous_deg >= 0) f["change_per_degree"] = image_difference(img, previous).rms;
    if (deg == std::floor(deg)) {
      previous = img;
      previous_deg = deg;
    }
    rows.push_back(row("angle", f));
  }
}

void sweep_grazing(Rows& rows, int size) {
  rows.begin("grazing views of a thin slab");
  const int thickness = 3;
  const Volume slab = thin_slab_volume(48, 8, thickness);
  for (double deg : {10.0, 30.0, 60.0, 70.0, 80.0, 85.0, 88.0, 89.0, 89.5}) {
    const Scene s = grazing_slab_scene(slab, thickness, deg, size);
    const Image ref = reference(s, slab, 0.125, 0.125);
    const double ref_hf = high_frequency_energy(ref);
    for (double spacing : {2.0, 1.0, 0.5, 0.25}) {
      const Image img = slice(s, slab, spacing, 128).image;
      json f = error_fields(img, ref);
      f["angle_deg"] = deg;
      f["slice_spacing"] = spacing;
      f["hf_ratio"] = high_frequency_energy(img) / std::max(ref_hf, 1e-300);
      rows.push_back(row("grazing", f));
    }
  }
}

void sweep_opaque(Rows& rows, int size) {
  rows.begin("near-opaque TF");
  const Volume volume = stability_blobs(24);
  Scene s = light_angle_scene(volume, 120, size);
  for (double rd : {1.0, 1e-2, 1e-4}) {
    set_near_opaque_tf(s, rd);
    const Image ref = reference(s, volume, 0.0625, 0.0625);
    for (double spacing : {1.0, 0.5, 0.25, 0.125}) {
      const Timed off = slice(s, volume, spacing, 128, false, 3), on = slice(s, volume, spacing, 128, true, 3);
      json f = error_fields(off.image, ref);
      f["reference_distance"] = rd;
      f["slice_spacing"] = spacing;
      f["time_ms"] = off.ms;
      f["time_ms_et"] = on.ms;
      f["et_max_abs_change"] = image_difference(on.image, off.image).max_abs;
      f["et_finite"] = all_finite(on.image);
      rows.push_back(row("opaque", f));
    }
  }
}

void sweep_transparent(Rows& rows, int size) {
  rows.begin("near-transparent TF, very fine slicing");
  const Volume volume = stability_blobs(24);
  Scene front = light_angle_scene(volume, 180, size);
  set_near_transparent_tf(front, 0.002);
  front.light.ambient = 1.0;  // light-independent: both orders must give the same image
  Scene back = front;
  back.light.direction = -front.light.direction;  // the same planes, back to front
  const Image ref = reference(front, volume, 0.02, 0.02);
  for (double spacing : {0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.0025}) {
    const Image f = slice(front, volume, spacing, 32).image, b = slice(back, volume, spacing, 32).image;
    json r = {{"slice_spacing", spacing},
              {"slices", int(std::ceil(34.0 / spacing))},
              {"rel_rmse_front_to_back", relative_rms(f, ref)},
              {"rel_rmse_back_to_front", relative_rms(b, ref)},
              {"rel_rms_between_orders", relative_rms(f, b)},
              {"finite", all_finite(f) && all_finite(b)}};
    rows.push_back(row("transparent", r));
  }
}

// Pre-integrated classification, emulated in double for the eye rays of `s` (ambient 1,
// no light dependence): samples where each ray meets the slice planes of `spacing`,
// the scalar taken as linear between neighbouring samples, and each segment's colour
// and opacity integrated exactly (32 sub-steps) — what a pre-integrated table of
// sufficient resolution would give the slicer at the same sample positions.
Image preintegrated_eye_image(const Scene& s, const Volume& v, double spacing) {
  const int W = s.image.width, H = s.image.height;
  const CameraBasis cb = make_camera_basis(s.camera, W, H);
  const glm::dvec3 half = 0.5 * v.extent();
  const SliceSetup ss = make_slice_setup(cb.forward, s.light.direction, Box{-half, half}, spacing);
  const TransferFunction& tf = s.transfer_function;
  Image img(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Ray r = eye_ray(s.camera, cb, W, H, x, y);
      double t0, t1;
      if (!clip_ray_to_box(r, -half, half, t0, t1)) continue;
      const double dn = glm::dot(r.direction, ss.normal), on = glm::dot(r.origin, ss.normal);
      // Plane positions along the ray in order of increasing t.
      std::vector<double> ts;
      for (int k = 0; k < ss.count; ++k) {
        const double t = (ss.position(k) - on) / dn;
        if (t >= t0 && t <= t1) ts.push_back(t);
      }
      std::sort(ts.begin(), ts.end());
      double T = 1.0;
      glm::dvec3 C(0.0);
      for (size_t i = 0; i + 1 < ts.size(); ++i) {
        const double xa = v.to_tf_coordinate(v.sample(r.origin + ts[i] * r.direction));
        const double xb = v.to_tf_coordinate(v.sample(r.origin + ts[i + 1] * r.direction));
        const int m = 32;
        const double h = (ts[i + 1] - ts[i]) / m;
        for (int j = 0; j < m; ++j) {
          const glm::dvec4 c = tf.evaluate(xa + (xb - xa) * (j + 0.5) / m);
          const double a = 1.0 - std::exp(-TransferFunction::sigma_from_opacity(c.a, tf.reference_distance) * h);
          C += T * a * glm::dvec3(c);
          T *= 1.0 - a;
        }
      }
      float* p = img.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = float(C[c]);
      p[3] = float(1.0 - T);
    }
  return img;
}

void sweep_spike(Rows& rows, int size) {
  rows.begin("narrow TF spike");
  const Volume volume = radial_volume(32);
  for (double width : {0.02, 0.005}) {
    Scene s = light_angle_scene(volume, 120, size);
    set_spike_tf(s, 0.5, width, 0.5);
    const Image ref = reference(s, volume, 0.02, 0.05);
    Scene unlit = s;  // for the pre-integration comparison (eye rays only)
    unlit.light.ambient = 1.0;
    const Image ref_unlit = reference(unlit, volume, 0.005, 0.005);
    Scene pre = s, pre_unlit = unlit;
    pre.quality.preintegrated = pre_unlit.quality.preintegrated = true;
    for (double spacing : {2.0, 1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125}) {
      const Timed t = slice(s, volume, spacing, 256, false, 3);
      const Timed tp = slice(pre, volume, spacing, 256, false, 3);
      json f = error_fields(t.image, ref);
      f["spike_width"] = width;
      f["shell_voxels"] = width * 16.0;
      f["slice_spacing"] = spacing;
      f["time_ms"] = t.ms;
      f["rel_rmse_unlit"] = relative_rms(slice(unlit, volume, spacing, 256).image, ref_unlit);
      f["rmse_preintegrated"] = image_difference(tp.image, ref).rms;
      f["rel_rmse_preintegrated"] = relative_rms(tp.image, ref);
      f["time_ms_preintegrated"] = tp.ms;
      f["rel_rmse_unlit_preintegrated"] = relative_rms(slice(pre_unlit, volume, spacing, 256).image, ref_unlit);
      f["rel_rmse_unlit_preintegrated_emulated"] =
          relative_rms(preintegrated_eye_image(unlit, volume, spacing), ref_unlit);
      rows.push_back(row("spike", f));
    }
  }
}

void sweep_bricks(Rows& rows, int size) {
  rows.begin("thin and empty bricks");
  Volume full = make_procedural("blobs", {32, 20, 16});
  full.min_max(full.range_lo, full.range_hi);
  const Volume gap = zero_x_range(full, 10, 22);  // an empty middle, which the TF hides
  const std::vector<ViewLight> cases = view_light_cases();
  for (int empty = 0; empty < 2; ++empty) {
    const Volume& v = empty ? gap : full;
    for (const ViewLight& vl : {cases[1], cases[2], cases[4], cases[8]}) {
      Scene s = make_case_scene(v, vl, size, size);
      s.transfer_function.points = {{0.0, 1, 1, 1, 0.0}, {0.05, 1, 1, 1, 0.0}, {1.0, 1, 0.8, 0.5, 0.3}};
      const Timed one = slice(s, v, 0.5, 64, false, 3);
      for (const glm::ivec3& split : {glm::ivec3(2, 1, 1), glm::ivec3(4, 1, 1), glm::ivec3(8, 1, 1),
                                      glm::ivec3(16, 1, 1), glm::ivec3(16, 2, 2)}) {
        s.distribution.bricks = split;
        const Timed t = slice(s, v, 0.5, 64, false, 3);
        json f = {{"empty_middle", bool(empty)},
                  {"view_light", vl.name},
                  {"bricks", {split.x, split.y, split.z}},
                  {"brick_count", split.x * split.y * split.z},
                  {"bricks_skipped", t.stats["bricks_skipped"]},
                  {"max_abs_vs_single", image_difference(t.image, one.image).max_abs},
                  {"time_ms", t.ms},
                  {"time_ms_single", one.ms}};
        rows.push_back(row("bricks", f));
      }
    }
  }
}

void sweep_close(Rows& rows, int size) {
  rows.begin("perspective eye close to and inside the volume");
  const Volume volume = stability_blobs(24);
  for (double gap : {1.0, 0.5, 0.3, 0.1, 0.0, -1.0}) {  // -1: inside
    Scene s = make_case_scene(volume, view_light_cases()[8], size, size);
    if (gap < 0) make_inside_eye(s, glm::dvec3(1.0, -1.5, 0.5), 90);
    else make_close_eye(s, volume, gap, 90);
    const Image ref = reference(s, volume, 0.125, 0.125);
    for (double spacing : {2.0, 1.0, 0.5, 0.25, 0.125}) {
      json f = error_fields(slice(s, volume, spacing, 128).image, ref);
      f["gap_diagonals"] = gap;
      f["inside"] = gap < 0;
      f["slice_spacing"] = spacing;
      rows.push_back(row("close", f));
    }
  }
}

int run_stability_bench(const OptionValues& args) {
  std::vector<std::string> cases = args.all<std::string>("--case");
  if (cases.empty()) cases = kCases;
  const int size = args.get<int>("--size", kSize);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<void (*)(Rows&, int)> sweeps = {sweep_angle, sweep_grazing, sweep_opaque, sweep_transparent,
                                                    sweep_spike, sweep_bricks, sweep_close};
  auto wanted = [&](const std::string& c) { return std::find(cases.begin(), cases.end(), c) != cases.end(); };
  Rows rows(int(std::count_if(kCases.begin(), kCases.end(), wanted)));
  for (size_t i = 0; i < kCases.size(); ++i)
    if (wanted(kCases[i])) {
      sweeps[i](rows, size);
      ++rows.cases_done;
    }
  rows.progress.clear();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const char* kernel_dir = std::getenv("DTVR_KERNEL_DIR");
  const json out = {{"image", {size, size}},
                    {"seconds", seconds},
                    {"kernel_dir", kernel_dir ? kernel_dir : "(embedded)"},
                    {"rows", rows.list}};
  std::printf("dtvr-bench stability: %zu rows in %.0f s\n", rows.list.size(), seconds);
  const std::string json_out = args.get<std::string>("--json", "");
  if (!json_out.empty()) write_text_atomically(json_out, out.dump(1) + "\n");
  return 0;
}

}  // namespace

BenchCommand stability_bench_command() {
  return {"stability",
          "[--size N] [--case NAME ...] [--json OUT]",
          "      sweeps of the cases where half-angle slicing fails (bench/stability_chart.py charts them)\n",
          {{"--size", "N", read::integer(8, 512), "", "image width and height (default 40)"},
           {"--case", "NAME", read::one_of(kCases), "",
            "angle, grazing, opaque, transparent, spike, bricks or close;\nrepeat for several (default: all)"},
           {"--json", "OUT", read::text(), "", "also write the rows as JSON"}},
          run_stability_bench};
}

}  // namespace dtvr
