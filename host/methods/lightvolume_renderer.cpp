#include "host/methods/lightvolume_renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "host/slicing/brick.h"
#include "host/core/error.h"
#include "host/slicing/spread_steps.h"
#include "host/cl/tuning.h"
#include "host/core/transfer_function.h"

namespace dtvr {

namespace {

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

std::string mib(size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / 1048576.0);
  return buf;
}

// Rounds n up to a multiple of the work-group size m.
size_t round_up(size_t n, int m) { return (n + m - 1) / m * m; }

uint64_t sum_counts(cl::CommandQueue& q, cl::Buffer& b, size_t n) {
  std::vector<int32_t> c(n);
  q.enqueueReadBuffer(b, CL_TRUE, 0, n * 4, c.data());
  uint64_t s = 0;
  for (int32_t v : c) s += uint64_t(v);
  return s;
}

// Binds `args` to the kernel's arguments 0, 1, ... in the order of its parameter list.
template <typename... Args>
void set_args(cl::Kernel& k, const Args&... args) {
  cl_uint i = 0;
  (k.setArg(i++, args), ...);
}

}  // namespace

LightVolumeGrid make_light_volume_grid(const Scene& scene, const Volume& volume, int resolution) {
  if (resolution != 0 && (resolution < 2 || resolution > 16384))
    throw Error("light volume resolution: expected 0 (auto) or an integer in [2, 16384], got " +
                std::to_string(resolution));
  const glm::dvec3 half = volume.extent() * 0.5;
  const Box box{-half, half};
  const double len = glm::length(scene.light.direction);
  if (!(len > 0.0)) throw Error("light.direction: must not be the zero vector");
  const glm::dvec3 travel = -scene.light.direction / len;  // the direction light travels
  int res = resolution;
  if (res == 0) {  // texels of the smallest voxel spacing, capped by the slicer's setting
    const LightGrid one = make_light_grid(travel, box, 1);
    const double s = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
    res = int(std::ceil(std::max(one.du, one.dv) / s));
    res = std::max(2, std::min(res, scene.quality.light_resolution));
  }
  LightVolumeGrid g;
  g.light = make_light_grid(travel, box, res);
  double lo = 1e300, hi = -1e300;
  for (const glm::dvec3& c : box_corners(box)) {
    lo = std::min(lo, glm::dot(c, travel));
    hi = std::max(hi, glm::dot(c, travel));
  }
  // Depth nodes about as far apart as the texels, the first and last on the box's
  // nearest and farthest corners.
  const double texel = std::min(g.light.du, g.light.dv);
  g.depth = std::max(2, int(std::ceil((hi - lo) / texel)) + 1);
  g.w0 = lo;
  g.dw = std::max(hi - lo, 1e-12) / (g.depth - 1);
  return g;
}

namespace {

// The device memory one frame needs and the grid it uses, checked against the device.
struct FrameBudget {
  LightVolumeGrid grid;
  size_t texels = 0, pixels = 0, device_bytes = 0;
};

// Device time and samples of one frame.
struct FrameTimes {
  double sweep_ms = 0, cast_ms = 0, frame_ms = 0;
  uint64_t light_samples = 0, eye_samples = 0;
};

}  // namespace

struct LightVolumeRenderer::Impl {
  const Volume& volume;
  LightVolumeOptions options;
  ClDevice device;
  cl::Kernel sweep, cast;
  int vector_width = 1;  // the VW of both kernels of lightvolume.cl
  cl::Buffer voxels, tf_sigma, tf_r, tf_g, tf_b;
  size_t voxel_bytes = 0;
  // The TF the tables hold (uploaded again only when it changes).
  std::vector<std::array<double, 5>> tf_points;
  double tf_reference = -1;
  int tf_size = 0;
  // Device buffers that grow on demand.
  struct Scratch {
    cl::Buffer buffer;
    size_t bytes = 0;
    cl::Buffer& at_least(cl::Context& ctx, size_t n) {
      if (n > bytes || bytes == 0) {
        bytes = std::max<size_t>(n, 4);
        buffer = cl::Buffer(ctx, CL_MEM_READ_WRITE, bytes);
      }
      return buffer;
    }
  };
  Scratch light, light_counts, image, eye_counts;
  // Translucency (SPEC §2b): its kernels (built on first use), the scattered volumes, a
  // scratch plane set for the spread steps, the extinction plane, the TF's largest sigma.
  bool scattering = false;
  // spread_kernels[0] goes from a node's planes to the scratch set, [1] back.
  cl::Kernel plane_kernel, spread_kernels[2], cast_scattered;
  Scratch scattered[3], spread_scratch[3], sigma_plane;
  double sigma_max = 0;
  int spread_count = 0;  // spread steps after each depth node

  Impl(const Volume& v, const LightVolumeOptions& o)
      : volume(v), options(o), device(select_devices(o.devices).front()) {}

  void build_kernels();
  void upload_voxels();
  FrameBudget budget(const Scene& scene) const;
  FrameParams frame_params(const Scene& scene, const LightVolumeGrid& grid) const;
  void upload_transfer_table(const Scene& scene);
  void bind_arguments(const FrameParams& P, const FrameBudget& b, float step);
  void run_frame(const FrameParams& P, const FrameBudget& b, float step, Image& image, FrameTimes& times);
  void use_scattering(const Scene& scene);
  void set_scattering(const Scene& scene, const FrameBudget& b, FrameParams& P);
  void sweep_scattered(const FrameParams& P, const FrameBudget& b, std::vector<cl::Event>& events);
  nlohmann::json stats(const Scene& scene, const FrameBudget& b, const FrameTimes& times) const;
};

// Both kernels of lightvolume.cl at the vector width the slicer picks
// (host/slicing/brick_renderer.cpp): given, else tuned.
void LightVolumeRenderer::Impl::build_kernels() {
  vector_width = options.vector_width > 0 ? options.vector_width : tuning_for(device.info()).vector_width;
  if (vector_width != 1 && vector_width != 4 && vector_width != 8 && vector_width != 16)
    throw Error("lightvolume: vector width must be 1, 4, 8 or 16, got " + std::to_string(vector_width));
  const std::string defines = std::string("-DVOXEL_T=") + device_voxel_type(volume.type) +
                              " -DVW=" + std::to_string(vector_width);
  sweep = device.kernel("lightvolume.cl", defines, "light_sweep");
  cast = device.kernel("lightvolume.cl", defines, "cast_rays");
}

void LightVolumeRenderer::Impl::upload_voxels() {
  const Brick whole = make_bricks(volume, {1, 1, 1}).front();
  std::vector<uint8_t> bytes = brick_voxels(volume, whole);
  bytes.resize(bytes.size() + kVoxelPadding, 0);  // brick.h: the last voxel's word
  voxel_bytes = bytes.size();
  const DeviceInfo& info = device.info();
  if (voxel_bytes > info.max_alloc)
    throw Error("lightvolume: the volume (" + mib(voxel_bytes) + ") exceeds the largest allocation of " +
                info.name + " (" + mib(info.max_alloc) + ")");
  try {
    voxels = cl::Buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes.size(), bytes.data());
  } catch (const cl::Error& e) {
    throw Error("lightvolume: cannot upload the volume (" + mib(voxel_bytes) + ") to " + info.name + ": " +
                cl_error_text(e));
  }
}

LightVolumeRenderer::LightVolumeRenderer(const Volume& volume, const LightVolumeOptions& options)
    : impl_(std::make_unique<Impl>(volume, options)) {
  if (options.local_x < 1 || options.local_y < 1)
    throw Error("lightvolume: work-group size must be positive, got " + std::to_string(options.local_x) + "x" +
                std::to_string(options.local_y));
  impl_->build_kernels();
  impl_->upload_voxels();
}

LightVolumeRenderer::~LightVolumeRenderer() = default;

const DeviceInfo& LightVolumeRenderer::device() const { return impl_->device.info(); }

FrameBudget LightVolumeRenderer::Impl::budget(const Scene& scene) const {
  const DeviceInfo& info = device.info();
  const int W = scene.image.width, H = scene.image.height;
  if (W <= 0 || H <= 0) throw Error("image: width and height must be positive");
  if (!(scene.quality.slice_spacing > 0)) throw Error("internal: scene not resolved (slice spacing)");
  FrameBudget b;
  b.grid = make_light_volume_grid(scene, volume, options.resolution);
  // With translucency three volumes of scattered light beside the transmittance.
  const size_t lv_bytes = b.grid.bytes() * (scene.light.scattering.on() ? 4 : 1);
  b.texels = size_t(b.grid.light.res_u) * b.grid.light.res_v;
  b.pixels = size_t(W) * H;
  if (lv_bytes > info.max_alloc)
    throw Error("lightvolume: the light volume of " + std::to_string(b.grid.light.res_u) + "x" +
                std::to_string(b.grid.light.res_v) + "x" + std::to_string(b.grid.depth) + " floats (" +
                mib(lv_bytes) + ") exceeds the largest allocation of " + info.name + " (" +
                mib(info.max_alloc) + "); lower the light volume resolution");
  const size_t tf_bytes = size_t(16) * scene.quality.tf_table_size;
  b.device_bytes = voxel_bytes + tf_bytes + lv_bytes + b.texels * 4 + b.pixels * 5 * 4;
  if (b.device_bytes > info.global_mem)
    throw Error("lightvolume: the frame needs " + mib(b.device_bytes) + " of device memory, " + info.name +
                " has " + mib(info.global_mem) + "; lower the light volume resolution");
  return b;
}

// The frame's parameters with the whole volume as the one brick and the light volume's
// own grid as the light grid (kernels/lightvolume.cl).
FrameParams LightVolumeRenderer::Impl::frame_params(const Scene& scene, const LightVolumeGrid& grid) const {
  const FrameSetup frame = make_frame_setup(scene, volume);
  FrameParams P = frame.params;
  for (int a = 0; a < 3; ++a) {
    P.light_dir[a] = float(-scene.light.direction[a] / glm::length(scene.light.direction));
    P.brick_lo[a] = float(frame.volume_box.lo[a]);
    P.brick_hi[a] = float(frame.volume_box.hi[a]);
    P.hi_inclusive[a] = 1;
    P.buf_origin[a] = 0;
    P.buf_dims[a] = volume.dims[a];
  }
  set_light_grid(P, grid.light);
  P.lrect_x0 = P.lrect_y0 = 0;
  P.lrect_w = grid.light.res_u;
  P.lrect_h = grid.light.res_v;
  return P;
}

void LightVolumeRenderer::Impl::upload_transfer_table(const Scene& scene) {
  const TransferFunction& tf = scene.transfer_function;
  if (tf.points == tf_points && tf.reference_distance == tf_reference && scene.quality.tf_table_size == tf_size)
    return;
  const TransferTable t = make_transfer_table(tf, scene.quality.tf_table_size);
  auto upload = [&](const std::vector<float>& v) {
    return cl::Buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * 4,
                      const_cast<float*>(v.data()));
  };
  tf_sigma = upload(t.sigma);
  sigma_max = t.sigma.empty() ? 0.0 : *std::max_element(t.sigma.begin(), t.sigma.end());
  tf_r = upload(t.r);
  tf_g = upload(t.g);
  tf_b = upload(t.b);
  tf_points = tf.points;
  tf_reference = tf.reference_distance;
  tf_size = scene.quality.tf_table_size;
}

void LightVolumeRenderer::Impl::bind_arguments(const FrameParams& P, const FrameBudget& b, float step) {
  cl::Context& ctx = device.context();
  cl::Buffer& lv = light.at_least(ctx, b.grid.bytes());
  const float w0 = float(b.grid.w0), dw = float(b.grid.dw);
  const cl_int depth = b.grid.depth;
  set_args(sweep, P, w0, dw, depth, voxels, tf_sigma, lv, light_counts.at_least(ctx, b.texels * 4));
  if (!scattering) {
    set_args(cast, P, step, w0, dw, depth, voxels, tf_sigma, tf_r, tf_g, tf_b, lv, image.at_least(ctx, b.pixels * 16),
             eye_counts.at_least(ctx, b.pixels * 4));
    return;
  }
  const size_t volume_bytes = b.grid.bytes(), plane_bytes = b.texels * 4;
  for (int c = 0; c < 3; ++c) {
    scattered[c].at_least(ctx, volume_bytes);
    spread_scratch[c].at_least(ctx, plane_bytes);
  }
  sigma_plane.at_least(ctx, plane_bytes);
  set_args(cast_scattered, P, step, w0, dw, depth, voxels, tf_sigma, tf_r, tf_g, tf_b, lv, scattered[0].buffer,
           scattered[1].buffer, scattered[2].buffer, image.at_least(ctx, b.pixels * 16),
           eye_counts.at_least(ctx, b.pixels * 4));
}

// Translucency's FrameParams and the spread steps a depth node needs (spread_steps.h:
// convex steps over the node spacing dw on the light volume's texels).
void LightVolumeRenderer::Impl::set_scattering(const Scene& scene, const FrameBudget& b, FrameParams& P) {
  const Scattering& s = scene.light.scattering;
  P.albedo = float(s.albedo);
  for (int c = 0; c < 3; ++c) P.scatter_k[c] = float(s.indirect_attenuation[c]);
  const SpreadSteps steps = spread_steps(s.spread, b.grid.dw, b.grid.light.du, b.grid.light.dv, sigma_max);
  P.spread_u = float(steps.weight_u);
  P.spread_v = float(steps.weight_v);
  spread_count = steps.steps;
}

// The kernels of lightvolume.cl built with -DSCATTERING=1, once the scene asks for them.
void LightVolumeRenderer::Impl::use_scattering(const Scene& scene) {
  scattering = scene.light.scattering.on();
  if (!scattering || plane_kernel()) return;
  const std::string defines = std::string("-DVOXEL_T=") + device_voxel_type(volume.type) +
                              " -DVW=" + std::to_string(vector_width) + " -DSCATTERING=1";
  plane_kernel = device.kernel("lightvolume.cl", defines, "light_plane");
  for (cl::Kernel& k : spread_kernels) k = device.kernel("lightvolume.cl", defines, "spread_plane");
  cast_scattered = device.kernel("lightvolume.cl", defines, "cast_rays");
}

// Translucency's light: depth node after depth node (light_plane), each followed by its
// spread steps, in place through the scratch planes (an even count ends where it began).
void LightVolumeRenderer::Impl::sweep_scattered(const FrameParams& P, const FrameBudget& b,
                                                std::vector<cl::Event>& events) {
  cl::CommandQueue& q = device.queue();
  const LightGrid& g = b.grid.light;
  const size_t plane = b.texels;
  q.enqueueFillBuffer(light.buffer, 1.0f, 0, plane * 4);
  for (int c = 0; c < 3; ++c) q.enqueueFillBuffer(scattered[c].buffer, 0.0f, 0, plane * 4);
  q.enqueueFillBuffer(light_counts.buffer, cl_int(0), 0, plane * 4);
  const int vw = vector_width, lanes_x = std::max(1, options.local_x / vw), ly = options.local_y;
  const cl::NDRange global(round_up((g.res_u + vw - 1) / vw, lanes_x), round_up(g.res_v, ly)),
      local(lanes_x, ly);
  const float w0 = float(b.grid.w0), dw = float(b.grid.dw);
  // Everything but the node (argument 3) and the node's offset (1 or 2) is bound once.
  set_args(plane_kernel, P, w0, dw, cl_int(1), voxels, tf_sigma, light.buffer, scattered[0].buffer,
           scattered[1].buffer, scattered[2].buffer, sigma_plane.buffer, light_counts.buffer);
  set_args(spread_kernels[0], P, cl_int(0), cl_int(0), sigma_plane.buffer, scattered[0].buffer, scattered[1].buffer,
           scattered[2].buffer, spread_scratch[0].buffer, spread_scratch[1].buffer, spread_scratch[2].buffer);
  set_args(spread_kernels[1], P, cl_int(0), cl_int(0), sigma_plane.buffer, spread_scratch[0].buffer,
           spread_scratch[1].buffer, spread_scratch[2].buffer, scattered[0].buffer, scattered[1].buffer,
           scattered[2].buffer);
  for (int k = 1; k < b.grid.depth; ++k) {
    plane_kernel.setArg(3, cl_int(k));
    events.emplace_back();
    q.enqueueNDRangeKernel(plane_kernel, cl::NullRange, global, local, nullptr, &events.back());
    const cl_int node = cl_int(size_t(k) * plane);
    spread_kernels[0].setArg(1, node);  // in_offset: the node's planes
    spread_kernels[1].setArg(2, node);  // out_offset: back into them
    for (int step = 0; step < spread_count; ++step) {  // an even count: it ends in the node
      events.emplace_back();
      q.enqueueNDRangeKernel(spread_kernels[step % 2], cl::NullRange, global, local, nullptr, &events.back());
    }
  }
}

// Queues the light sweep and the ray cast, reads the image back and the device times.
void LightVolumeRenderer::Impl::run_frame(const FrameParams& P, const FrameBudget& b, float step, Image& out,
                                          FrameTimes& times) {
  bind_arguments(P, b, step);
  cl::CommandQueue& q = device.queue();
  const int vw = vector_width, lx = options.local_x, ly = options.local_y;
  const LightGrid& g = b.grid.light;
  const int W = out.width, H = out.height;
  cl::Event cast_done;
  std::vector<cl::Event> sweep_events(1);
  // A work-item of vw lanes covers vw pixels (texels): keep the work-group's pixel width.
  const int lanes_x = std::max(1, lx / vw);
  if (scattering) {
    sweep_events.clear();
    sweep_scattered(P, b, sweep_events);
  } else {
    q.enqueueNDRangeKernel(sweep, cl::NullRange,
                           cl::NDRange(round_up((g.res_u + vw - 1) / vw, lanes_x), round_up(g.res_v, ly)),
                           cl::NDRange(lanes_x, ly), nullptr, &sweep_events[0]);
  }
  cl::Kernel& caster = scattering ? cast_scattered : cast;
  q.enqueueNDRangeKernel(caster, cl::NullRange, cl::NDRange(round_up((W + vw - 1) / vw, lanes_x), round_up(H, ly)),
                         cl::NDRange(lanes_x, ly), nullptr, &cast_done);
  q.enqueueReadBuffer(image.buffer, CL_TRUE, 0, b.pixels * 16, out.rgba.data());
  times.sweep_ms = sweep_events.empty() ? 0.0 : event_span_ms(sweep_events.front(), sweep_events.back());
  times.cast_ms = event_span_ms(cast_done, cast_done);
  times.light_samples = sum_counts(q, light_counts.buffer, b.texels);
  times.eye_samples = sum_counts(q, eye_counts.buffer, b.pixels);
}

Image LightVolumeRenderer::render(const Scene& scene, nlohmann::json* stats) {
  Impl& I = *impl_;
  const FrameBudget b = I.budget(scene);
  FrameParams P = I.frame_params(scene, b.grid);
  Image image(scene.image.width, scene.image.height);
  FrameTimes times;
  const auto t0 = Clock::now();
  try {
    I.upload_transfer_table(scene);
    P.tf_size = I.tf_size;
    I.use_scattering(scene);
    if (I.scattering) I.set_scattering(scene, b, P);
    I.run_frame(P, b, float(scene.quality.slice_spacing), image, times);
  } catch (const cl::Error& e) {
    throw Error("lightvolume render failed on " + I.device.info().name + ": " + cl_error_text(e));
  }
  times.frame_ms = ms_between(t0, Clock::now());
  if (stats) *stats = I.stats(scene, b, times);
  return image;
}

nlohmann::json LightVolumeRenderer::Impl::stats(const Scene& scene, const FrameBudget& b,
                                                const FrameTimes& times) const {
  const LightGrid& g = b.grid.light;
  return {{"method", "lightvolume"},
          {"device", device.info().name},
          {"ranks", 1},
          {"vector_width", vector_width},
          {"step", scene.quality.slice_spacing},
          {"light_volume", {{"resolution", {g.res_u, g.res_v, b.grid.depth}},
                            {"texel", {g.du, g.dv}},
                            {"depth_spacing", b.grid.dw},
                            {"bytes", b.grid.bytes()}}},
          {"device_bytes", b.device_bytes},
          {"device_ms_light_sweep", times.sweep_ms},
          {"device_ms_ray_cast", times.cast_ms},
          {"light_samples", times.light_samples},
          {"eye_samples", times.eye_samples},
          {"samples", times.light_samples + times.eye_samples},
          {"wall_ms", {{"frame", times.frame_ms}}}};
}

}  // namespace dtvr
