// Mapping bricks to workers (an OpenCL device in a rank) by measured speed: the longest
// processing time first heuristic on uniform machines. Bricks are taken from the most
// to the least costly and each goes to the worker that would finish it earliest, so a
// device twice as fast ends up with about twice the work.
#pragma once
#include <vector>

namespace dtvr {

// cost[b] > 0 (e.g. voxels or last frame's time), speed[w] > 0 (work per second).
// Returns worker[b]. Deterministic: ties go to the lower index, so every rank computes
// the same mapping from the same inputs.
std::vector<int> assign_by_speed(const std::vector<double>& cost, const std::vector<double>& speed);

// The predicted finishing time of the busiest worker under `assignment`.
double makespan(const std::vector<double>& cost, const std::vector<double>& speed,
                const std::vector<int>& assignment);

}  // namespace dtvr
