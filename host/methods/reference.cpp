// The reference integrator of SPEC §2 (see reference.h): midpoint-rule quadrature of
//   C = integral sigma * rgb * E * exp(-integral sigma) dt,  A = 1 - exp(-integral sigma dt),
//   E(p) = color * (ambient + (1 - ambient) * T_light(p)),
// with sampling per SPEC §1 (Volume::sample, Volume::to_tf_coordinate) and rays per
// SPEC §3 (eye_ray, clip_ray_to_box). Within a segment of length h the medium is taken
// as constant, so the segment's transmittance is exp(-sigma h) and its emission
// (1 - exp(-sigma h)) * rgb * E: exact for constant media (no step-size error at all
// in a homogeneous box), second order in h for smooth ones.
#include "host/methods/reference.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "host/core/error.h"

namespace dtvr {

namespace {

// What every ray of one render shares, computed once (no per-sample work or allocation).
struct RayContext {
  const Volume* volume = nullptr;
  const TransferFunction* tf = nullptr;
  glm::dvec3 box_lo{0.0}, box_hi{0.0};
  glm::dvec3 light_dir{0.0, 0.0, 1.0};  // unit
  glm::dvec3 light_color{1.0};
  double ambient = 0.0;
  double eye_step = 0.0, light_step = 0.0;
  const ScatteredLightField* scattered = nullptr;  // SPEC §2b on: S_c at any point
};

double default_step(const Volume& volume) {
  const glm::dvec3 s = volume.spacing;
  return 0.25 * std::min(s.x, std::min(s.y, s.z));
}

void check_volume(const Volume& volume) {
  if (volume.dims.x <= 0 || volume.dims.y <= 0 || volume.dims.z <= 0)
    throw Error("reference: volume has no voxels");
  if (volume.bytes.size() != volume.voxel_count() * voxel_type_size(volume.type))
    throw Error("reference: volume data size disagrees with its dims and type");
  if (!(volume.spacing.x > 0 && volume.spacing.y > 0 && volume.spacing.z > 0))
    throw Error("reference: volume spacing must be positive");
}

RayContext make_context(const Scene& scene, const Volume& volume, const ReferenceOptions& opt) {
  check_volume(volume);
  RayContext c;
  c.volume = &volume;
  c.tf = &scene.transfer_function;
  c.box_hi = volume.extent() * 0.5;
  c.box_lo = -c.box_hi;
  const double len = glm::length(scene.light.direction);
  if (!(len > 0.0)) throw Error("light.direction: must not be the zero vector");
  c.light_dir = scene.light.direction / len;
  c.light_color = scene.light.color;
  c.ambient = scene.light.ambient;
  c.eye_step = opt.eye_step > 0.0 ? opt.eye_step : default_step(volume);
  c.light_step = opt.light_step > 0.0 ? opt.light_step : default_step(volume);
  return c;
}

// Equal segments of at most `step` covering [t0, t1]; returns their count and length.
inline int segments(double t0, double t1, double step, double& h) {
  const double len = t1 - t0;
  const int n = std::max(1, int(std::ceil(len / step)));
  h = len / n;
  return n;
}

double transmittance_to_light(const RayContext& c, const glm::dvec3& p) {
  Ray shadow{p, c.light_dir};
  double t0, t1;
  if (!clip_ray_to_box(shadow, c.box_lo, c.box_hi, t0, t1) || !(t1 > t0)) return 1.0;
  double h;
  const int m = segments(t0, t1, c.light_step, h);
  double tau = 0.0;  // optical depth; one exp at the end instead of one per segment
  for (int i = 0; i < m; ++i) {
    const glm::dvec3 q = p + (t0 + (i + 0.5) * h) * c.light_dir;
    tau += c.tf->sigma(c.volume->to_tf_coordinate(c.volume->sample(q)));
  }
  return std::exp(-tau * h);
}

glm::dvec4 integrate(const RayContext& c, const Ray& ray) {
  double t0, t1;
  if (!clip_ray_to_box(ray, c.box_lo, c.box_hi, t0, t1) || !(t1 > t0)) return glm::dvec4(0.0);
  // Steps are world distances, so measure t in units of |direction|.
  const double dlen = glm::length(ray.direction);
  double h;
  const int n = segments(t0 * dlen, t1 * dlen, c.eye_step, h);
  const double ht = h / dlen;  // segment length in t
  const bool shadows = c.ambient != 1.0;
  double T = 1.0;
  glm::dvec3 C(0.0);
  for (int i = 0; i < n; ++i) {
    const glm::dvec3 p = ray.origin + (t0 + (i + 0.5) * ht) * ray.direction;
    const double x = c.volume->to_tf_coordinate(c.volume->sample(p));
    const glm::dvec4 rgba = c.tf->evaluate(x);
    // Same value as tf.sigma(x), without evaluating the TF a second time.
    const double sigma = TransferFunction::sigma_from_opacity(rgba.a, c.tf->reference_distance);
    if (sigma <= 0.0) continue;  // empty segment: no emission, no attenuation, no shadow ray
    const double seg_t = std::exp(-sigma * h);
    const double tl = shadows ? transmittance_to_light(c, p) : 1.0;
    const glm::dvec3 light = c.scattered && shadows ? glm::dvec3(tl) + c.scattered->at(p) : glm::dvec3(tl);
    const glm::dvec3 E = c.light_color * (c.ambient + (1.0 - c.ambient) * light);
    C += T * (1.0 - seg_t) * glm::dvec3(rgba) * E;
    T *= seg_t;
  }
  return glm::dvec4(C, 1.0 - T);
}

}  // namespace

double light_transmittance(const Scene& scene, const Volume& volume, const glm::dvec3& p,
                           double light_step) {
  ReferenceOptions opt;
  opt.light_step = light_step;
  return transmittance_to_light(make_context(scene, volume, opt), p);
}

// The scattered light of SPEC §2b when the scene turns it on and it can matter (ambient
// 1 lights every sample fully, whatever reaches it).
static std::unique_ptr<ScatteredLightField> scattered_field(const Scene& scene, const Volume& volume,
                                                     const ReferenceOptions& opt) {
  if (!scene.light.scattering.on() || scene.light.ambient == 1.0) return nullptr;
  return std::make_unique<ScatteredLightField>(scene, volume, opt.scattering);
}

glm::dvec4 integrate_ray(const Scene& scene, const Volume& volume, const Ray& ray,
                         const ReferenceOptions& opt) {
  RayContext ctx = make_context(scene, volume, opt);
  const auto field = scattered_field(scene, volume, opt);
  ctx.scattered = field.get();
  return integrate(ctx, ray);
}

Image render_reference(const Scene& scene, const Volume& volume, const ReferenceOptions& opt) {
  const int W = scene.image.width, H = scene.image.height;
  if (W <= 0 || H <= 0) throw Error("image: width and height must be positive");
  RayContext ctx = make_context(scene, volume, opt);
  const auto field = scattered_field(scene, volume, opt);
  ctx.scattered = field.get();
  const CameraBasis basis = make_camera_basis(scene.camera, W, H);
  Image image(W, H);

  int threads = opt.threads > 0 ? opt.threads : int(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, H));
  // Rows are handed out one at a time: cost per row varies a lot (empty rows are free).
  std::atomic<int> next_row{0};
  std::mutex report;  // serialises on_rows
  int rows_done = 0;
  auto work = [&]() {
    for (int y; (y = next_row.fetch_add(1)) < H;) {
      for (int x = 0; x < W; ++x) {
        const glm::dvec4 v = integrate(ctx, eye_ray(scene.camera, basis, W, H, x, y));
        float* px = image.pixel(x, y);
        for (int ch = 0; ch < 4; ++ch) px[ch] = float(v[ch]);
      }
      if (opt.on_rows) {
        const std::lock_guard<std::mutex> lock(report);
        opt.on_rows(++rows_done, H);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  return image;
}

ReferenceError image_difference(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size())
    throw Error("image_difference: images differ in size");
  ReferenceError e;
  if (a.rgba.empty()) return e;
  double sum = 0.0;
  for (size_t i = 0; i < a.rgba.size(); ++i) {
    const double d = std::abs(double(a.rgba[i]) - double(b.rgba[i]));
    sum += d * d;
    e.max_abs = std::max(e.max_abs, d);
  }
  e.rms = std::sqrt(sum / double(a.rgba.size()));
  return e;
}

}  // namespace dtvr
