// The second rendering method (`--method lightvolume`): ray casting with a precomputed 3D
// light attenuation volume, on one OpenCL device, with the same optical model as the
// slicer and the reference integrator (SPEC §2). Per frame, kernels/lightvolume.cl (VW
// pixels or texels of a row per work-item: 16 on CPUs, 1 on GPUs) runs
//   1. light_sweep: one pass along the light fills a light-aligned grid of transmittance
//      (the slicer's light grid across, `depth` nodes along the light);
//   2. cast_rays: every pixel marches its eye ray at the scene's slice
//      spacing, lighting every sample by a trilinear lookup of that grid.
// What it costs against half-angle slicing: a 3D light grid (res_u * res_v * depth floats)
// instead of a 2D light buffer, and no slicing geometry or per-slice launches.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "host/cl/cl_runtime.h"
#include "host/slicing/frame_setup.h"
#include "host/core/image.h"
#include "host/core/scene.h"
#include "host/core/volume.h"

namespace dtvr {

struct LightVolumeOptions {
  // The device, as `--device` (cl_runtime.h select_devices); of a list, the first is used.
  std::string devices;
  // Texels along each side of the light volume's cross-section (the depth follows with
  // nodes as far apart as the texels). 0: texels of the smallest voxel spacing, at most
  // quality.light_resolution.
  int resolution = 0;
  int local_x = 16, local_y = 8;  // work-group size in pixels of both kernels (fixed: PoCL compiles per size)
  // Pixels (texels) per work-item of both kernels, the VW of kernels/lightvolume.cl: 4,
  // 8 or 16 (explicit vector lanes) or 1 (scalar); 0: the device's tuning
  // (host/cl/tuning.h: 16 on CPUs, 1 on GPUs), as the slicer's kernels.
  int vector_width = 0;
};

// The light volume's grid for one frame: the light grid across, depth nodes
// w0 + k * dw (k < depth) along the propagation direction.
struct LightVolumeGrid {
  LightGrid light;
  double w0 = 0, dw = 1;
  int depth = 2;
  size_t bytes() const { return size_t(light.res_u) * light.res_v * depth * sizeof(float); }
};
// The grid for `scene` (resolved) and `resolution` (0: auto, see LightVolumeOptions).
// Throws dtvr::Error for a resolution outside [2, 16384].
LightVolumeGrid make_light_volume_grid(const Scene& scene, const Volume& volume, int resolution);

class LightVolumeRenderer {
 public:
  // Opens the device, builds the kernels and uploads the voxels. Throws dtvr::Error.
  LightVolumeRenderer(const Volume& volume, const LightVolumeOptions& options);
  ~LightVolumeRenderer();

  // One frame of `scene` (resolved against the volume). `stats` (may be null) gets the
  // device time of each kernel, samples, the light volume's size and the device memory
  // in use. Throws dtvr::Error, e.g. when the light volume exceeds the device's largest
  // allocation.
  Image render(const Scene& scene, nlohmann::json* stats);

  const DeviceInfo& device() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dtvr
