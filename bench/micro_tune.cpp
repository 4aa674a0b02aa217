#include "bench/micro_tune.h"

#include <algorithm>
#include <cstdio>

#include "bench/median.h"
#include "bench/micro_slice.h"

namespace dtvr {

nlohmann::json run_tune(ClDevice& device, const std::string& path) {
  SliceFixture f(device, SliceCaseSpec{512, 128, VoxelType::UInt8});
  const int n = f.slice_count();
  const int slices[3] = {n / 4, n / 2, 3 * n / 4};
  const std::pair<int, int> shapes[] = {{16, 8}, {32, 4}, {64, 2}, {128, 1}, {8, 8}, {16, 16}, {32, 8}, {64, 4}};
  nlohmann::json candidates = nlohmann::json::array();
  KernelTuning best;
  double best_ms = 1e300;
  std::printf("%-6s %-8s %12s\n", "lanes", "group", "eye+light ms");
  for (int vw : {1, 4, 8, 16})
    for (const auto& [lx, ly] : shapes) {
      if (lx < vw) continue;  // a work-group narrower than one work-item's pixels
      const KernelTuning t{vw, lx, ly};
      double ms = 0;
      for (int k : slices) {
        f.run_eye(k, t);  // warm-up: PoCL compiles each local size on first launch
        f.run_light(k, t);
        std::vector<double> eye, light;
        for (int rep = 0; rep < 3; ++rep) {
          eye.push_back(f.run_eye(k, t));
          light.push_back(f.run_light(k, t));
        }
        ms += 1e3 * (median(eye) + median(light));
      }
      std::printf("%-6d %3dx%-4d %12.3f\n", vw, lx, ly, ms);
      std::fflush(stdout);
      candidates.push_back({{"vector_width", vw}, {"local_x", lx}, {"local_y", ly}, {"ms", ms}});
      if (ms < best_ms) {
        best_ms = ms;
        best = t;
      }
    }
  const KernelTuning fallback = default_tuning(device.info().type);
  std::printf("best: %d lanes, %dx%d (%.3f ms; default %d lanes %dx%d)\n", best.vector_width, best.local_x,
              best.local_y, best_ms, fallback.vector_width, fallback.local_x, fallback.local_y);
  if (!path.empty()) {
    store_tuning(path, tuning_key(device.info()), best);
    std::printf("stored under \"%s\" in %s\n", tuning_key(device.info()).c_str(), path.c_str());
  }
  return {{"candidates", candidates},
          {"best", {{"vector_width", best.vector_width}, {"local_x", best.local_x}, {"local_y", best.local_y},
                    {"ms", best_ms}}},
          {"scored_on", "eye_slice + light_slice, slices n/4, n/2, 3n/4 of the default scene, 512^2, 128^3 uint8"}};
}

}  // namespace dtvr
