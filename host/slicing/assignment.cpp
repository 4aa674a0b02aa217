#include "host/slicing/assignment.h"

#include <algorithm>
#include <numeric>

#include "host/core/error.h"

namespace dtvr {

std::vector<int> assign_by_speed(const std::vector<double>& cost, const std::vector<double>& speed) {
  if (speed.empty()) throw Error("no workers to assign bricks to");
  for (double s : speed)
    if (!(s > 0)) throw Error("worker speeds must be positive");
  std::vector<int> order(cost.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return cost[a] > cost[b]; });
  std::vector<double> load(speed.size(), 0.0);
  std::vector<int> worker(cost.size(), 0);
  for (int b : order) {
    int best = 0;
    double best_finish = (load[0] + cost[b]) / speed[0];
    for (size_t w = 1; w < speed.size(); ++w) {
      const double finish = (load[w] + cost[b]) / speed[w];
      if (finish < best_finish - 1e-12 * best_finish) {
        best = int(w);
        best_finish = finish;
      }
    }
    worker[b] = best;
    load[best] += cost[b];
  }
  return worker;
}

double makespan(const std::vector<double>& cost, const std::vector<double>& speed,
                const std::vector<int>& assignment) {
  std::vector<double> load(speed.size(), 0.0);
  for (size_t b = 0; b < cost.size(); ++b) load[assignment[b]] += cost[b];
  double worst = 0;
  for (size_t w = 0; w < speed.size(); ++w) worst = std::max(worst, load[w] / speed[w]);
  return worst;
}

}  // namespace dtvr
