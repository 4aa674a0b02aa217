// The samples a slice launch takes, counted from the slicer's geometry (dtvr-sim's device
// model, kernel_model.h): a kernel's work-items cover a plane's bounding rectangle, but
// only those whose ray meets the plane inside the swept box sample the volume (the
// others leave after the ray's test, kernels/slice.cl), and at oblique views the two
// differ by up to 2.3x (docs/simulation.md#validation). The cut of the box by the plane
// is slice_polygon's convex polygon; mapped to the image (perspective or orthographic)
// or along the light to the light grid it stays convex, and a pixel (texel) samples when
// its centre lies inside it.
//
// Pass 1's light kernel takes fewer: for each receiver only the samples before the light
// ray enters the receiver's light box (kernels/slice.cl before_receiver), which lie in a
// slice's polygon but not in any one cell set of it; shadow_samples counts those per texel.
//
// Geometric counts: the kernels also stop sampling where early termination ends a ray,
// which depends on the voxels; with quality.early_termination off the kernel's counters
// (dtvr render --stats) equal these (bench/sim/check_sim.py asserts it).
#pragma once
#include <cstdint>
#include <vector>

#include "host/slicing/frame_setup.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

// Cells (x, y) of the union of `rects` whose centre (x + 0.5, y + 0.5) lies in the convex
// hull of `polygon` (cell coordinates, any order).
uint64_t cells_in_polygon(const std::vector<glm::dvec2>& polygon, const std::vector<Rect>& rects);

// Pixels of `rect` whose eye ray meets plane `position` inside `box` (all of `rect` when
// the cut reaches behind a perspective eye, where the polygon does not map to the image).
uint64_t eye_samples(const FrameSetup& frame, const Box& box, double position, const Rect& rect);

// Texels of the union of `rects` whose light ray meets plane `position` inside `box`.
uint64_t light_samples(const FrameSetup& frame, const Box& box, double position, const std::vector<Rect>& rects);

// Pass 1's samples of one sweep over the planes `box` meets: over the texels of the union
// of `maps`, those on planes whose sample lies in `box` and, for some receiver k whose
// map maps[k] holds the texel, before the light ray enters receivers[k] (its light box).
uint64_t shadow_samples(const FrameSetup& frame, const Box& box, const std::vector<Rect>& maps,
                        const std::vector<Box>& receivers);

}  // namespace dtvr
