#include "host/slicing/brick_renderer.h"

#include <algorithm>
#include <limits>

#include "host/cl/tuning.h"
#include "host/slicing/segment_length.h"
#include "host/slicing/sweep_plan.h"

namespace dtvr {

// The visible region without skipping: every sample of the brick is swept.
static const Box kEverywhere{glm::dvec3(-1e300), glm::dvec3(1e300)};

static double events_ms(const std::vector<cl::Event>& events) {
  double ms = 0;
  for (const cl::Event& e : events) ms += event_span_ms(e, e);
  return ms;
}

// Settings the user left at 0 (auto) come from the device's tuning (host/cl/tuning.h); the
// file is not read when every setting is given.
static BrickRendererOptions with_tuning(BrickRendererOptions o, const DeviceInfo& device) {
  if (o.vector_width > 0 && o.local_x > 0 && o.local_y > 0) return o;
  const KernelTuning tuned = tuning_for(device);
  if (o.vector_width <= 0) o.vector_width = tuned.vector_width;
  if (o.local_x <= 0) o.local_x = tuned.local_x;
  if (o.local_y <= 0) o.local_y = tuned.local_y;
  return o;
}

BrickRenderer::BrickRenderer(ClDevice& device, const Volume& volume, const Brick& brick,
                             const BrickRendererOptions& options)
    : device_(device),
      volume_(volume),
      brick_(brick),
      options_(with_tuning(options, device.info())),
      kernels_(device, volume.type, options_.vector_width, options_.count_samples, options_.half_buffers),
      buffers_(device, options_.half_buffers) {
  // The voxels go to the device on first use (upload_voxels), once the frame has fixed
  // the ghost width and the memory cap has made room.
}

size_t BrickRenderer::voxel_bytes() const {
  return brick_voxel_bytes(volume_, brick_);
}

void BrickRenderer::release_voxels() { buffers_.release_voxels(); }

void BrickRenderer::upload_voxels() {
  held_.reset();  // a set-up read nobody dropped (a renderer used without a plan)
  buffers_.upload_voxels(volume_, brick_);
}

const VoxelBox& BrickRenderer::buffer_voxels() {
  if (!held_) held_ = volume_.read_box(brick_.buf_origin, brick_.buf_dims);
  return *held_;
}

void BrickRenderer::measure_value_range(Brick& brick) { set_value_range(brick, buffer_voxels()); }

void BrickRenderer::set_transfer_table(const TransferTable& t) { buffers_.set_table(t); }

void BrickRenderer::set_transfer_function(const TransferFunction& tf, int table_size) {
  set_transfer_table(make_transfer_table(tf, table_size));
  if (!options_.skip_empty) return;
  // The cells' value ranges stay; only which cells are visible changes with the TF.
  skip_tf_ = tf;
  skip_wanted_ = true;
  if (skip_) skip_->set_transfer_function(tf, buffers_.table_size());
}

void BrickRenderer::build_skip_grid() {
  if (!skip_wanted_ || skip_) return;
  skip_ = std::make_unique<SkipGrid>(volume_, buffer_voxels(), skip_tf_, buffers_.table_size());
  skip_->set_margin(skip_margin_);
}

const Box& BrickRenderer::visible_region() const { return skip_ ? skip_->visible_region() : kEverywhere; }

Box BrickRenderer::visible_part() const { return intersect_boxes(brick_.box, visible_region()); }

Rect BrickRenderer::framelet_rect(const FrameSetup& f) const {
  const Box part = visible_part();
  if (box_empty(part)) return Rect{};
  return screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height,
                     box_corners(part));
}

Box BrickRenderer::light_box(const Brick& brick, const FrameSetup& f) { return brick_light_box(brick, f); }

Rect BrickRenderer::light_buffer_rect(const Brick& brick, const FrameSetup& f) { return brick_light_rect(brick, f); }

void BrickRenderer::use_frame_modes(const FrameSetup& f) {
  kernels_.use_sub_samples(f.scene->quality.sub_samples);
  kernels_.use_preintegration(f.scene->quality.preintegrated);
  kernels_.use_scattering(f.scene->light.scattering.on());
  skip_margin_ = kernels_.preintegrated() ? preintegration_margin(f) : 0.0;
  if (skip_) skip_->set_margin(skip_margin_);
}

void BrickRenderer::prepare(const FrameSetup& f) {
  fit(f);
  build_skip_grid();
}

void BrickRenderer::fit(const FrameSetup& f) {
  use_frame_modes(f);
  if (brick_.box == f.volume_box) return;
  // Pre-integration: a ray's first sample in the brick takes its previous plane's
  // sample from the ghost voxels (kernels/sampling.h previous_sample), one segment out;
  // the light's carried extinction is sampled a little back along the light.
  const double reach = (kernels_.preintegrated() ? segment_reach(f) : 0.0) + light_carry_reach(f);
  Brick wanted = with_ghost(brick_, volume_, ghost_for_margin(volume_, f.light_margin + reach));
  if (f.light_from_volume_start) wanted = with_buffer_covering(wanted, volume_, light_box(brick_, f), 1);
  ensure_buffer(wanted);
}

void BrickRenderer::ensure_buffer(const Brick& wanted) {
  const glm::ivec3 lo = brick_.buf_origin, hi = lo + brick_.buf_dims;
  const glm::ivec3 want_lo = wanted.buf_origin, want_hi = want_lo + wanted.buf_dims;
  if (glm::all(glm::lessThanEqual(lo, want_lo)) && glm::all(glm::greaterThanEqual(hi, want_hi))) return;
  brick_.buf_origin = glm::min(lo, want_lo);
  brick_.buf_dims = glm::max(hi, want_hi) - brick_.buf_origin;
  release_voxels();  // the pass that asked for the wider buffer uploads the new one
  held_.reset();
  skip_.reset();  // the cells tile the buffer, which just grew: built again from it
}

SpreadSteps BrickRenderer::frame_spread(const FrameSetup& f) const {
  if (!kernels_.scattering()) return SpreadSteps{};
  return spread_steps(f.scene->light.scattering.spread, f.slices.light_step(), f.light.du, f.light.dv,
                      buffers_.max_sigma());
}

FrameParams BrickRenderer::brick_params(const FrameSetup& f, const Rect& fr, const Rect& lr) const {
  if (buffers_.table_size() < 2) throw Error("internal: transfer table not set");
  FrameParams P = brick_frame_params(f, brick_, fr, lr, buffers_.table_size());
  if (!kernels_.scattering()) return P;
  const Scattering& s = f.scene->light.scattering;
  P.albedo = float(s.albedo);
  for (int c = 0; c < 3; ++c) P.scatter_k[c] = float(s.indirect_attenuation[c]);
  const SpreadSteps steps = frame_spread(f);
  P.spread_u = float(steps.weight_u);
  P.spread_v = float(steps.weight_v);
  return P;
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

void BrickRenderer::spread(const FrameParams& P, const Rect& swept, const std::vector<int>& launches,
                           std::vector<cl::Event>& events) {
  const Rect lrect{P.lrect_x0, P.lrect_y0, P.lrect_w, P.lrect_h};
  // One texel wider: the launches after the first read the swept texels' neighbours there.
  Rect grown = intersect(Rect{swept.x0 - 1, swept.y0 - 1, swept.w + 2, swept.h + 2}, lrect);
  if (grown.empty()) return;
  const int vw = kernels_.vector_width(), group = kernels_.spread_group();
  const int aligned = lrect.x0 + (grown.x0 - lrect.x0) / vw * vw;  // whole lanes from the buffer's start
  grown.w += grown.x0 - aligned;
  grown.x0 = aligned;
  kernels_.set_spread_region(P, swept, grown);
  const int strip = DTVR_SPREAD_STRIP * vw;
  const cl::NDRange global(size_t((grown.w + strip - 1) / strip * group),
                           size_t((grown.h + DTVR_SPREAD_ROWS - 1) / DTVR_SPREAD_ROWS));
  for (int steps : launches) {
    KernelArgs& kernel = kernels_.spread_launch();
    kernel.set("steps", steps);
    events.emplace_back();
    device_.queue().enqueueNDRangeKernel(kernel.kernel(), cl::NullRange, global, cl::NDRange(size_t(group), 1),
                                         nullptr, &events.back());
    kernels_.spread_done();
  }
}

void BrickRenderer::sweep(const FrameSetup& f, const FrameParams& P, bool eye_pass,
                          const Box& light_region, PassStats& stats) {
  kernels_.bind_params(P);
  SweepRegions s;
  s.eye_pass = eye_pass;
  s.eye = visible_part();
  s.light = intersect_boxes(light_region, visible_region());
  s.frame = Rect{P.frame_x0, P.frame_y0, P.frame_w, P.frame_h};
  s.lrect = Rect{P.lrect_x0, P.lrect_y0, P.lrect_w, P.lrect_h};
  s.visible_cells = skip_ ? &skip_->visible_cells() : nullptr;
  const std::vector<int> launches = spread_launches(frame_spread(f).steps, DTVR_SPREAD_BLOCK);
  const int vw = kernels_.vector_width();
  // A work-item of vw lanes covers vw pixels: keep the work-group's pixel width.
  const int lx = std::max(1, options_.local_x / vw), ly = options_.local_y;
  cl::CommandQueue& q = device_.queue();
  kernels_.warm_launch_variants(q, P, eye_pass, lx, ly);
  std::vector<cl::Event> eye_events, light_events, spread_events;
  for (const SliceLaunch& l : plan_sweep(f, s)) {
    ++stats.slices;
    if (!l.eye.empty()) {
      kernels_.eye().set("position", l.position);
      launch(q, kernels_.eye().kernel(), lanes(l.eye, s.frame.x0, vw), 0, s.frame.y0, lx, ly, eye_events);
      stats.eye_work_items += uint64_t(l.eye.w) * l.eye.h;
    }
    if (!l.light.empty()) {
      kernels_.light().set("position", l.position);
      launch(q, kernels_.light().kernel(), lanes(l.light, s.lrect.x0, vw), 0, s.lrect.y0, lx, ly, light_events);
      stats.light_work_items += uint64_t(l.light.w) * l.light.h;
      if (!launches.empty()) spread(P, l.light, launches, spread_events);
    }
  }
  kernels_.end_sweep(q, size_t(s.lrect.w) * s.lrect.h);
  q.finish();
  ++stats.sweeps;
  stats.light_launches += int(light_events.size());
  stats.eye_ms += events_ms(eye_events);
  stats.light_ms += events_ms(light_events);
  stats.spread_ms += events_ms(spread_events);
}

Error BrickRenderer::pass_error(const char* pass, const cl::Error& e) const {
  return Error(std::string(pass) + " pass of brick " + std::to_string(brick_.id) + " failed on " +
               device_.info().name + ": " + cl_error_text(e));
}

static void set_exclusion(FrameParams& P, int k, const Box& exclude) {
  P.exclusions = std::max(P.exclusions, k + 1);
  for (int a = 0; a < 3; ++a) {
    P.excl_lo[k][a] = float(exclude.lo[a]);
    P.excl_hi[k][a] = float(exclude.hi[a]);
  }
}

// The region pass 2's light sweep covers; grown when it reaches beyond the brick's box.
static void set_light_region(FrameParams& P, const Box& region, bool grown) {
  P.light_grown = grown;
  for (int a = 0; a < 3; ++a) {
    P.light_lo[a] = float(region.lo[a]);
    P.light_hi[a] = float(region.hi[a]);
  }
}

Plane BrickRenderer::shadow_map(const FrameSetup& f, PassStats& stats, const Box* exclude,
                                const Rect* region) {
  use_frame_modes(f);
  build_skip_grid();  // done by prepare() where a frame plan ran it first
  Plane map;
  // Only the texels the brick's visible part can attenuate: the rest stay 1.
  const Box part = visible_part();
  map.rect = box_empty(part) ? Rect{} : light_rect(f.light, box_corners(part));
  if (region) map.rect = intersect(map.rect, *region);
  const size_t n = size_t(map.rect.w) * map.rect.h;
  map.values.assign(n, 1.0f);
  const bool scattering = kernels_.scattering();
  if (scattering)
    for (auto& g : map.generated) g.assign(n, 0.0f);
  if (n == 0) return map;
  upload_voxels();
  try {
    const LightPlanes light = buffers_.light_planes(n, kernels_.preintegrated(), options_.count_samples, scattering);
    FrameParams P = brick_params(f, Rect{}, map.rect);
    if (exclude) set_exclusion(P, 0, *exclude);
    kernels_.bind_light(buffers_, light);
    sweep(f, P, false, exclude ? pass1_region(f, {*exclude}) : brick_.box, stats);
    buffers_.read_plane(*light.values, n, map.values.data());
    // From T = 1 and S = 0 the sweep leaves S = b, the light the brick scatters (Plane).
    if (scattering)
      for (int c = 0; c < 3; ++c) buffers_.read_plane(*light.scattered[c], n, map.generated[c].data());
    if (options_.count_samples) stats.light_samples += buffers_.sum_counts(*light.counts, n);
  } catch (const cl::Error& e) {
    throw pass_error("shadow", e);
  }
  return map;
}

// A sample enters a receiver's map only before its light ray enters the receiver's box
// (kernels/slice.cl before_receiver), so from where a ray along the light still reaches
// that box: the union of those regions bounds every sample the sweep takes. The margin
// (1% of the volume) covers the kernel's float arithmetic. Translucency keeps the whole
// brick: its spread steps run on every plane that the sweep launches.
Box BrickRenderer::pass1_region(const FrameSetup& f, const std::vector<Box>& excludes) const {
  if (!options_.clip_pass1 || kernels_.scattering() || excludes.empty()) return brick_.box;
  if (!(glm::dot(f.slices.light_dir, f.slices.normal) > 0.0)) return brick_.box;  // "before" flips
  const glm::dvec3 extent = f.volume_box.hi - f.volume_box.lo;
  const double margin = 0.01 * std::max({extent.x, extent.y, extent.z});
  Box region{glm::dvec3(std::numeric_limits<double>::infinity()), glm::dvec3(-std::numeric_limits<double>::infinity())};
  for (const Box& x : excludes) {
    const Box r = upstream_bounds(x, f.slices.light_dir, margin, brick_.box);
    if (box_empty(r)) continue;
    region.lo = glm::min(region.lo, r.lo);
    region.hi = glm::max(region.hi, r.hi);
  }
  return region;
}

// The part `r` of map `m` as its own r.w x r.h array.
static std::vector<float> sub_plane(const Plane& m, const Rect& r) {
  std::vector<float> sub(size_t(r.w) * r.h);
  for (int j = 0; j < r.h; ++j)
    std::copy_n(&m.values[size_t(r.y0 - m.rect.y0 + j) * m.rect.w + (r.x0 - m.rect.x0)], r.w,
                &sub[size_t(j) * r.w]);
  return sub;
}

// One sweep, one light plane per request over the union of their rectangles (kernels/
// slice.cl light_slice_maps), each request's map then cut from its plane.
std::vector<Plane> BrickRenderer::shadow_maps(const FrameSetup& f, PassStats& stats,
                                              const std::vector<MapRequest>& requests) {
  const int k = int(requests.size());
  if (k == 1) return {shadow_map(f, stats, &requests[0].exclude, &requests[0].region)};
  use_frame_modes(f);
  if (k > kMaxMapsPerSweep || kernels_.scattering())
    throw Error("shadow_maps: " + std::to_string(k) + " maps in one sweep are not supported here");
  build_skip_grid();
  const Box part = visible_part();
  const Rect footprint = box_empty(part) ? Rect{} : light_rect(f.light, box_corners(part));
  std::vector<Plane> maps(static_cast<size_t>(k));
  Plane swept;
  for (int i = 0; i < k; ++i) {
    maps[i].rect = intersect(footprint, requests[i].region);
    maps[i].values.assign(size_t(std::max(0, maps[i].rect.w)) * std::max(0, maps[i].rect.h), 1.0f);
    swept.rect = unite(swept.rect, maps[i].rect);
  }
  const size_t n = swept.rect.empty() ? 0 : size_t(swept.rect.w) * swept.rect.h;
  if (n == 0) return maps;
  upload_voxels();
  try {
    const LightPlanes light = buffers_.light_planes(n, kernels_.preintegrated(), options_.count_samples, false, k);
    FrameParams P = brick_params(f, Rect{}, swept.rect);
    for (int i = 0; i < k; ++i) {
      set_exclusion(P, i, requests[i].exclude);
      const Rect& r = maps[i].rect;  // in the swept buffer's texels
      const int x0 = r.x0 - swept.rect.x0, y0 = r.y0 - swept.rect.y0;
      const int corners[4] = {x0, y0, x0 + std::max(0, r.w), y0 + std::max(0, r.h)};
      std::copy_n(corners, 4, P.excl_rect[i]);
    }
    kernels_.bind_light(buffers_, light);
    std::vector<Box> excludes;
    for (const MapRequest& q : requests) excludes.push_back(q.exclude);
    sweep(f, P, false, pass1_region(f, excludes), stats);
    swept.values.resize(n);
    for (int i = 0; i < k; ++i) {
      if (maps[i].rect.empty()) continue;
      buffers_.read_plane(*light.values, n, swept.values.data(), size_t(i) * n);
      maps[i].values = sub_plane(swept, maps[i].rect);
    }
    if (options_.count_samples) stats.light_samples += buffers_.sum_counts(*light.counts, n);
  } catch (const cl::Error& e) {
    throw pass_error("shadow", e);
  }
  return maps;
}

// Pass 2's start: the product of the received transparency maps (paper §4).
void BrickRenderer::multiply_incoming(const std::vector<Plane>& incoming, const Rect& lrect, cl::Buffer& light,
                                      PassStats& stats) {
  for (const Plane& m : incoming) {
    const Rect r = intersect(m.rect, lrect);
    if (r.empty()) continue;
    std::vector<float> sub = sub_plane(m, r);
    cl::Buffer map(device_.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sub.size() * 4, sub.data());
    kernels_.bind_multiply(light, lrect.w, map, Rect{r.x0 - lrect.x0, r.y0 - lrect.y0, r.w, r.h});
    std::vector<cl::Event> ev;
    // One-row groups stream whole rows: 3-4x the slice kernels' 16x8 (dtvr-micro).
    launch(device_.queue(), kernels_.multiply().kernel(), Rect{0, 0, r.w, r.h}, 0, 0, 128, 1, ev);
    ev.back().wait();  // before `map` goes
    stats.other_ms += events_ms(ev);
  }
}

// Pass 2's start with translucency: the received maps composed in their order along the
// light (compose_maps), written into the light buffer's T and S planes.
void BrickRenderer::start_scattered(const std::vector<Plane>& incoming, const Rect& lrect,
                                    const LightPlanes& light, const Scattering& s) {
  if (incoming.empty()) return;  // T = 1, S = 0 as light_planes left them
  std::vector<float> T, S[3];
  compose_maps(incoming, lrect, s.indirect_attenuation, T, S);
  buffers_.write_plane(*light.values, T);
  for (int c = 0; c < 3; ++c) buffers_.write_plane(*light.scattered[c], S[c]);
}

Framelet BrickRenderer::render(const FrameSetup& f, const std::vector<Plane>& incoming,
                               PassStats& stats) {
  use_frame_modes(f);
  build_skip_grid();  // done by prepare() where a frame plan ran it first
  Framelet out;
  out.rect = framelet_rect(f);
  const Rect lrect = light_buffer_rect(brick_, f);
  const size_t n = size_t(out.rect.w) * out.rect.h, nl = size_t(lrect.w) * lrect.h;
  out.r.assign(n, 0.0f);
  out.g = out.b = out.a = out.r;
  if (n == 0 || nl == 0) return out;
  prepare(f);
  upload_voxels();
  try {
    const bool preintegrated = kernels_.preintegrated(), counted = options_.count_samples;
    const LightPlanes light = buffers_.light_planes(nl, preintegrated, counted, kernels_.scattering());
    const EyePlanes eye = buffers_.eye_planes(n, preintegrated, counted);
    if (kernels_.scattering()) start_scattered(incoming, lrect, light, f.scene->light.scattering);
    else multiply_incoming(incoming, lrect, *light.values, stats);
    FrameParams P = brick_params(f, out.rect, lrect);
    const Box region = light_box(brick_, f);
    set_light_region(P, region, !(region == brick_.box));
    kernels_.bind_eye(buffers_, light, eye);
    kernels_.bind_light(buffers_, light);
    sweep(f, P, true, region, stats);
    float* channels[4] = {out.r.data(), out.g.data(), out.b.data(), out.a.data()};
    for (int c = 0; c < 4; ++c) buffers_.read_plane(*eye.rgba[c], n, channels[c]);
    if (counted) {
      stats.eye_samples += buffers_.sum_counts(*eye.counts, n);
      stats.light_samples += buffers_.sum_counts(*light.counts, nl);
    }
  } catch (const cl::Error& e) {
    throw pass_error("render", e);
  }
  return out;
}

}  // namespace dtvr
