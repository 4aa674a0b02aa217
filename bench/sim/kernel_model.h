// The simulator's stand-in for the per-brick kernels (dtvr-sim): what each brick would
// launch in pass 1 and pass 2, counted from the renderer's own sweep planner
// (host/slicing/sweep_plan.h) over the same regions BrickRenderer sweeps, the samples
// those launches take (slice_samples.h), and how long a device takes for it. The kernels themselves never run; their time is injected into the
// simulation as computation on the rank's simulated host.
//
// Regions as BrickRenderer builds them with empty-space skipping off (the simulator has no
// voxels for a skip grid): pass 1, per receiver, the light kernel over the brick's box on
// its map rectangle (its footprint cut to the receiver's light buffer); pass 2 the eye
// kernel over the box on its framelet and the light kernel over its light box.
#pragma once
#include <cstdint>

#include "host/slicing/brick.h"
#include "host/slicing/frame_plan.h"
#include "host/slicing/frame_setup.h"

namespace dtvr {

struct KernelWork {
  uint64_t eye_items = 0, light_items = 0;  // work-items (pixels, texels) of all launches
  // Of those, the ones whose ray meets the plane inside the swept box: the kernel samples
  // the volume there (geometric: early termination, which needs the voxels, not counted).
  uint64_t eye_samples = 0, light_samples = 0;
  uint64_t launches = 0;                    // kernel launches (eye and light)
  void add(const KernelWork& o);
};

// The rectangles the buffers cover (BrickRenderer::framelet_rect and shadow_map without
// a skip grid).
Rect framelet_rect(const FrameSetup& frame, const Brick& brick);
Rect shadow_map_rect(const FrameSetup& frame, const Brick& brick, const ShadowMapSend& send);

// Pass 1's one sweep that makes the maps of `sends` (at most DTVR_MAX_RECEIVERS of one
// brick's; BrickRenderer::shadow_maps): over the union of their rectangles.
KernelWork shadow_maps_work(const FrameSetup& frame, const Brick& brick, const std::vector<ShadowMapSend>& sends);
KernelWork render_work(const FrameSetup& frame, const Brick& brick);

// A device's speed: per work-item, per sample on top of it, and per launch, of each
// kernel. A work-item outside the slice's polygon costs its ray's test and leaves; one
// inside samples, classifies and blends. Calibrated from measured kernel times of the
// orbit's views (bench/sim/calibrate.py); a platform file gives them per host as
// properties "dtvr/eye-items-per-s", "dtvr/light-items-per-s", "dtvr/launch-us" and,
// optionally, "dtvr/eye-samples-per-s" and "dtvr/light-samples-per-s" (absent: a sample
// costs nothing beyond its work-item, the model of the GPU platforms, whose speed is an
// assumption per work-item).
struct DeviceModel {
  double eye_items_per_s = 0, light_items_per_s = 0, launch_s = 0;
  double eye_samples_per_s = 0, light_samples_per_s = 0;  // 0: no per-sample cost
  double seconds(const KernelWork& w) const;
};

// The model of the host this rank runs on (its properties); throws dtvr::Error when the
// platform file lacks them.
DeviceModel this_host_device_model();

// Advances this rank's simulated time by `seconds` of device work: SMPI computation on
// the rank's host, so ranks that share a host's cores share them as the device did.
void run_on_device(double seconds);

}  // namespace dtvr
