#include "bench/timed_render.h"

namespace dtvr {

double kernel_device_ms(const nlohmann::json& stats) {
  if (stats.contains("device_ms_ray_cast"))
    return stats["device_ms_light_sweep"].get<double>() + stats["device_ms_ray_cast"].get<double>();
  double ms = 0;
  for (const char* pass : {"shadow_pass", "render_pass"})
    if (stats.contains(pass))
      ms += stats[pass]["device_ms_eye"].get<double>() + stats[pass]["device_ms_light"].get<double>() +
            stats[pass].value("device_ms_spread", 0.0);
  return ms;
}

TimedFrames time_frames(const Scene& scene, const Volume& volume, const RenderOptions& options, int repeats) {
  TimedFrames t;
  t.last = render(scene, volume, options);  // warm-up
  for (int r = 0; r < repeats; ++r) {
    t.last = render(scene, volume, options);
    t.wall_ms.push_back(t.last.stats["wall_ms"]["frame"].get<double>());
    t.device_ms.push_back(kernel_device_ms(t.last.stats));
  }
  return t;
}

}  // namespace dtvr
