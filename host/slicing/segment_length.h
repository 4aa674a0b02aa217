// How long the segments between neighbouring slice planes get along a frame's rays: what
// pre-integrated classification (quality.preintegrated) reaches back over, for the ghost
// layer a brick needs and for the margin that keeps empty-space skipping exact.
#pragma once
#include "host/slicing/frame_setup.h"

namespace dtvr {

// The longest segment along the light ray and along the eye rays through the image's
// corners, edge midpoints and centre (perspective rays vary; a ray beyond these that
// reaches past the ghost layer falls back to a point sample).
double segment_reach(const FrameSetup& frame);

// How far back along the light from its lookup point the eye kernel samples the medium
// the midpoint rule carries the light through (kernels/slice.cl carried_extinction): a
// quarter of the light step, with the midpoint rule on (half with pre-integration's
// sub-samples, which reach that far: sub_sampled_segment); nothing without it.
double light_carry_reach(const FrameSetup& frame);

// The longest segment of any ray of the frame, for skipping, which must be exact: along
// the light, and along the eye rays, whose angle to the slice normal peaks at an image
// corner when every ray crosses the planes the same way (p . n is linear over the image
// plane, so the corners' signs decide; the rays within an angle of n form a convex cone).
// Else, or near parallel: the volume's diagonal, as long as any segment that is not
// point-classified can be (both its ends lie in the volume, kernels/sampling.h).
double longest_segment(const FrameSetup& frame);

// What the visible cells of empty-space skipping grow by with pre-integration
// (SkipGrid::set_margin). A sample classifies the segment back to the previous plane.
// The scalar runs continuously along the ray and takes every value between the
// segment's ends, so a segment with any opacity passes through a visible cell, though
// both its ends may lie in hidden ones (a TF spike between their values). Growing the
// visible cells by the frame's longest segment (the factor covers float rounding) puts
// both ends of every such segment inside the swept region, on planes whose launches
// cover the pixel (texel): its previous sample is the one the previous plane stored, as
// without skipping. A pixel the launches leave out for some planes keeps an older
// previous sample (or takes a first one from the volume), which is harmless: every
// segment from there to the next launch that covers it misses the visible cells (else
// both its ends would be covered), so the ray ran through hidden cells only, all values
// between that old sample and the new one are ones the TF hides, and that segment's
// opacity is exactly 0 either way (the running integrals do not change over a hidden
// range). Exact, with no work per sample (tests/preintegration_test.cpp).
double preintegration_margin(const FrameSetup& frame);

}  // namespace dtvr
