#include "host/slicing/spread_steps.h"

#include <algorithm>
#include <cmath>

namespace dtvr {

SpreadSteps spread_steps(double spread, double light_step, double du, double dv, double sigma_max) {
  SpreadSteps s;
  if (!(spread > 0.0) || !(sigma_max > 0.0) || !(light_step > 0.0)) return s;
  // Whole slice: weights a = spread^2 light_step / (2 du^2) (likewise b) per unit sigma;
  // n steps keep 2 sigma_max (a + b) / n <= 1.
  const double a = spread * spread * light_step / (2.0 * du * du);
  const double b = spread * spread * light_step / (2.0 * dv * dv);
  const double needed = 2.0 * sigma_max * (a + b);
  s.steps = 2 * std::max(1, int(std::ceil(needed / 2.0 - 1e-12)));
  s.weight_u = a / s.steps;
  s.weight_v = b / s.steps;
  return s;
}

std::vector<int> spread_launches(int steps, int block) {
  if (steps <= 0 || block <= 0) return {};
  const int launches = (steps + block - 1) / block;
  std::vector<int> out(static_cast<size_t>(launches), steps / launches);
  for (int k = 0; k < steps % launches; ++k) ++out[static_cast<size_t>(k)];
  return out;
}

}  // namespace dtvr
