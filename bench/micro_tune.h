// `dtvr-micro tune`: a small sweep of the slice kernels' launch settings (pixels per
// work-item x work-group shape) on one device, scored by the device time of eye_slice +
// light_slice on three slices of the default scene at 512^2; the best is stored in the
// tuning file (host/tuning.h) under the device's key, where BrickRenderer reads it.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/cl/cl_runtime.h"
#include "host/cl/tuning.h"

namespace dtvr {

// Runs the sweep, prints a table, returns {"candidates": [...], "best": {...}}; stores
// the best in `path` when it is not empty.
nlohmann::json run_tune(ClDevice& device, const std::string& path);

}  // namespace dtvr
