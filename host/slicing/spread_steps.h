// How many explicit spread steps a slice of translucency needs (kernels/scattering.h)
// and the weight of each: the sideways term (spread^2 sigma / 2) Lap S over one slice's
// light_step, on a light grid of texels du x dv, split into `steps` five-point steps of
// weight sigma * (weight_u, weight_v). Every step stays a convex combination (a discrete
// maximum principle: stable, no overshoot) while 2 sigma (weight_u + weight_v) <= 1, so
// the count comes from the largest sigma the frame's TF table can give. An even count:
// the steps alternate between two sets of planes and end where they started.
#pragma once
#include <vector>

namespace dtvr {

struct SpreadSteps {
  int steps = 0;  // 0: nothing spreads (spread 0, or a TF without extinction)
  double weight_u = 0.0, weight_v = 0.0;
};

SpreadSteps spread_steps(double spread, double light_step, double du, double dv, double sigma_max);

// How `steps` spread steps go into launches of the fused kernel (kernels/spread_block.h)
// that take at most `block` steps each: as few launches as that allows, the steps shared
// out as evenly as they go. Empty for no steps.
std::vector<int> spread_launches(int steps, int block);

}  // namespace dtvr
