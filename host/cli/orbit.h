// The paper's measurement protocol (§6): N frames while the volume turns about two axes,
// so that the bricks' visibility order keeps changing; reports average frame rate,
// average shadow-pass rate, shadow overhead (shadow pass time over frame time, the
// paper's definition) and bytes sent per rank per frame; and, per frame, each rank's
// resident memory and open file descriptors, which a soak run watches for growth.
#pragma once
#include <functional>

#include <nlohmann/json.hpp>

#include "host/slicing/distributed_renderer.h"
#include "host/cli/orbit_frame.h"
#include "host/core/scene.h"

namespace dtvr {

// Renders the orbit; the summary (and per-frame rows) are valid on every rank. `ranks`
// is the renderer's (nullptr: one process); every rank calls this. `on_frame` (may be
// empty) hears the number of frames done after each frame.
nlohmann::json run_orbit(DistributedRenderer& renderer, Communicator* ranks, const Scene& scene, int frames,
                         const std::function<void(int)>& on_frame = {});

}  // namespace dtvr
