#include "host/methods/quality_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "comm/collectives.h"
#include "host/slicing/distributed_renderer.h"
#include "host/core/error.h"
#include "host/methods/reference.h"

namespace dtvr {

namespace {

constexpr int kPilotSize = 64;  // pixels along the image's longer side
constexpr int kSpacingPilotLight = 256;  // light resolution of the spacing pilots
constexpr int kPlanTag = (1 << 30) + 20;

}  // namespace

PowerLaw fit_power_law(double x1, double d0, double d1, double d01) {
  PowerLaw law;
  law.x1 = x1;
  if (!(d1 > 1e-12) || !(d0 > 1e-12)) {  // nothing changes: no error from this setting
    law.error_at_x1 = std::max({d0, d1, 0.0});
    return law;
  }
  const double rho = std::clamp((d0 * d0 + d1 * d1 - d01 * d01) / (2 * d0 * d1), 0.0, 1.0);
  law.correlation = rho;
  // |I_k - I_3| / e3 for a pilot m = 3 - k steps coarser than the finest.
  auto distance = [rho](double r, int m) {
    const double rm = std::pow(r, m);
    return std::sqrt(std::max(rm * rm + 1 - 2 * rho * rm, 1e-300));
  };
  // d0 / d1 = distance(r, 3) / distance(r, 2) rises with r (r > 1): bisection.
  auto ratio = [&](double p) { const double r = std::pow(2.0, p); return distance(r, 3) / distance(r, 2); };
  const double target = d0 / d1;
  double lo = 0.3, hi = 3.0;
  if (target <= ratio(lo)) hi = lo;
  else if (target >= ratio(hi)) lo = hi;
  for (int i = 0; i < 60 && hi - lo > 1e-9; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ratio(mid) < target ? lo : hi) = mid;
  }
  law.order = 0.5 * (lo + hi);
  const double r = std::pow(2.0, law.order);
  law.error_at_x1 = d1 * r * r / distance(r, 2);
  return law;
}

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The scene at <= kPilotSize pixels a side (same aspect), in one brick.
Scene pilot_scene(const Scene& scene) {
  Scene pilot = scene;
  const double aspect = double(scene.image.width) / scene.image.height;
  pilot.image.width = std::max(8, int(std::lround(aspect >= 1 ? kPilotSize : kPilotSize * aspect)));
  pilot.image.height = std::max(8, int(std::lround(aspect >= 1 ? kPilotSize / aspect : kPilotSize)));
  pilot.distribution.bricks = {1, 1, 1};
  return pilot;
}

struct PilotFits {
  PowerLaw by_spacing, by_light;
};

// Spacing pilots at 2, 1, 1/2, 1/4 voxel with a coarse light (its error is the same in
// all four and cancels); light pilots at 64..512 texels with a 1-voxel spacing. Each
// costs about one small frame (~1.5 s in all for a 256^3 volume here).
PilotFits run_pilots(Scene& pilot, const Volume& volume, const RenderOptions& options, double voxel) {
  DistributedOptions o = options.distributed;
  o.calibrate = false;
  o.display_rank = false;
  o.brick.count_samples = false;
  DistributedRenderer renderer(nullptr, volume, {1, 1, 1}, o);
  auto render_at = [&](double spacing, int light) {
    pilot.quality.slice_spacing = spacing;
    pilot.quality.light_resolution = light;
    return renderer.render(pilot, nullptr);
  };
  std::vector<Image> by_h, by_l;
  for (double f : {2.0, 1.0, 0.5, 0.25}) by_h.push_back(render_at(f * voxel, kSpacingPilotLight));
  for (int l : {64, 128, 256, 512}) by_l.push_back(render_at(voxel, l));
  auto fit_series = [](double x1, const std::vector<Image>& im) {
    return fit_power_law(x1, image_difference(im[0], im[3]).rms, image_difference(im[1], im[3]).rms,
                         image_difference(im[0], im[1]).rms);
  };
  return PilotFits{fit_series(voxel, by_h), fit_series(1.0 / 128, by_l)};
}

// The settings to choose among: the scene's own where it fixes one.
std::vector<double> candidate_spacings(const Scene& scene, double voxel) {
  if (!scene.quality.slice_spacing_auto) return {scene.quality.slice_spacing};
  std::vector<double> spacings;
  for (double f : {2.0, 1.5, 1.0, 0.75, 0.5, 0.35, 0.25, 0.18, 0.125}) spacings.push_back(f * voxel);
  return spacings;
}

std::vector<int> candidate_lights(const Scene& scene) {
  if (scene.quality.light_resolution_given) return {scene.quality.light_resolution};
  return {64, 96, 128, 192, 256, 384, 512, 768, 1024, 1536, 2048};
}

// The cheapest candidate predicted to meet the target, else the most accurate one;
// `candidates` gets every candidate's prediction.
QualityChoice pick_setting(const Scene& scene, const PilotFits& fits, double voxel, nlohmann::json& candidates) {
  const double pixels = double(scene.image.width) * scene.image.height;
  QualityChoice best, most_accurate;
  double best_cost = 1e300;
  candidates = nlohmann::json::array();
  most_accurate.predicted_rms = 1e300;
  for (double h : candidate_spacings(scene, voxel))
    for (int l : candidate_lights(scene)) {
      const double e = std::hypot(fits.by_spacing.at(h), fits.by_light.at(1.0 / l));
      // Work per frame: slices times the pixels and texels each one touches, plus a
      // launch's fixed cost in pixels (~2 x 20 us at ~100 M samples/s on PoCL).
      const double cost = (1.0 / h) * (pixels + double(l) * l + 4096.0);
      candidates.push_back({{"slice_spacing", h}, {"light_resolution", l}, {"predicted_rms", e}, {"cost", cost}});
      if (e <= scene.quality.error_target && cost < best_cost) {
        best_cost = cost;
        best.slice_spacing = h;
        best.light_resolution = l;
        best.predicted_rms = e;
        best.target_met = true;
      }
      if (e < most_accurate.predicted_rms) {
        most_accurate.slice_spacing = h;
        most_accurate.light_resolution = l;
        most_accurate.predicted_rms = e;
      }
    }
  return best.target_met ? best : most_accurate;
}

}  // namespace

QualityChoice choose_quality(const Scene& scene, const Volume& volume, const RenderOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const double voxel = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
  Scene pilot = pilot_scene(scene);
  const PilotFits fits = run_pilots(pilot, volume, options, voxel);
  nlohmann::json candidates;
  QualityChoice choice = pick_setting(scene, fits, voxel, candidates);
  choice.report = {{"error_target", scene.quality.error_target},
                   {"target_met", choice.target_met},
                   {"slice_spacing", choice.slice_spacing},
                   {"slice_spacing_voxels", choice.slice_spacing / voxel},
                   {"light_resolution", choice.light_resolution},
                   {"predicted_rms", choice.predicted_rms},
                   {"pilot", {{"width", pilot.image.width}, {"height", pilot.image.height},
                              {"spacing_error_at_1_voxel", fits.by_spacing.error_at_x1},
                              {"spacing_order", fits.by_spacing.order},
                              {"spacing_error_correlation", fits.by_spacing.correlation},
                              {"light_error_correlation", fits.by_light.correlation},
                              {"light_error_at_128", fits.by_light.error_at_x1},
                              {"light_order", fits.by_light.order},
                              {"ms", ms_since(t0)}}},
                   {"candidates", candidates}};
  return choice;
}

void apply_error_target(Scene& scene, const Volume& volume, const RenderOptions& options,
                        nlohmann::json* report) {
  if (!(scene.quality.error_target > 0)) return;
  if (!scene.quality.slice_spacing_auto && scene.quality.light_resolution_given) return;  // nothing to choose
  Communicator* ranks = options.ranks;
  const bool pilot_here = !ranks || ranks->rank() == 0;
  // Rank 0 runs the pilot and every rank takes its answer, so that all render with the
  // same settings (pilots on different devices could differ in the last bits).
  std::vector<double> mine = {0, 0, 0, 0};  // ok, spacing, light, met
  std::string failure;
  QualityChoice choice;
  if (pilot_here) {
    try {
      choice = choose_quality(scene, volume, options);
      mine = {1, choice.slice_spacing, double(choice.light_resolution), choice.target_met ? 1.0 : 0.0};
    } catch (const Error& e) {
      failure = e.what();
    }
  }
  const std::vector<std::vector<double>> all = allgather_values(ranks, mine, kPlanTag);
  if (all[0][0] != 1) throw Error(pilot_here ? failure : "quality.error_target: the pilot render failed on rank 0");
  scene.quality.slice_spacing = all[0][1];
  scene.quality.light_resolution = int(all[0][2]);
  if (report) *report = pilot_here ? choice.report : nlohmann::json{{"slice_spacing", all[0][1]},
                                                                   {"light_resolution", int(all[0][2])}};
}

}  // namespace dtvr
