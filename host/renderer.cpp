#include "renderer.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "error.h"
#include "lightvolume_renderer.h"
#include "reference.h"

namespace dtvr {

Method parse_method(const std::string& name) {
  if (name == "slicing") return Method::Slicing;
  if (name == "reference") return Method::Reference;
  if (name == "lightvolume") return Method::LightVolume;
  throw Error("--method: expected slicing, lightvolume or reference, got \"" + name + "\"");
}

std::vector<int> eye_order(const std::vector<Brick>& bricks, const FrameSetup& f) {
  glm::dvec3 eye = f.scene->camera.eye;
  if (!f.camera.perspective)  // the eye plane's rays all run along f: put the eye far behind
    eye = -f.camera.forward * (1e3 * glm::length(f.volume_box.hi - f.volume_box.lo) +
                               glm::length(f.scene->camera.eye));
  std::vector<int> order(bricks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return visibility_key(bricks[a], eye) < visibility_key(bricks[b], eye);
  });
  return order;
}

void composite_under(Image& image, const Framelet& f) {
  for (int j = 0; j < f.rect.h; ++j)
    for (int i = 0; i < f.rect.w; ++i) {
      const size_t s = size_t(j) * f.rect.w + i;
      float* p = image.pixel(f.rect.x0 + i, f.rect.y0 + j);
      const float rest = 1.0f - p[3];
      p[0] += rest * f.r[s];
      p[1] += rest * f.g[s];
      p[2] += rest * f.b[s];
      p[3] += rest * f.a[s];
    }
}

static double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json pass_stats_json(const PassStats& s) {
  return {{"device_ms_eye", s.eye_ms},   {"device_ms_light", s.light_ms},
          {"device_ms_other", s.other_ms}, {"slices", s.slices},
          {"eye_samples", s.eye_samples}, {"light_samples", s.light_samples},
          {"eye_work_items", s.eye_work_items}, {"light_work_items", s.light_work_items}};
}

RenderResult render(const Scene& scene, const Volume& volume, const RenderOptions& opt) {
  if (opt.method == Method::Slicing) {
    const auto t0 = std::chrono::steady_clock::now();
    DistributedRenderer renderer(opt.ranks, volume, scene.distribution.bricks, opt.distributed);
    const double setup_ms = ms_since(t0);
    RenderResult result;
    result.image = renderer.render(scene, &result.stats);
    result.stats["wall_ms"]["setup"] = setup_ms;
    return result;
  }
  if (opt.method == Method::LightVolume) {
    // One device in one process: the light volume spans the whole volume, so there is
    // nothing to distribute; several ranks are refused rather than rendering N copies.
    if (opt.ranks && opt.ranks->size() > 1)
      throw Error("--method lightvolume runs in one process only (got " + std::to_string(opt.ranks->size()) +
                  " MPI ranks)");
    const auto t0 = std::chrono::steady_clock::now();
    LightVolumeOptions lo;
    lo.devices = opt.distributed.devices;
    lo.resolution = opt.light_volume_resolution;
    lo.vector_width = opt.distributed.brick.vector_width;  // --vector-width (0: tuned)
    if (opt.distributed.brick.local_x > 0 && opt.distributed.brick.local_y > 0) {  // --local-size
      lo.local_x = opt.distributed.brick.local_x;
      lo.local_y = opt.distributed.brick.local_y;
    }
    LightVolumeRenderer renderer(volume, lo);
    const double setup_ms = ms_since(t0);
    RenderResult result;
    result.image = renderer.render(scene, &result.stats);
    result.stats["wall_ms"]["setup"] = setup_ms;
    return result;
  }
  const auto t0 = std::chrono::steady_clock::now();
  ReferenceOptions ro;
  ro.eye_step = opt.reference_eye_step;
  ro.light_step = opt.reference_light_step;
  RenderResult result;
  result.image = render_reference(scene, volume, ro);
  result.stats = {{"method", "reference"}, {"eye_step", ro.eye_step}, {"light_step", ro.light_step},
                  {"wall_ms", {{"frame", ms_since(t0)}}}};
  return result;
}

}  // namespace dtvr
