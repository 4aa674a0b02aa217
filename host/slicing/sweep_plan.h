// The launches of one pass's sweep over the slice planes, as rectangles: at each plane,
// the framelet pixels the eye kernel covers and the light-buffer texels the light kernel
// covers, the tightest that still hold every sample that can have any opacity.
#pragma once
#include <vector>

#include "host/slicing/frame_setup.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

// What a pass sweeps, already cut to the region the TF can show anything in.
struct SweepRegions {
  bool eye_pass = false;  // pass 2 (eye and light kernels), else pass 1 (light only)
  Box eye;                // the brick's part that the eye kernel samples
  Box light;              // the part the light kernel sweeps
  Rect frame, lrect;      // the framelet's and the light buffer's rectangles
  // Empty-space skipping's visible cells (SkipGrid), or null without skipping.
  const std::vector<Box>* visible_cells = nullptr;
};

struct SliceLaunch {
  float position = 0;  // the plane's position along the slice normal
  Rect eye, light;     // empty: no launch of that kernel on this plane
};

// From the first plane either region meets to the last the pass needs (in an eye pass,
// the last eye plane: the light buffer is not read after it), in sweep order. Each
// plane's rectangle is the region's cut by the plane, and, with visible cells, the union
// of those cells' rectangles on the planes they meet (tighter where the content is sparse).
std::vector<SliceLaunch> plan_sweep(const FrameSetup& frame, const SweepRegions& regions);

}  // namespace dtvr
