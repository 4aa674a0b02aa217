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
// first sample in a brick is classified as a point (README, "narrow opacity spike").
// Cell-wise empty-space skipping stays exact: the visible cells grow by the frame's
// longest segment (a segment may cross a visible cell with both ends in hidden ones), so
// every segment with any opacity has both ends swept; the older previous sample a pixel
// (texel) keeps where launches left it out only ends segments of opacity 0 (see
// use_frame_modes in brick_renderer.cpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/slicing/brick.h"
#include "host/cl/cl_runtime.h"
#include "host/slicing/frame_setup.h"
#include "host/slicing/pass_results.h"
#include "host/core/transfer_function.h"

namespace dtvr {

struct BrickRendererOptions {
  bool count_samples = false;
  // Work-group size of the slice kernels. Fixed rather than left to the runtime: PoCL
  // compiles the kernel anew for every local size it picks (60-250 ms each), and
  // per-slice launches of varying extent would make it pick many. In pixels; 0 = auto:
  // the device's tuning (host/tuning.h; without an entry 16 x 8).
  int local_x = 0, local_y = 0;
  // Pixels (texels) per work-item, the VW of kernels/slice.cl: 4, 8 or 16 explicit
  // vector lanes (what PoCL needs to use SIMD), 1 a scalar work-item (what GPUs want);
  // 0 = auto: the device's tuning, without an entry 16 on CPU devices, else 1.
  int vector_width = 0;
  // Empty-space skipping by 8^3 cells (exact: it leaves out only samples of opacity 0;
  // with pre-integrated classification, only segments of opacity 0, see above).
  bool skip_empty = true;
  // Eye and light buffers stored as IEEE half instead of float (kernels/buffer_storage.h):
  // half the buffer memory and traffic, at the error bench/README.md measures.
  bool half_buffers = false;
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
  const Box& visible_region() const { return visible_; }
  // The part of the brick's box where the TF can show anything (the whole box without
  // skipping): framelets and shadow maps cover only its footprint, so their size and
  // the bytes sent follow the content.
  Box visible_part() const;

  // Device memory of the brick's voxels: uploaded by the first pass that needs them;
  // release() frees it and the next pass uploads it again, so a device can stream more
  // bricks than fit.
  size_t voxel_bytes() const { return voxel_bytes_; }
  bool resident() const { return resident_; }
  void release_voxels();
  void upload_voxels();
  // Fits the buffer to what `frame` needs (the ghost layer its pass-2 light sweep
  // reads), so that voxel_bytes() is what the passes will upload. render() does it too.
  void prepare(const FrameSetup& frame);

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
  // Pass 2: multiplies `incoming` maps (each over a sub-rectangle of the light grid) into
  // a light buffer of ones, then renders the framelet.
  Framelet render(const FrameSetup& frame, const std::vector<Plane>& incoming, PassStats& stats);

 private:
  FrameParams brick_params(const FrameSetup& frame, const Rect& frame_rect, const Rect& lrect) const;
  void set_light_args(cl::Buffer& light, cl::Buffer& counts, cl::Buffer& light_prev);
  // Switches the kernels, the running-integral tables and the skipping to the frame's
  // quality.preintegrated (no work when it does not change).
  void use_preintegration(bool on);
  // use_preintegration for the frame's setting, and the skipping margin it needs.
  void use_frame_modes(const FrameSetup& frame);
  void build_kernels();
  void upload_cumulative_table();
  // Queues the slices: the eye kernel on this brick's box (eye_pass), the light kernel
  // on `light_region`.
  void sweep(const FrameSetup& frame, const FrameParams& P, bool eye_pass, const Box& light_region,
             PassStats& stats);
  // Widens the ghost layer (dropping the device copy) when `ghost` exceeds the current one.
  void ensure_ghost(int ghost);

  ClDevice& device_;
  const Volume& volume_;
  Brick brick_;
  size_t voxel_bytes_ = 0;
  int ghost_ = 1;
  // Empty-space skipping (set_transfer_function).
  void compute_cells();
  void update_visible_region();
  void update_skipping();  // skipping_ and the visible region for the current mode
  static constexpr int kCell = 8;
  glm::ivec3 cells_{0};
  std::vector<float> cell_min_, cell_max_;
  TransferFunction tf_;
  bool has_tf_ = false;    // set_transfer_function was called
  bool skipping_ = false;  // cell-wise skipping in force (has_tf_, skip_empty)
  // World distance the visible cells grow by: the frame's longest segment with
  // pre-integration (use_frame_modes), else 0.
  double skip_margin_ = 0;
  Box visible_{glm::dvec3(-1e300), glm::dvec3(1e300)};
  std::vector<Box> visible_cells_;  // world boxes of the cells the TF does not hide
  bool resident_ = false;
  BrickRendererOptions options_;
  cl::Kernel eye_kernel_, light_kernel_, multiply_kernel_;
  cl::Buffer voxels_;
  cl::Buffer tf_sigma_, tf_r_, tf_g_, tf_b_;
  int tf_size_ = 0;
  // Pre-integrated classification: the mode in force, the host copy of the table its
  // running integrals come from, and their device copies (sigma, then sigma-weighted r, g, b).
  bool preintegrated_ = false;
  TransferTable table_;
  cl::Buffer cum_sigma_, cum_r_, cum_g_, cum_b_;
  bool cumulative_uploaded_ = false;
  std::string kernel_file_, kernel_defines_;
  // A device buffer that grows on demand (contents not kept); capacity in bytes.
  struct Scratch {
    cl::Buffer buffer;
    size_t capacity = 0;
    cl::Buffer& at_least(cl::Context& ctx, size_t n, size_t element_bytes = 4);
  };
  bool half_buffers_ = false;
  size_t plane_bytes() const { return half_buffers_ ? 2 : 4; }  // per eye/light value
  void fill_plane(cl::Buffer& b, float value, size_t n);
  void read_plane(cl::Buffer& b, size_t n, float* out);
  Scratch light_, eye_r_, eye_g_, eye_b_, eye_a_, eye_counts_, light_counts_;
  Scratch eye_prev_, light_prev_;  // pre-integration: previous sample's TF coordinate
  int vector_width_ = 1;
};

}  // namespace dtvr
