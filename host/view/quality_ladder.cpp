#include "host/view/quality_ladder.h"

#include <algorithm>
#include <cmath>

namespace dtvr {

namespace {

// From full quality down to a sixteenth of the image side and a quarter of the slices;
// sorted by work. The image shrinks first (the page upscales it smoothly), the slices
// spread out after (fewer slices blur shadows and change the look more).
const std::vector<QualityLevel>& default_levels() {
  static const std::vector<QualityLevel> levels = {
      {1.0, 1.0},  {0.75, 1.0}, {0.75, 1.5},  {0.5, 1.0},    {0.5, 1.5},   {0.5, 2.0},
      {0.375, 2.0}, {0.25, 2.0}, {0.25, 3.0}, {0.1875, 3.0}, {0.125, 4.0},
  };
  return levels;
}

// Frame times are noisy on a shared machine: each new measurement moves the estimate
// half way.
double smooth(double old_value, double sample) { return old_value < 0 ? sample : 0.5 * (old_value + sample); }

// How many frames a level's measurement speaks for once the ladder has left it: at the
// 10-30 frames a second of a drag, one to three seconds, after which the level above is
// tried again if the fit of the levels that ran since says that it fits.
constexpr long kFreshFrames = 30;

}  // namespace

QualityLadder::QualityLadder(double frame_budget_s)
    : budget_s_(frame_budget_s), levels_(default_levels()), measured_s_(levels_.size(), -1.0),
      measured_at_(levels_.size(), 0) {}

bool QualityLadder::fresh(size_t level) const {
  return measured_s_[level] >= 0 && frames_ - measured_at_[level] <= kFreshFrames;
}

// A level that ran lately is predicted by what it took; any other by the line
// t = fixed + per_work * work through what the levels that ran lately (and full quality) took.
double QualityLadder::predicted_seconds(int level) const {
  if (fresh(size_t(level))) return measured_s_[size_t(level)];
  const Fit fit = fit_cost();
  return fit.fixed_s + fit.per_work_s * levels_[size_t(level)].work();
}

// Least squares over the measured (work, seconds) points; with one point, or a slope
// the noise made negative, all of the time is taken as proportional to work.
QualityLadder::Fit QualityLadder::fit_cost() const {
  double n = 0, sw = 0, st = 0, sww = 0, swt = 0;
  const auto add = [&](double w, double t) {
    n += 1, sw += w, st += t, sww += w * w, swt += w * t;
  };
  for (size_t i = 0; i < levels_.size(); ++i)
    if (fresh(i)) add(levels_[i].work(), measured_s_[i]);
  if (full_s_ >= 0) add(1.0, full_s_);
  const double denominator = n * sww - sw * sw;
  Fit fit;
  if (n >= 2 && denominator > 1e-12) {
    fit.per_work_s = (n * swt - sw * st) / denominator;
    fit.fixed_s = std::max(0.0, (st - fit.per_work_s * sw) / n);
  }
  if (!(fit.per_work_s > 0)) fit = {0.0, st / sw};
  return fit;
}

int QualityLadder::choose() const {
  const int n = int(levels_.size());
  if (!measured()) return n / 2;  // nothing measured yet: a middle guess
  for (int i = 0; i < n; ++i)
    if (predicted_seconds(i) <= budget_s_) return i;
  return n - 1;
}

bool QualityLadder::measured() const {
  if (full_s_ >= 0) return true;
  for (size_t i = 0; i < levels_.size(); ++i)
    if (fresh(i)) return true;
  return false;
}

void QualityLadder::record(int level, double seconds) {
  ++frames_;
  if (level < 0) {
    full_s_ = smooth(full_s_, seconds);
    return;
  }
  double& slot = measured_s_[size_t(level)];
  // A stale estimate is not averaged in: the machine's load may have changed since.
  slot = smooth(fresh(size_t(level)) ? slot : -1.0, seconds);
  measured_at_[size_t(level)] = frames_;
}

Scene reduced_scene(const Scene& scene, const QualityLevel& level) {
  Scene s = scene;
  const auto scaled = [&](int n, int at_least) {
    return std::max(std::min(n, at_least), int(std::lround(n * level.scale)));
  };
  s.image.width = scaled(scene.image.width, 16);
  s.image.height = scaled(scene.image.height, 16);
  s.quality.light_resolution = scaled(scene.quality.light_resolution, 32);
  s.quality.light_resolution_given = true;
  s.quality.slice_spacing = scene.quality.slice_spacing * level.spacing_factor;
  s.quality.slice_spacing_auto = false;
  s.quality.error_target = 0.0;
  return s;
}

}  // namespace dtvr
