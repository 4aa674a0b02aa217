// One brick on one OpenCL device: its voxels, transfer-function tables, eye buffer
// (framelet) and light buffer live in device memory, and the per-slice kernels of
// kernels/slice.cl run there with no host work per sample and no host round trip
// between slices (all launches queued, one wait per pass).
//
// The two passes of the paper's §4 for one brick:
//   shadow_map(): pass 1, the brick's own transparency map, swept from full transmittance;
//   render():     pass 2, the framelet, starting from the product of the received maps.
//
// With the scene's quality.preintegrated the passes run the kernels built with
// -DPREINTEGRATED=1 (pre-integrated classification of the segment between neighbouring
// planes; kernels/sampling.h): each buffer gets one more plane, the previous sample's TF
// coordinate per pixel (texel), reset to "none" at the start of every pass, so a ray's
// first sample in a brick is classified as a point (docs/preintegration.md).
// Cell-wise empty-space skipping stays exact: the visible cells grow by the frame's
// longest segment (a segment may cross a visible cell with both ends in hidden ones), so
// every segment with any opacity has both ends swept; the older previous sample a pixel
// (texel) keeps where launches left it out only ends segments of opacity 0 (see
// preintegration_margin in host/slicing/segment_length.h).
//
// Its parts, each in its own file: SliceKernels (the kernels, bound by argument name),
// BrickBuffers (the device memory), SkipGrid (empty-space skipping's 8^3 cells) and
// plan_sweep (the rectangles each slice's launches cover); this class runs the passes.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/cl/cl_runtime.h"
#include "host/core/error.h"
#include "host/core/transfer_function.h"
#include "host/slicing/brick.h"
#include "host/slicing/brick_buffers.h"
#include "host/slicing/frame_setup.h"
#include "host/slicing/pass_results.h"
#include "host/slicing/skip_grid.h"
#include "host/slicing/slice_kernels.h"
#include "host/slicing/spread_steps.h"

namespace dtvr {

struct BrickRendererOptions {
  bool count_samples = false;
  // Work-group size of the slice kernels. Fixed rather than left to the runtime: PoCL
  // compiles the kernel anew for every local size it picks (60-250 ms each), and
  // per-slice launches of varying extent would make it pick many. In pixels; 0 = auto:
  // the device's tuning (host/cl/tuning.h; without an entry 16 x 8).
  int local_x = 0, local_y = 0;
  // Pixels (texels) per work-item, the VW kernels/slice.cl is built with: 4, 8 or 16
  // lanes of explicit vectors (what PoCL needs to use SIMD), 1 a scalar work-item (what
  // GPUs want); 0 = auto: the device's tuning, without an entry 16 on CPU devices, else 1.
  int vector_width = 0;
  // Empty-space skipping by 8^3 cells (exact: it leaves out only samples of opacity 0;
  // with pre-integrated classification, only segments of opacity 0, see above).
  bool skip_empty = true;
  // Eye and light buffers stored as IEEE half instead of float (kernels/buffer_storage.h):
  // half the buffer memory and traffic, at the error docs/accuracy.md measures.
  bool half_buffers = false;
  // Pass 1 (shadows only) sweeps only the part of the brick from which light rays can
  // still reach its receivers' boxes (upstream_bounds): the samples a map takes all lie
  // there, so the maps are the same value for value, and a map against the light's travel
  // (a neighbour's grown box reaching back into this brick) sweeps a thin slab instead of
  // the brick. Off only to compare (tests/distribution_test.cpp).
  bool clip_pass1 = true;
};

class BrickRenderer {
 public:
  BrickRenderer(ClDevice& device, const Volume& volume, const Brick& brick,
                const BrickRendererOptions& options);
  void set_transfer_table(const TransferTable& table);
  // The table of `tf` and, for empty-space skipping, the region of the buffer where `tf`
  // can give a sample any opacity: the union of the 8^3 cells whose value range (with a
  // one-voxel border, all that a trilinear sample inside the cell reads) it does not hide.
  // Sweeps then cover only that region: outside it every sample has opacity 0, so the
  // image and the light are exactly the same.
  void set_transfer_function(const TransferFunction& tf, int table_size);
  const Box& visible_region() const;
  // The part of the brick's box where the TF can show anything (the whole box without
  // skipping): framelets and shadow maps cover only its footprint, so their size and
  // the bytes sent follow the content.
  Box visible_part() const;

  // Device memory of the brick's voxels: uploaded by the first pass that needs them;
  // release() frees it and the next pass uploads it again, so a device can stream more
  // bricks than fit.
  size_t voxel_bytes() const;
  bool resident() const { return buffers_.resident(); }
  int uploads() const { return buffers_.uploads(); }
  void release_voxels();
  void upload_voxels();
  // Fits the buffer to what `frame` needs (the ghost layer its pass-2 light sweep
  // reads), so that voxel_bytes() is what the passes will upload; reads nothing.
  void fit(const FrameSetup& frame);
  // fit(), then the skip grid (reading the buffer's voxels). render() does it too.
  void prepare(const FrameSetup& frame);
  // The value range of `brick` (this brick with a narrower ghost layer: the frame plan's),
  // from the buffer's voxels.
  void measure_value_range(Brick& brick);
  // The set-up reads the buffer's voxels once for both the skip grid and the value range
  // (issue #13), and drops them here: the upload reads again, straight into the mapped
  // device buffer, so that a brick is never held twice in host memory.
  void drop_held_voxels() { held_.reset(); }

  const Brick& brick() const { return brick_; }
  // The region this brick's pass-2 light sweep covers: its box grown by the frame's
  // light margin when it has neighbours (clipped to the volume), else its box.
  static Box light_box(const Brick& brick, const FrameSetup& frame);
  // The rectangles this brick's buffers cover for a frame (the framelet: the visible
  // part's footprint; the light buffer: the light box's footprint).
  Rect framelet_rect(const FrameSetup& frame) const;
  static Rect light_buffer_rect(const Brick& brick, const FrameSetup& frame);

  // Pass 1: the transmittance through this brick alone over its own footprint, or over
  // `region` of it; with `exclude`, leaving out the samples inside that closed box (what
  // the receiver of this map sweeps itself).
  Plane shadow_map(const FrameSetup& frame, PassStats& stats, const Box* exclude = nullptr,
                   const Rect* region = nullptr);
  // Pass 1 for several receivers in one sweep: per request, the map shadow_map(frame,
  // stats, &exclude, &region) gives, value for value, from one sweep over the union of
  // the regions. At most kMaxMapsPerSweep requests; with translucency one.
  struct MapRequest {
    Rect region;
    Box exclude;
  };
  static constexpr int kMaxMapsPerSweep = DTVR_MAX_RECEIVERS;
  std::vector<Plane> shadow_maps(const FrameSetup& frame, PassStats& stats, const std::vector<MapRequest>& requests);
  // Pass 2: multiplies `incoming` maps (each over a sub-rectangle of the light grid) into
  // a light buffer of ones, then renders the framelet.
  Framelet render(const FrameSetup& frame, const std::vector<Plane>& incoming, PassStats& stats);

 private:
  FrameParams brick_params(const FrameSetup& frame, const Rect& frame_rect, const Rect& lrect) const;
  // Where pass 1's sweep for receivers with these boxes must take samples (clip_pass1).
  Box pass1_region(const FrameSetup& frame, const std::vector<Box>& excludes) const;
  // The kernels, tables and skipping margin for the frame's quality.preintegrated and
  // light.scattering (no work when nothing changes).
  void use_frame_modes(const FrameSetup& frame);
  // Widens the buffer (dropping the device copy) to `wanted`'s when that holds more.
  void ensure_buffer(const Brick& wanted);
  // Queues the slices and waits for them: the eye kernel on this brick's box (eye_pass),
  // the light kernel on `light_region`, both only where the TF can show anything.
  void sweep(const FrameSetup& frame, const FrameParams& P, bool eye_pass, const Box& light_region,
             PassStats& stats);
  // Translucency: the spread steps after one slice's light launch over `swept`.
  void spread(const FrameParams& P, const Rect& swept, const std::vector<int>& launches,
              std::vector<cl::Event>& events);
  SpreadSteps frame_spread(const FrameSetup& frame) const;  // none without translucency
  void start_scattered(const std::vector<Plane>& incoming, const Rect& lrect, const LightPlanes& light,
                       const Scattering& s);
  // Pass 2's start: multiplies the received maps into the light buffer over `lrect`.
  void multiply_incoming(const std::vector<Plane>& incoming, const Rect& lrect, cl::Buffer& light,
                         PassStats& stats);
  Error pass_error(const char* pass, const cl::Error& e) const;

  ClDevice& device_;
  const Volume& volume_;
  Brick brick_;
  BrickRendererOptions options_;  // with the device's tuning in place of the autos
  SliceKernels kernels_;
  BrickBuffers buffers_;
  // Empty-space skipping when options_.skip_empty: wanted from set_transfer_function on,
  // built by the first prepare() after it, once the frame's ghost layer is known (its
  // cell ranges read every voxel of the buffer, the longest step of a large brick's
  // first frame: building it before a ghost widens would read them twice).
  void build_skip_grid();
  bool skip_wanted_ = false;
  TransferFunction skip_tf_;
  double skip_margin_ = 0.0;
  std::unique_ptr<SkipGrid> skip_;
  // The buffer's voxels as read for the set-up (skip grid, value range), until dropped.
  std::optional<VoxelBox> held_;
  const VoxelBox& buffer_voxels();
};

}  // namespace dtvr
