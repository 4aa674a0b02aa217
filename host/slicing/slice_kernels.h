// The kernels a brick renderer launches, bound by argument name (host/cl/kernel_args.h):
// eye_slice and light_slice of kernels/slice.cl for its vector width (1: a scalar
// work-item, what GPUs want; 4, 8, 16: explicit vectors for PoCL's SIMD) in the classification
// mode in force, and kernels/shadow.cl's multiply_rect. The names are the kernels' own,
// so a variant with another parameter list binds the same way.
#pragma once
#include <string>

#include "host/cl/cl_runtime.h"
#include "host/cl/kernel_args.h"
#include "host/core/volume.h"
#include "host/slicing/brick_buffers.h"
#include "host/slicing/slice_geometry.h"
#include "kernels/dtvr_shared.h"

namespace dtvr {

class SliceKernels {
 public:
  // Throws dtvr::Error for a vector width other than 1, 4, 8 or 16.
  SliceKernels(ClDevice& device, VoxelType voxels, int vector_width, bool count_samples, bool half_buffers);
  int vector_width() const { return vector_width_; }
  // Pre-integrated classification (kernels built with -DPREINTEGRATED=1); rebuilds the
  // slice kernels when the mode changes (the device caches each build).
  void use_preintegration(bool on);
  bool preintegrated() const { return preintegrated_; }
  // Sub-samples of opaque pre-integrated segments (-DSUB_SAMPLES=n; quality.sub_samples);
  // 1: none, the kernels without them. Rebuilds when the count changes.
  void use_sub_samples(int n);
  // Translucency (SPEC §2b; -DSCATTERING=1, kernels/scattering.h): the scattered planes
  // in both slice kernels, and spread_block. Rebuilds when the mode changes.
  void use_scattering(bool on);
  bool scattering() const { return scattering_; }

  // The frame's parameters, by value, to the slice kernels (and the spread steps).
  void bind_params(const FrameParams& P);
  // The voxels, tables and planes of a pass (the light kernel reads and writes `light`;
  // the eye kernel reads it and writes `eye`; with translucency the spread launches go
  // from `light`'s scattered planes to its spread_to planes and back).
  void bind_light(BrickBuffers& buffers, const LightPlanes& light);
  void bind_eye(BrickBuffers& buffers, const LightPlanes& light, const EyePlanes& eye);
  // multiply_rect's operands: `map` (w x h texels) into `light` (light_w wide) at (x0, y0).
  void bind_multiply(cl::Buffer& light, int light_w, cl::Buffer& map, const Rect& at);
  // The texels `swept` (light-buffer coordinates) this slice's spread steps update, and
  // the ones `written` each launch writes (swept grown by one, its x0 a multiple of the
  // vector width from the light buffer's start: kernels/slice.cl spread_block).
  void set_spread_region(const FrameParams& P, const Rect& swept, const Rect& written);
  // The work-items of a spread_block work-group (one row of them).
  int spread_group() const;

  // PoCL compiles a work-group function per kernel and launch shape, and another for
  // launches whose global offset is zero (its cache's "goffs0" variants). The sweeps
  // launch at their rectangles' offsets, so the first zero offset can come many frames
  // in, and its compile (1-3 s, and +27 MiB of LLVM in the process) stalled that frame:
  // soak_short's one-off step (docs/reliability.md). Before the first sweep of a build,
  // one empty launch of each kernel the pass has bound (the eye kernel: `eye`; the spread
  // steps: with translucency) at offset 0 and one at another offset, in the work-group
  // shape lx x ly the sweeps use, compiles both variants up front. Empty: with no frame
  // or light rectangle every slice kernel returns at its bounds check. Other devices run
  // a few empty launches once. Restores `P` as the kernels' parameters.
  void warm_launch_variants(cl::CommandQueue& queue, const FrameParams& P, bool eye, int lx, int ly);

  KernelArgs& eye() { return eye_; }
  KernelArgs& light() { return light_; }
  KernelArgs& multiply() { return multiply_; }
  // Translucency's two sets of scattered planes (LightPlanes scattered and spread_to): each
  // spread launch (kernels/spread_block.h, several steps) reads the set that holds the
  // light and writes the other, which then holds it; the light and eye kernels read the
  // set that holds it. bind_light starts with `scattered`.
  // spread_launch: the kernel that spreads from the set holding the light. spread_done,
  // once after queueing each such launch: the other set now holds it (the light and eye
  // kernels are bound to it).
  KernelArgs& spread_launch() { return spread_[held_]; }
  void spread_done();
  // At a sweep's end: the light back in `scattered` (a copy of the planes' first
  // `texels` where an odd number of launches left it in spread_to), where the host reads it.
  void end_sweep(cl::CommandQueue& queue, size_t texels);

 private:
  void build();
  void bind_spread_planes(const LightPlanes& light);

  ClDevice& device_;
  std::string file_, defines_;
  int vector_width_;
  bool half_buffers_;
  bool preintegrated_ = false, scattering_ = false;
  int sub_samples_ = 1;
  KernelArgs eye_, light_, multiply_, spread_[2];
  cl::Buffer* sets_[2][3] = {};  // [0]: LightPlanes scattered, [1]: spread_to
  int held_ = 0;                 // the set that holds the scattered light now
  void bind_scattered_set(int set);
  bool eye_warm_ = false, light_warm_ = false;  // since the last build
};

}  // namespace dtvr
