#include "host/methods/lightvolume_renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "host/slicing/brick.h"
#include "host/core/error.h"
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

struct LightVolumeRenderer::Impl {
  const Volume& volume;
  LightVolumeOptions options;
  ClDevice device;
  cl::Kernel sweep, cast;
  int vector_width = 1;  // of both kernels (1: lightvolume.cl, else lightvolume_vec.cl)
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
  Scratch light, light_counts, image, eye_counts, params;  // params: FrameParams for the vector kernels

  Impl(const Volume& v, const LightVolumeOptions& o)
      : volume(v), options(o), device(select_devices(o.devices).front()) {}
};

LightVolumeRenderer::LightVolumeRenderer(const Volume& volume, const LightVolumeOptions& options)
    : impl_(std::make_unique<Impl>(volume, options)) {
  Impl& I = *impl_;
  if (options.local_x < 1 || options.local_y < 1)
    throw Error("lightvolume: work-group size must be positive, got " + std::to_string(options.local_x) + "x" +
                std::to_string(options.local_y));
  // The vector width as the slicer picks it (host/brick_renderer.cpp): given, else tuned.
  I.vector_width = options.vector_width > 0 ? options.vector_width : tuning_for(I.device.info()).vector_width;
  if (I.vector_width != 1 && I.vector_width != 4 && I.vector_width != 8 && I.vector_width != 16)
    throw Error("lightvolume: vector width must be 1, 4, 8 or 16, got " + std::to_string(I.vector_width));
  const std::string defines = std::string("-DVOXEL_T=") + device_voxel_type(volume.type);
  const std::string file = I.vector_width == 1 ? "lightvolume.cl" : "lightvolume_vec.cl";
  const std::string lanes = I.vector_width == 1 ? "" : " -DVW=" + std::to_string(I.vector_width);
  I.sweep = I.device.kernel(file, defines + lanes, "light_sweep");
  I.cast = I.device.kernel(file, defines + lanes, "cast_rays");
  const Brick whole = make_bricks(volume, {1, 1, 1}).front();
  std::vector<uint8_t> voxels = brick_voxels(volume, whole);
  I.voxel_bytes = voxels.size();
  if (I.voxel_bytes > I.device.info().max_alloc)
    throw Error("lightvolume: the volume (" + mib(I.voxel_bytes) + ") exceeds the largest allocation of " +
                I.device.info().name + " (" + mib(I.device.info().max_alloc) + ")");
  try {
    I.voxels = cl::Buffer(I.device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, voxels.size(),
                          voxels.data());
  } catch (const cl::Error& e) {
    throw Error("lightvolume: cannot upload the volume (" + mib(I.voxel_bytes) + ") to " +
                I.device.info().name + ": " + cl_error_text(e));
  }
}

LightVolumeRenderer::~LightVolumeRenderer() = default;

const DeviceInfo& LightVolumeRenderer::device() const { return impl_->device.info(); }

Image LightVolumeRenderer::render(const Scene& scene, nlohmann::json* stats) {
  Impl& I = *impl_;
  const DeviceInfo& info = I.device.info();
  const int W = scene.image.width, H = scene.image.height;
  if (W <= 0 || H <= 0) throw Error("image: width and height must be positive");
  if (!(scene.quality.slice_spacing > 0)) throw Error("internal: scene not resolved (slice spacing)");
  const int res = I.options.resolution;
  const LightVolumeGrid grid = make_light_volume_grid(scene, I.volume, res);
  const size_t lv_bytes = grid.bytes();
  const size_t texels = size_t(grid.light.res_u) * grid.light.res_v;
  const size_t pixels = size_t(W) * H;
  if (lv_bytes > info.max_alloc)
    throw Error("lightvolume: the light volume of " + std::to_string(grid.light.res_u) + "x" +
                std::to_string(grid.light.res_v) + "x" + std::to_string(grid.depth) + " floats (" +
                mib(lv_bytes) + ") exceeds the largest allocation of " + info.name + " (" +
                mib(info.max_alloc) + "); lower the light volume resolution");
  const size_t tf_bytes = size_t(16) * scene.quality.tf_table_size;
  const size_t device_bytes = I.voxel_bytes + tf_bytes + lv_bytes + texels * 4 + pixels * 5 * 4;
  if (device_bytes > info.global_mem)
    throw Error("lightvolume: the frame needs " + mib(device_bytes) + " of device memory, " + info.name +
                " has " + mib(info.global_mem) + "; lower the light volume resolution");

  FrameSetup frame = make_frame_setup(scene, I.volume);
  FrameParams P = frame.params;
  const LightGrid& g = grid.light;
  for (int a = 0; a < 3; ++a) {
    P.light_dir[a] = float(-scene.light.direction[a] / glm::length(scene.light.direction));
    P.brick_lo[a] = float(frame.volume_box.lo[a]);
    P.brick_hi[a] = float(frame.volume_box.hi[a]);
    P.hi_inclusive[a] = 1;
    P.buf_origin[a] = 0;
    P.buf_dims[a] = I.volume.dims[a];
  }
  set_light_grid(P, g);  // the light volume's own grid
  P.lrect_x0 = P.lrect_y0 = 0;
  P.lrect_w = g.res_u;
  P.lrect_h = g.res_v;

  Image image(W, H);
  double sweep_ms = 0, cast_ms = 0;
  uint64_t light_samples = 0, eye_samples = 0;
  const auto t0 = Clock::now();
  cl::CommandQueue& q = I.device.queue();
  cl::Context& ctx = I.device.context();
  try {
    const TransferFunction& tf = scene.transfer_function;
    if (tf.points != I.tf_points || tf.reference_distance != I.tf_reference ||
        scene.quality.tf_table_size != I.tf_size) {
      const TransferTable t = make_transfer_table(tf, scene.quality.tf_table_size);
      auto upload = [&](const std::vector<float>& v) {
        return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * 4,
                          const_cast<float*>(v.data()));
      };
      I.tf_sigma = upload(t.sigma);
      I.tf_r = upload(t.r);
      I.tf_g = upload(t.g);
      I.tf_b = upload(t.b);
      I.tf_points = tf.points;
      I.tf_reference = tf.reference_distance;
      I.tf_size = scene.quality.tf_table_size;
    }
    P.tf_size = I.tf_size;
    cl::Buffer& lv = I.light.at_least(ctx, lv_bytes);
    cl::Buffer& lcounts = I.light_counts.at_least(ctx, texels * 4);
    cl::Buffer& out = I.image.at_least(ctx, pixels * 16);
    cl::Buffer& ecounts = I.eye_counts.at_least(ctx, pixels * 4);
    const float w0 = float(grid.w0), dw = float(grid.dw), step = float(scene.quality.slice_spacing);
    const cl_int depth = grid.depth;

    I.sweep.setArg(1, w0);
    I.sweep.setArg(2, dw);
    I.sweep.setArg(3, depth);
    I.sweep.setArg(4, I.voxels);
    I.sweep.setArg(5, I.tf_sigma);
    I.sweep.setArg(6, lv);
    I.sweep.setArg(7, lcounts);
    const int vw = I.vector_width;
    if (vw == 1) {
      I.sweep.setArg(0, sizeof(FrameParams), &P);
      I.cast.setArg(0, sizeof(FrameParams), &P);
    } else {  // lightvolume_vec.cl reads the parameters from a __constant buffer
      cl::Buffer& params = I.params.at_least(ctx, sizeof(FrameParams));
      q.enqueueWriteBuffer(params, CL_TRUE, 0, sizeof(FrameParams), &P);
      I.sweep.setArg(0, params);
      I.cast.setArg(0, params);
    }
    I.cast.setArg(1, step);
    I.cast.setArg(2, w0);
    I.cast.setArg(3, dw);
    I.cast.setArg(4, depth);
    I.cast.setArg(5, I.voxels);
    I.cast.setArg(6, I.tf_sigma);
    I.cast.setArg(7, I.tf_r);
    I.cast.setArg(8, I.tf_g);
    I.cast.setArg(9, I.tf_b);
    I.cast.setArg(10, lv);
    I.cast.setArg(11, out);
    I.cast.setArg(12, ecounts);
    const int lx = I.options.local_x, ly = I.options.local_y;
    cl::Event sweep_done, cast_done;
    // A work-item of vw lanes covers vw pixels (texels): keep the work-group's pixel width.
    const int lanes_x = std::max(1, lx / vw);
    q.enqueueNDRangeKernel(I.sweep, cl::NullRange,
                           cl::NDRange(round_up((g.res_u + vw - 1) / vw, lanes_x), round_up(g.res_v, ly)),
                           cl::NDRange(lanes_x, ly), nullptr, &sweep_done);
    q.enqueueNDRangeKernel(I.cast, cl::NullRange,
                           cl::NDRange(round_up((W + vw - 1) / vw, lanes_x), round_up(H, ly)),
                           cl::NDRange(lanes_x, ly), nullptr, &cast_done);
    q.enqueueReadBuffer(out, CL_TRUE, 0, pixels * 16, image.rgba.data());
    sweep_ms = event_span_ms(sweep_done, sweep_done);
    cast_ms = event_span_ms(cast_done, cast_done);
    light_samples = sum_counts(q, lcounts, texels);
    eye_samples = sum_counts(q, ecounts, pixels);
  } catch (const cl::Error& e) {
    throw Error("lightvolume render failed on " + info.name + ": " + cl_error_text(e));
  }
  const double frame_ms = ms_between(t0, Clock::now());
  if (stats)
    *stats = {{"method", "lightvolume"},
              {"device", info.name},
              {"ranks", 1},
              {"vector_width", I.vector_width},
              {"step", scene.quality.slice_spacing},
              {"light_volume", {{"resolution", {g.res_u, g.res_v, grid.depth}},
                                {"texel", {g.du, g.dv}},
                                {"depth_spacing", grid.dw},
                                {"bytes", lv_bytes}}},
              {"device_bytes", device_bytes},
              {"device_ms_light_sweep", sweep_ms},
              {"device_ms_ray_cast", cast_ms},
              {"light_samples", light_samples},
              {"eye_samples", eye_samples},
              {"samples", light_samples + eye_samples},
              {"wall_ms", {{"frame", frame_ms}}}};
  return image;
}

}  // namespace dtvr
