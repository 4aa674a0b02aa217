// Launch overhead of the per-slice kernels in a real frame (issue #5 target: < 10% of the
// frame time of the default scene at 512^2): the frame's wall time against the device
// time of its kernels, and the time of as many empty launches of the eye kernel's shape.
#pragma once
#include <nlohmann/json.hpp>

#include "host/cl/cl_runtime.h"

namespace dtvr {

// Renders the embedded default scene at size x size on `device` (1 warm-up + `frames`
// timed frames through dtvr::render()) and returns medians: frame_ms, kernel_ms (eye +
// light + other device time), launches, empty_launch_us (per launch, queued as the
// renderer queues them, one wait), and the two overhead fractions of the frame.
nlohmann::json measure_launch_overhead(ClDevice& device, int size, int frames);

}  // namespace dtvr
