#include "host/methods/render.h"

#include <algorithm>
#include <chrono>
#include <numeric>

#include "host/core/error.h"
#include "host/methods/lightvolume_renderer.h"
#include "host/methods/reference.h"

namespace dtvr {

Method parse_method(const std::string& name) {
  if (name == "slicing") return Method::Slicing;
  if (name == "reference") return Method::Reference;
  if (name == "lightvolume") return Method::LightVolume;
  throw Error("--method: expected slicing, lightvolume or reference, got \"" + name + "\"");
}

LightVolumeOptions light_volume_options(const RenderOptions& opt) {
  LightVolumeOptions lo;
  lo.devices = opt.distributed.devices;
  lo.resolution = opt.light_volume_resolution;
  lo.vector_width = opt.distributed.brick.vector_width;  // --vector-width (0: tuned)
  if (opt.distributed.brick.local_x > 0 && opt.distributed.brick.local_y > 0) {  // --local-size
    lo.local_x = opt.distributed.brick.local_x;
    lo.local_y = opt.distributed.brick.local_y;
  }
  return lo;
}

static double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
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
    LightVolumeRenderer renderer(volume, light_volume_options(opt));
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
  ro.on_rows = opt.progress;
  RenderResult result;
  result.image = render_reference(scene, volume, ro);
  result.stats = {{"method", "reference"}, {"eye_step", ro.eye_step}, {"light_step", ro.light_step},
                  {"wall_ms", {{"frame", ms_since(t0)}}}};
  return result;
}

}  // namespace dtvr
