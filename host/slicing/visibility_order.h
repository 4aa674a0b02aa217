// The order in which the eye sees the bricks (pass 3 composites in it).
#pragma once
#include <vector>

#include "host/slicing/brick.h"
#include "host/slicing/frame_setup.h"

namespace dtvr {

// Front-to-back order of the bricks for the eye (pass 3's compositing order).
std::vector<int> eye_order(const std::vector<Brick>& bricks, const FrameSetup& frame);
}  // namespace dtvr
