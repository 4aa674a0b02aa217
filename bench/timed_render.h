// How every dtvr-bench command times frames: one warm-up frame of dtvr::render() (program
// builds, PoCL's per-local-size compiles), then `repeats` timed frames.
#pragma once
#include <vector>

#include <nlohmann/json.hpp>

#include "bench/median.h"
#include "host/methods/render.h"

namespace dtvr {

struct TimedFrames {
  RenderResult last;  // the last timed frame (the warm-up with repeats 0)
  std::vector<double> wall_ms, device_ms;  // per timed frame: wall_ms.frame, kernel_device_ms
  double median_wall_ms() const { return median(wall_ms); }
  double median_device_ms() const { return median(device_ms); }
};

TimedFrames time_frames(const Scene& scene, const Volume& volume, const RenderOptions& options, int repeats);

// Device time of the per-sample kernels in a frame's --stats: the slicer's eye and light
// kernels over both passes, or the ray caster's light sweep and ray cast; 0 for the
// reference. ("Other" device work, buffer fills and multiplies, is not counted.)
double kernel_device_ms(const nlohmann::json& stats);

}  // namespace dtvr
