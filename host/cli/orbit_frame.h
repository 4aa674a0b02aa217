// The turning volume of the paper's benchmark (orbit.h): pure camera arithmetic, apart
// from the renderer so that the simulator (bench/sim) turns its frames exactly alike.
#pragma once
#include "host/core/scene.h"

namespace dtvr {

// The scene as seen when the volume is turned by frame `i` of `frames`: a full turn about
// the camera's up axis and half a turn about its right axis over the sequence (camera and
// light turned the opposite way, which is the same picture).
Scene orbit_frame(const Scene& scene, int i, int frames);

}  // namespace dtvr
