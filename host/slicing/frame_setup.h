// What every brick of one frame shares: the camera, the global slice planes, the light
// grid, and the FrameParams fields that do not depend on the brick (kernels/dtvr_shared.h).
#pragma once
#include "host/slicing/brick.h"
#include "host/core/camera.h"
#include "kernels/dtvr_shared.h"
#include "host/core/scene.h"
#include "host/slicing/slice_geometry.h"
#include "host/core/volume.h"

namespace dtvr {

// Early termination's thresholds (quality.early_termination): an eye pixel stops once its
// opacity passes kEyeTermination, a light texel once its transmittance falls below
// kLightTermination. Each leaves out at most its margin of the pixel's colour or of the
// light: the paper's 0.99 / 0.01 left up to 1% out and were the largest error on CT data
// with opaque bone (headsq at the default quality: 2.1e-3 RMS against the reference, 8.7e-4
// without termination; docs/accuracy.md), so these are ten times tighter.
constexpr float kEyeTermination = 0.999f;
constexpr float kLightTermination = 0.001f;

struct FrameSetup {
  const Scene* scene = nullptr;
  CameraBasis camera;
  Box volume_box;
  SliceSetup slices;
  LightGrid light;
  // How far a brick's pass-2 light sweep reaches beyond its box: two light texels, the
  // farthest a texel that an eye lookup inside the brick touches can meet the lookup's
  // plane from the lookup point (a plane at most 45 degrees from the light plane); with
  // pre-integration's sub-samples, one eye segment more (make_frame_setup).
  double light_margin = 0;
  // Translucency's exact split with a sideways spread (docs/translucency.md, "Across
  // bricks"): the spread couples every texel of the light plane to its neighbours slice by
  // slice, so no product of per-brick maps carries it. Each brick then sweeps the light
  // itself from the volume's first plane, through every brick before it, up to its own
  // last plane (upstream_light_box): the single brick's light, computed redundantly. The
  // distributed renderer sets it; pass 1 then sends nothing.
  bool light_from_volume_start = false;
  FrameParams params{};  // brick fields left zero
};

// The scene must be resolved (resolve_scene) against the volume.
FrameSetup make_frame_setup(const Scene& scene, const Volume& volume);

// Writes the light grid's fields of FrameParams (basis, origin, texel size, resolution).
void set_light_grid(FrameParams& params, const LightGrid& grid);

// The frame's parameters for one brick: its framelet (`frame_rect`) and light buffer
// (`light_rect`) rectangles, its box as the sample owner and the light sweep's region,
// its voxel buffer, and the TF table size.
FrameParams brick_frame_params(const FrameSetup& frame, const Brick& brick, const Rect& frame_rect,
                               const Rect& light_rect, int tf_size);

// The region a brick's pass-2 light sweep covers: its box grown by the frame's light
// margin when it has neighbours (clipped to the volume), else its box (with
// light_from_volume_start, upstream_light_box instead); and that region's
// footprint on the light grid (the brick's light buffer). Pure geometry, so the frame plan
// (frame_plan.h) and the simulator (bench/sim) use them without a device.
Box brick_light_box(const Brick& brick, const FrameSetup& frame);
Rect brick_light_rect(const Brick& brick, const FrameSetup& frame);
// The part of the volume box on the planes up to the brick's last one (its bounding box):
// every sample the light meets before it reaches the brick's last plane, wherever the
// light then enters the brick.
Box upstream_light_box(const Brick& brick, const FrameSetup& frame);

}  // namespace dtvr
