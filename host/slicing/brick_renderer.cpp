#include "host/slicing/brick_renderer.h"

#include <algorithm>
#include <limits>

#include <glm/gtc/packing.hpp>

#include "host/core/error.h"
#include "host/cl/tuning.h"

namespace dtvr {

// Pre-integration's "no previous sample" in the previous-sample planes (any negative
// value; TF coordinates are in [0, 1], see kernels/sampling.h).
constexpr float kNoPrevious = -1.0f;

static double events_ms(const std::vector<cl::Event>& events) {
  double ms = 0;
  for (const cl::Event& e : events) ms += event_span_ms(e, e);
  return ms;
}

cl::Buffer& BrickRenderer::Scratch::at_least(cl::Context& ctx, size_t n, size_t element_bytes) {
  const size_t bytes = std::max<size_t>(n * element_bytes, 4);
  if (bytes > capacity) {
    capacity = bytes;
    buffer = cl::Buffer(ctx, CL_MEM_READ_WRITE, capacity);
  }
  return buffer;
}

// The eye and light buffers as float or half (kernels/buffer_storage.h).
void BrickRenderer::fill_plane(cl::Buffer& b, float value, size_t n) {
  if (half_buffers_) device_.queue().enqueueFillBuffer(b, cl_ushort(glm::packHalf1x16(value)), 0, n * 2);
  else device_.queue().enqueueFillBuffer(b, value, 0, n * 4);
}

void BrickRenderer::read_plane(cl::Buffer& b, size_t n, float* out) {
  if (n == 0) return;
  if (!half_buffers_) {
    device_.queue().enqueueReadBuffer(b, CL_TRUE, 0, n * 4, out);
    return;
  }
  std::vector<uint16_t> h(n);
  device_.queue().enqueueReadBuffer(b, CL_TRUE, 0, n * 2, h.data());
  for (size_t i = 0; i < n; ++i) out[i] = glm::unpackHalf1x16(h[i]);
}

// Device bytes of a brick's voxel buffer.
static size_t buffer_bytes(const Brick& b, VoxelType type) {
  return size_t(b.buf_dims.x) * b.buf_dims.y * b.buf_dims.z * device_voxel_size(type);
}

BrickRenderer::BrickRenderer(ClDevice& device, const Volume& volume, const Brick& brick,
                             const BrickRendererOptions& options)
    : device_(device), volume_(volume), brick_(brick), options_(options) {
  // Settings the user left at 0 (auto) come from the device's tuning (host/tuning.h);
  // the file is not read when every setting is given.
  const bool all_given = options.vector_width > 0 && options.local_x > 0 && options.local_y > 0;
  const KernelTuning tuned = all_given ? KernelTuning{} : tuning_for(device.info());
  vector_width_ = options.vector_width > 0 ? options.vector_width : tuned.vector_width;
  if (options_.local_x <= 0) options_.local_x = tuned.local_x;
  if (options_.local_y <= 0) options_.local_y = tuned.local_y;
  if (vector_width_ != 1 && vector_width_ != 4 && vector_width_ != 8 && vector_width_ != 16)
    throw Error("vector width must be 1, 4, 8 or 16, got " + std::to_string(vector_width_));
  std::string defines = std::string("-DVOXEL_T=") + device_voxel_type(volume.type) +
                        " -DCOUNT_SAMPLES=" + (options.count_samples ? "1" : "0") +
                        " -DVW=" + std::to_string(vector_width_);
  half_buffers_ = options.half_buffers;
  const std::string storage = half_buffers_ ? " -DBUFFER_HALF=1" : "";
  kernel_file_ = "slice.cl";
  kernel_defines_ = defines + storage;
  build_kernels();
  multiply_kernel_ = device_.kernel("shadow.cl", storage, "multiply_rect");
  voxel_bytes_ = buffer_bytes(brick_, volume.type);
  // The voxels go to the device on first use (upload_voxels), once the frame has fixed
  // the ghost width and the memory cap has made room.
}

// The slice kernels of the mode in force (the device caches each build).
void BrickRenderer::build_kernels() {
  const std::string mode = preintegrated_ ? " -DPREINTEGRATED=1" : "";
  eye_kernel_ = device_.kernel(kernel_file_, kernel_defines_ + mode, "eye_slice");
  light_kernel_ = device_.kernel(kernel_file_, kernel_defines_ + mode, "light_slice");
}

void BrickRenderer::use_preintegration(bool on) {
  if (on == preintegrated_) return;
  preintegrated_ = on;
  build_kernels();
  if (on && !cumulative_uploaded_ && tf_size_ >= 2) upload_cumulative_table();
  update_skipping();
}

static cl::Buffer upload_floats(cl::Context& ctx, const std::vector<float>& v) {
  return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * 4, const_cast<float*>(v.data()));
}

void BrickRenderer::upload_cumulative_table() {
  const TransferTable c = make_cumulative_table(table_);
  cum_sigma_ = upload_floats(device_.context(), c.sigma);
  cum_r_ = upload_floats(device_.context(), c.r);
  cum_g_ = upload_floats(device_.context(), c.g);
  cum_b_ = upload_floats(device_.context(), c.b);
  cumulative_uploaded_ = true;
}

void BrickRenderer::release_voxels() {
  voxels_ = cl::Buffer();
  resident_ = false;
}

void BrickRenderer::upload_voxels() {
  if (resident_) return;
  std::vector<uint8_t> voxels = brick_voxels(volume_, brick_);
  try {
    voxels_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, voxels.size(),
                         voxels.data());
  } catch (const cl::Error& e) {
    throw Error("cannot upload brick " + std::to_string(brick_.id) + " (" +
                std::to_string(voxels.size()) + " bytes) to " + device_.info().name + ": " +
                cl_error_text(e));
  }
  resident_ = true;
}

void BrickRenderer::set_transfer_table(const TransferTable& t) {
  tf_sigma_ = upload_floats(device_.context(), t.sigma);
  tf_r_ = upload_floats(device_.context(), t.r);
  tf_g_ = upload_floats(device_.context(), t.g);
  tf_b_ = upload_floats(device_.context(), t.b);
  tf_size_ = int(t.sigma.size());
  table_ = t;
  cumulative_uploaded_ = false;
  if (preintegrated_) upload_cumulative_table();
}

Box BrickRenderer::visible_part() const { return intersect_boxes(brick_.box, visible_); }

Rect BrickRenderer::framelet_rect(const FrameSetup& f) const {
  const Box part = visible_part();
  if (box_empty(part)) return Rect{};
  return screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height,
                     box_corners(part));
}

Box BrickRenderer::light_box(const Brick& brick, const FrameSetup& f) {
  if (brick.box == f.volume_box) return brick.box;
  return grow_box(brick.box, f.light_margin, f.volume_box);
}

Rect BrickRenderer::light_buffer_rect(const Brick& brick, const FrameSetup& f) {
  return light_rect(f.light, box_corners(light_box(brick, f)));
}

void BrickRenderer::set_transfer_function(const TransferFunction& tf, int table_size) {
  set_transfer_table(make_transfer_table(tf, table_size));
  tf_ = tf;
  has_tf_ = true;
  update_skipping();
}

void BrickRenderer::update_skipping() {
  skipping_ = has_tf_ && options_.skip_empty;
  if (!skipping_) {  // every sample of the brick is swept
    visible_ = Box{glm::dvec3(-1e300), glm::dvec3(1e300)};
    visible_cells_.clear();
    return;
  }
  if (cells_.x == 0) compute_cells();
  update_visible_region();
}

void BrickRenderer::compute_cells() {
  const glm::ivec3 n = brick_.buf_dims;
  cells_ = (n + kCell - 1) / kCell;
  const size_t count = size_t(cells_.x) * cells_.y * cells_.z;
  cell_min_.assign(count, std::numeric_limits<float>::infinity());
  cell_max_.assign(count, -std::numeric_limits<float>::infinity());
  for (int cz = 0; cz < cells_.z; ++cz)
    for (int cy = 0; cy < cells_.y; ++cy)
      for (int cx = 0; cx < cells_.x; ++cx) {
        const glm::ivec3 c(cx, cy, cz);
        const glm::ivec3 lo = glm::max(c * kCell - 1, glm::ivec3(0));
        const glm::ivec3 hi = glm::min(c * kCell + kCell, n - 1);  // inclusive, with the border
        float mn = std::numeric_limits<float>::infinity(), mx = -mn;
        for (int k = lo.z; k <= hi.z; ++k)
          for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i) {
              const float v = float(volume_.value(brick_.buf_origin.x + i, brick_.buf_origin.y + j,
                                                  brick_.buf_origin.z + k));
              mn = std::min(mn, v);
              mx = std::max(mx, v);
            }
        const size_t id = (size_t(cz) * cells_.y + cy) * cells_.x + cx;
        cell_min_[id] = mn;
        cell_max_[id] = mx;
      }
}

void BrickRenderer::update_visible_region() {
  // In voxel-centre coordinates u, a sample reads voxels floor(u) and floor(u) + 1, so
  // the cell of buffer voxels [8c, 8c + 8) covers u in [8c - 1, 8c + 7) (the first and
  // last cells reach out to everything clamped onto them).
  // Back to world coordinates: p = (u + 0.5) * s - n * s / 2 (SPEC §1).
  auto to_world = [&](int a, double u) {
    const double s = volume_.spacing[a], half = volume_.dims[a] * s / 2;
    return u <= -1e299 ? -1e300 : u >= 1e299 ? 1e300 : (u + 0.5) * s - half;
  };
  visible_cells_.clear();
  visible_ = Box{glm::dvec3(1e300), glm::dvec3(-1e300)};
  for (int cz = 0; cz < cells_.z; ++cz)
    for (int cy = 0; cy < cells_.y; ++cy)
      for (int cx = 0; cx < cells_.x; ++cx) {
        const size_t id = (size_t(cz) * cells_.y + cy) * cells_.x + cx;
        const bool nan = !(cell_min_[id] <= cell_max_[id]);
        if (!nan && tf_.max_table_opacity(volume_.to_tf_coordinate(cell_min_[id]),
                                          volume_.to_tf_coordinate(cell_max_[id]), tf_size_) <= 0.0)
          continue;
        const glm::ivec3 c(cx, cy, cz);
        Box cell;
        for (int a = 0; a < 3; ++a) {
          const double lo = c[a] == 0 ? -1e300 : brick_.buf_origin[a] + c[a] * kCell - 1.0;
          const double hi = c[a] == cells_[a] - 1 ? 1e300 : brick_.buf_origin[a] + c[a] * kCell + kCell - 1.0;
          cell.lo[a] = to_world(a, lo) - skip_margin_;
          cell.hi[a] = to_world(a, hi) + skip_margin_;
          visible_.lo[a] = std::min(visible_.lo[a], cell.lo[a]);
          visible_.hi[a] = std::max(visible_.hi[a], cell.hi[a]);
        }
        visible_cells_.push_back(cell);
      }
}

// The longest segment between neighbouring planes along the light ray and along the eye
// rays through the image's corners, edge midpoints and centre (perspective rays vary; a
// ray beyond these that reaches past the ghost layer falls back to a point sample).
static double segment_reach(const FrameSetup& f) {
  const FrameParams& P = f.params;
  const glm::dvec3 n(P.slice_normal[0], P.slice_normal[1], P.slice_normal[2]);
  const glm::dvec3 fwd(P.fwd[0], P.fwd[1], P.fwd[2]), right(P.right[0], P.right[1], P.right[2]),
      up(P.up[0], P.up[1], P.up[2]);
  double reach = std::abs(double(P.light_step));
  for (double px : {-1.0, 0.0, 1.0})
    for (double py : {-1.0, 0.0, 1.0}) {
      const glm::dvec3 d = P.perspective ? glm::normalize(fwd + px * P.tan_x * right + py * P.tan_y * up) : fwd;
      reach = std::max(reach, P.slice_spacing / std::max(std::abs(glm::dot(d, n)), 1e-3));
    }
  return reach;
}

// The longest segment of any ray of the frame, for skipping, which must be exact: along
// the light, and along the eye rays, whose angle to the slice normal peaks at an image
// corner when every ray crosses the planes the same way (p . n is linear over the image
// plane, so the corners' signs decide; the rays within an angle of n form a convex cone).
// Else, or near parallel: the volume's diagonal, as long as any segment that is not
// point-classified can be (both its ends lie in the volume, kernels/sampling.h).
static double longest_segment(const FrameSetup& f) {
  const FrameParams& P = f.params;
  const glm::dvec3 n(P.slice_normal[0], P.slice_normal[1], P.slice_normal[2]);
  const glm::dvec3 fwd(P.fwd[0], P.fwd[1], P.fwd[2]), right(P.right[0], P.right[1], P.right[2]),
      up(P.up[0], P.up[1], P.up[2]);
  double longest = std::abs(double(P.light_step)), first = 0;
  for (double px : {-1.0, 1.0})
    for (double py : {-1.0, 1.0}) {
      const glm::dvec3 d = glm::normalize(P.perspective ? fwd + px * P.tan_x * right + py * P.tan_y * up : fwd);
      const double c = glm::dot(d, n);
      if (first == 0) first = c;
      if (std::abs(c) < 1e-3 || c * first <= 0) return std::max(longest, glm::length(f.volume_box.hi - f.volume_box.lo));
      longest = std::max(longest, P.slice_spacing / std::abs(c));
    }
  return longest;
}

void BrickRenderer::use_frame_modes(const FrameSetup& f) {
  use_preintegration(f.scene->quality.preintegrated);
  // Pre-integration: a sample classifies the segment back to the previous plane. The
  // scalar runs continuously along the ray and takes every value between the segment's
  // ends, so a segment with any opacity passes through a visible cell, though both its
  // ends may lie in hidden ones (a TF spike between their values). Growing the visible
  // cells by the frame's longest segment (the factor covers float rounding) puts both
  // ends of every such segment inside the swept region, on planes whose launches cover
  // the pixel (texel): its previous sample is the one the previous plane stored, as
  // without skipping. A pixel the launches leave out for some planes keeps an older
  // previous sample (or takes a first one from the volume), which is harmless: every
  // segment from there to the next launch that covers it misses the visible cells (else
  // both its ends would be covered), so the ray ran through hidden cells only, all values
  // between that old sample and the new one are ones the TF hides, and that segment's
  // opacity is exactly 0 either way (the running integrals do not change over a hidden
  // range). Exact, with no work per sample (tests/preintegration_test.cpp).
  const double margin = preintegrated_ && skipping_ ? longest_segment(f) * (1 + 1e-4) + 1e-9 : 0.0;
  if (margin == skip_margin_) return;
  skip_margin_ = margin;
  if (skipping_) update_visible_region();
}

void BrickRenderer::prepare(const FrameSetup& f) {
  use_frame_modes(f);
  if (brick_.box == f.volume_box) return;
  // Pre-integration: a ray's first sample in the brick takes its previous plane's
  // sample from the ghost voxels (kernels/sampling.h previous_sample), one segment out.
  const double reach = preintegrated_ ? segment_reach(f) : 0.0;
  ensure_ghost(ghost_for_margin(volume_, f.light_margin + reach));
}

void BrickRenderer::ensure_ghost(int ghost) {
  if (ghost <= ghost_) return;
  brick_ = with_ghost(brick_, volume_, ghost);
  ghost_ = ghost;
  voxel_bytes_ = buffer_bytes(brick_, volume_.type);
  release_voxels();  // the pass that asked for the wider ghost uploads the new buffer
  cells_ = glm::ivec3(0);  // the cells tile the buffer, which just grew
  update_skipping();
}

FrameParams BrickRenderer::brick_params(const FrameSetup& f, const Rect& fr, const Rect& lr) const {
  if (tf_size_ < 2) throw Error("internal: transfer table not set");
  return brick_frame_params(f, brick_, fr, lr, tf_size_);
}

// Launch range for `r` inside a buffer whose origin is (ox, oy), rounded up to the
// work-group size (extra work-items outside their rectangle compute correct results or
// return at the bounds check).
static void launch(cl::CommandQueue& q, cl::Kernel& k, const Rect& r, int ox, int oy, int lx,
                   int ly, std::vector<cl::Event>& events) {
  const size_t gw = (size_t(r.w) + lx - 1) / lx * lx, gh = (size_t(r.h) + ly - 1) / ly * ly;
  events.emplace_back();
  q.enqueueNDRangeKernel(k, cl::NDRange(r.x0 - ox, r.y0 - oy), cl::NDRange(gw, gh),
                         cl::NDRange(lx, ly), nullptr, &events.back());
}

// The launch rectangle of `r` (inside a buffer starting at x = ox) for work-items that
// each take `vw` consecutive pixels: x in groups of vw from the buffer's start.
static Rect lanes(const Rect& r, int ox, int vw) {
  const int first = (r.x0 - ox) / vw, end = (r.x0 - ox + r.w + vw - 1) / vw;
  return Rect{first, r.y0, end - first, r.h};
}

void BrickRenderer::sweep(const FrameSetup& f, const FrameParams& P, bool eye_pass,
                          const Box& light_region, PassStats& stats) {
  cl::CommandQueue& q = device_.queue();
  const Rect frame{P.frame_x0, P.frame_y0, P.frame_w, P.frame_h};
  const Rect lrect{P.lrect_x0, P.lrect_y0, P.lrect_w, P.lrect_h};
  eye_kernel_.setArg(0, sizeof(FrameParams), &P);
  light_kernel_.setArg(0, sizeof(FrameParams), &P);
  const int vw = vector_width_;
  // A work-item of vw lanes covers vw pixels: keep the work-group's pixel width.
  const int lx = std::max(1, options_.local_x / vw), ly = options_.local_y;
  // Empty-space skipping: only where the TF can make a sample visible.
  const Box eye_region = intersect_boxes(brick_.box, visible_);
  const Box light_part = intersect_boxes(light_region, visible_);
  if (box_empty(light_part) || (eye_pass && box_empty(eye_region))) return;
  int k0, k1, e0, e1;
  slice_range(f.slices, light_part, k0, k1);
  slice_range(f.slices, eye_region, e0, e1);
  if (eye_pass) {  // the light buffer is not read after the last eye slice
    k0 = std::min(k0, e0);
    k1 = e1;
  }
  // Per slice, the union of the rectangles of the visible cells the plane meets: what
  // the launch must cover, tighter than the visible region's polygon where the content
  // is sparse (the polygon bounds it too, below).
  std::vector<Rect> cell_eye, cell_light;
  if (skipping_ && k1 >= k0) {
    cell_eye.assign(size_t(k1 - k0 + 1), Rect{});
    cell_light = cell_eye;
    for (const Box& cell : visible_cells_) {
      int a, b;
      const Box e = intersect_boxes(cell, eye_region);
      if (eye_pass && !box_empty(e)) {
        slice_range(f.slices, e, a, b);
        a = std::max(a, k0), b = std::min(b, k1);
        if (a <= b) {
          const Rect r = screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height,
                                     box_corners(e));
          for (int k = a; k <= b; ++k) cell_eye[k - k0] = unite(cell_eye[k - k0], r);
        }
      }
      const Box l = intersect_boxes(cell, light_part);
      if (box_empty(l)) continue;
      slice_range(f.slices, l, a, b);
      a = std::max(a, k0), b = std::min(b, k1);
      if (a > b) continue;
      const Rect r = light_rect(f.light, box_corners(l));
      for (int k = a; k <= b; ++k) cell_light[k - k0] = unite(cell_light[k - k0], r);
    }
  }
  std::vector<cl::Event> eye_events, light_events;
  for (int k = k0; k <= k1; ++k) {
    const float position = float(f.slices.position(k));
    ++stats.slices;
    if (eye_pass && k >= e0) {
      const std::vector<glm::dvec3> polygon = slice_polygon(f.slices.normal, f.slices.position(k), eye_region);
      Rect r = polygon.empty() ? Rect{}
                               : intersect(screen_rect(f.scene->camera, f.camera, f.scene->image.width,
                                                       f.scene->image.height, polygon), frame);
      if (!cell_eye.empty()) r = intersect(r, cell_eye[k - k0]);
      if (!r.empty()) {
        eye_kernel_.setArg(1, position);
        launch(q, eye_kernel_, lanes(r, frame.x0, vw), 0, frame.y0, lx, ly, eye_events);
        stats.eye_work_items += uint64_t(r.w) * r.h;
      }
    }
    if (eye_pass && k == k1) break;
    const std::vector<glm::dvec3> polygon = slice_polygon(f.slices.normal, f.slices.position(k), light_part);
    if (polygon.empty()) continue;
    Rect lr = intersect(light_rect(f.light, polygon), lrect);
    if (!cell_light.empty()) lr = intersect(lr, cell_light[k - k0]);
    if (!lr.empty()) {
      light_kernel_.setArg(1, position);
      launch(q, light_kernel_, lanes(lr, lrect.x0, vw), 0, lrect.y0, lx, ly, light_events);
      stats.light_work_items += uint64_t(lr.w) * lr.h;
    }
  }
  q.finish();
  stats.eye_ms += events_ms(eye_events);
  stats.light_ms += events_ms(light_events);
}

// Sums an int plane on the host (stats only).
static uint64_t sum_counts(cl::CommandQueue& q, cl::Buffer& b, size_t n) {
  std::vector<int32_t> c(n);
  if (n) q.enqueueReadBuffer(b, CL_TRUE, 0, n * 4, c.data());
  uint64_t s = 0;
  for (int32_t v : c) s += uint64_t(v);
  return s;
}

void BrickRenderer::set_light_args(cl::Buffer& light, cl::Buffer& counts, cl::Buffer& light_prev) {
  light_kernel_.setArg(2, voxels_);
  light_kernel_.setArg(3, tf_sigma_);
  light_kernel_.setArg(4, light);
  light_kernel_.setArg(5, counts);
  if (preintegrated_) {
    light_kernel_.setArg(6, light_prev);
    light_kernel_.setArg(7, cum_sigma_);
  }
}

Plane BrickRenderer::shadow_map(const FrameSetup& f, PassStats& stats, const Box* exclude,
                                const Rect* region) {
  use_frame_modes(f);
  Plane map;
  // Only the texels the brick's visible part can attenuate: the rest stay 1.
  const Box part = visible_part();
  map.rect = box_empty(part) ? Rect{} : light_rect(f.light, box_corners(part));
  if (region) map.rect = intersect(map.rect, *region);
  const size_t n = size_t(map.rect.w) * map.rect.h;
  map.values.assign(n, 1.0f);
  if (n == 0) return map;
  upload_voxels();
  cl::CommandQueue& q = device_.queue();
  try {
    cl::Context& ctx = device_.context();
    cl::Buffer& light = light_.at_least(ctx, n, plane_bytes());
    cl::Buffer& counts = light_counts_.at_least(ctx, n);
    cl::Buffer& light_prev = light_prev_.at_least(ctx, preintegrated_ ? n : 1, plane_bytes());
    fill_plane(light, 1.0f, n);
    if (preintegrated_) fill_plane(light_prev, kNoPrevious, n);
    if (options_.count_samples) q.enqueueFillBuffer(counts, cl_int(0), 0, n * 4);
    FrameParams P = brick_params(f, Rect{}, map.rect);
    if (exclude) {
      P.has_exclusion = 1;
      for (int a = 0; a < 3; ++a) {
        P.excl_lo[a] = float(exclude->lo[a]);
        P.excl_hi[a] = float(exclude->hi[a]);
      }
    }
    set_light_args(light, counts, light_prev);
    sweep(f, P, false, brick_.box, stats);
    read_plane(light, n, map.values.data());
    if (options_.count_samples) stats.light_samples += sum_counts(q, counts, n);
  } catch (const cl::Error& e) {
    throw Error("shadow pass of brick " + std::to_string(brick_.id) + " failed on " +
                device_.info().name + ": " + cl_error_text(e));
  }
  return map;
}

Framelet BrickRenderer::render(const FrameSetup& f, const std::vector<Plane>& incoming,
                               PassStats& stats) {
  use_frame_modes(f);
  Framelet out;
  out.rect = framelet_rect(f);
  const Rect lrect = light_buffer_rect(brick_, f);
  const size_t n = size_t(out.rect.w) * out.rect.h, nl = size_t(lrect.w) * lrect.h;
  out.r.assign(n, 0.0f);
  out.g = out.b = out.a = out.r;
  if (n == 0 || nl == 0) return out;
  prepare(f);
  upload_voxels();
  cl::CommandQueue& q = device_.queue();
  try {
    cl::Context& ctx = device_.context();
    const size_t pb = plane_bytes();
    cl::Buffer& light = light_.at_least(ctx, nl, pb);
    cl::Buffer& light_counts = light_counts_.at_least(ctx, nl);
    cl::Buffer& eye_counts = eye_counts_.at_least(ctx, n);
    cl::Buffer* eye[4] = {&eye_r_.at_least(ctx, n, pb), &eye_g_.at_least(ctx, n, pb),
                          &eye_b_.at_least(ctx, n, pb), &eye_a_.at_least(ctx, n, pb)};
    cl::Buffer& light_prev = light_prev_.at_least(ctx, preintegrated_ ? nl : 1, pb);
    cl::Buffer& eye_prev = eye_prev_.at_least(ctx, preintegrated_ ? n : 1, pb);
    fill_plane(light, 1.0f, nl);
    for (cl::Buffer* b : eye) fill_plane(*b, 0.0f, n);
    if (preintegrated_) {
      fill_plane(light_prev, kNoPrevious, nl);
      fill_plane(eye_prev, kNoPrevious, n);
    }
    if (options_.count_samples) {
      q.enqueueFillBuffer(light_counts, cl_int(0), 0, nl * 4);
      q.enqueueFillBuffer(eye_counts, cl_int(0), 0, n * 4);
    }

    // Pass 2's start: the product of the received transparency maps (paper §4).
    std::vector<cl::Buffer> staging;
    for (const Plane& m : incoming) {
      const Rect r = intersect(m.rect, lrect);
      if (r.empty()) continue;
      std::vector<float> sub(size_t(r.w) * r.h);
      for (int j = 0; j < r.h; ++j)
        std::copy_n(&m.values[size_t(r.y0 - m.rect.y0 + j) * m.rect.w + (r.x0 - m.rect.x0)], r.w,
                    &sub[size_t(j) * r.w]);
      staging.emplace_back(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sub.size() * 4, sub.data());
      multiply_kernel_.setArg(0, light);
      multiply_kernel_.setArg(1, lrect.w);
      multiply_kernel_.setArg(2, staging.back());
      multiply_kernel_.setArg(3, r.x0 - lrect.x0);
      multiply_kernel_.setArg(4, r.y0 - lrect.y0);
      multiply_kernel_.setArg(5, r.w);
      multiply_kernel_.setArg(6, r.h);
      std::vector<cl::Event> ev;
      // One-row groups stream whole rows: 3-4x the slice kernels' 16x8 (dtvr-micro).
      launch(q, multiply_kernel_, Rect{0, 0, r.w, r.h}, 0, 0, 128, 1, ev);
      ev.back().wait();
      stats.other_ms += events_ms(ev);
    }

    FrameParams P = brick_params(f, out.rect, lrect);
    const Box region = light_box(brick_, f);
    P.light_grown = !(region == brick_.box);
    for (int a = 0; a < 3; ++a) {
      P.light_lo[a] = float(region.lo[a]);
      P.light_hi[a] = float(region.hi[a]);
    }
    eye_kernel_.setArg(2, voxels_);
    eye_kernel_.setArg(3, tf_sigma_);
    eye_kernel_.setArg(4, tf_r_);
    eye_kernel_.setArg(5, tf_g_);
    eye_kernel_.setArg(6, tf_b_);
    eye_kernel_.setArg(7, light);
    for (int c = 0; c < 4; ++c) eye_kernel_.setArg(8 + c, *eye[c]);
    eye_kernel_.setArg(12, eye_counts);
    if (preintegrated_) {
      eye_kernel_.setArg(13, eye_prev);
      eye_kernel_.setArg(14, cum_sigma_);
      eye_kernel_.setArg(15, cum_r_);
      eye_kernel_.setArg(16, cum_g_);
      eye_kernel_.setArg(17, cum_b_);
    }
    set_light_args(light, light_counts, light_prev);
    sweep(f, P, true, region, stats);
    read_plane(*eye[0], n, out.r.data());
    read_plane(*eye[1], n, out.g.data());
    read_plane(*eye[2], n, out.b.data());
    read_plane(*eye[3], n, out.a.data());
    if (options_.count_samples) {
      stats.eye_samples += sum_counts(q, eye_counts, n);
      stats.light_samples += sum_counts(q, light_counts, nl);
    }
  } catch (const cl::Error& e) {
    throw Error("render pass of brick " + std::to_string(brick_.id) + " failed on " +
                device_.info().name + ": " + cl_error_text(e));
  }
  return out;
}

}  // namespace dtvr
