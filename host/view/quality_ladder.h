// Progressive quality for `dtvr view`: while the user drags, frames are rendered at a
// reduced level (a smaller image, light buffer and slice count) chosen to hold a
// frame-rate target; when input stops the full quality is rendered.
//
// The level comes from measured frame times, not fixed guesses: a level that ran lately
// is predicted by what it took (smoothed), any other by a line t = fixed + per_work ×
// work fitted to the levels measured lately and to the full-quality frames (work ∝
// pixels × slices, so a level's work relative to full quality is scale² / spacing_factor).
// "Lately" matters: a level left after one slow frame (the machine is shared) would
// otherwise keep that time for good, and the ladder would only ever step down.
#pragma once
#include <vector>

#include "host/core/scene.h"

namespace dtvr {

struct QualityLevel {
  double scale = 1.0;           // image and light-buffer size, relative to the scene's
  double spacing_factor = 1.0;  // slice spacing, relative to the scene's
  double work() const { return scale * scale / spacing_factor; }
};

class QualityLadder {
 public:
  // frame_budget_s: the time one interactive frame may take (1 / frame-rate target,
  // less what sending and drawing need).
  explicit QualityLadder(double frame_budget_s);

  // The best level predicted to fit the budget (index into levels()). Public for tests.
  int choose() const;
  double predicted(int level) const { return predicted_seconds(level); }
  // A frame of `level` (or of full quality: level -1) took `seconds` to render.
  void record(int level, double seconds);
  const std::vector<QualityLevel>& levels() const { return levels_; }

 private:
  struct Fit {
    double fixed_s = 0, per_work_s = 0;
  };
  double predicted_seconds(int level) const;
  Fit fit_cost() const;
  bool measured() const;
  bool fresh(size_t level) const;

  double budget_s_;
  std::vector<QualityLevel> levels_;  // from full work down
  std::vector<double> measured_s_;    // smoothed seconds per level; < 0: never ran
  std::vector<long> measured_at_;     // the frame count when each level last ran
  long frames_ = 0;                   // frames recorded so far
  double full_s_ = -1;                // smoothed seconds of a full-quality frame
};

// The scene of a reduced frame: image and light buffer scaled, slices spread out, and
// no error target (its planner renders pilots; the reduced settings replace it).
// `scene` must be resolved (an explicit slice spacing).
Scene reduced_scene(const Scene& scene, const QualityLevel& level);

}  // namespace dtvr
