#include "renderer.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <numeric>

#include "error.h"
#include "reference.h"

namespace dtvr {

Method parse_method(const std::string& name) {
  if (name == "slicing") return Method::Slicing;
  if (name == "reference") return Method::Reference;
  throw Error("--method: expected slicing or reference, got \"" + name + "\"");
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

static nlohmann::json pass_json(const PassStats& s) {
  return {{"device_ms_eye", s.eye_ms},   {"device_ms_light", s.light_ms},
          {"device_ms_other", s.other_ms}, {"slices", s.slices},
          {"eye_samples", s.eye_samples}, {"light_samples", s.light_samples},
          {"eye_work_items", s.eye_work_items}, {"light_work_items", s.light_work_items}};
}

static RenderResult render_slicing(const Scene& scene, const Volume& volume, const RenderOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  RenderResult result;
  const std::vector<DeviceInfo> infos = select_devices(opt.devices);
  std::vector<std::unique_ptr<ClDevice>> devices;
  for (const DeviceInfo& info : infos) devices.push_back(std::make_unique<ClDevice>(info));

  const FrameSetup frame = make_frame_setup(scene, volume);
  const std::vector<Brick> bricks = make_bricks(volume, scene.distribution.bricks);
  const TransferTable table = make_transfer_table(scene.transfer_function, scene.quality.tf_table_size);
  std::vector<std::unique_ptr<BrickRenderer>> renderers;
  for (const Brick& b : bricks) {
    renderers.push_back(std::make_unique<BrickRenderer>(*devices[b.id % devices.size()], volume, b, opt.brick));
    renderers.back()->set_transfer_table(table);
  }
  const double setup_ms = ms_since(t0);

  // Pass 1: every brick's own transparency map (only needed with several bricks).
  const auto t1 = std::chrono::steady_clock::now();
  PassStats shadow_stats, render_stats;
  std::vector<Plane> maps(bricks.size());
  if (bricks.size() > 1)
    for (size_t i = 0; i < bricks.size(); ++i) maps[i] = renderers[i]->shadow_map(frame, shadow_stats);
  const double shadow_ms = ms_since(t1);

  // Pass 2: each brick starts from the maps of the bricks before it along the light.
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<Framelet> framelets(bricks.size());
  for (size_t i = 0; i < bricks.size(); ++i) {
    std::vector<Plane> incoming;
    for (size_t j = 0; j < bricks.size(); ++j)
      if (precedes_along(bricks[j], bricks[i], frame.slices.light_dir)) incoming.push_back(maps[j]);
    framelets[i] = renderers[i]->render(frame, incoming, render_stats);
  }
  const double render_ms = ms_since(t2);

  // Pass 3: framelets front to back.
  const auto t3 = std::chrono::steady_clock::now();
  result.image = Image(scene.image.width, scene.image.height);
  for (int i : eye_order(bricks, frame)) composite_under(result.image, framelets[i]);
  const double composite_ms = ms_since(t3);

  nlohmann::json devs = nlohmann::json::array();
  for (const DeviceInfo& d : infos) devs.push_back(d.name);
  result.stats = {{"method", "slicing"},
                  {"devices", devs},
                  {"device", infos.front().name},
                  {"bricks", bricks.size()},
                  {"slices", frame.slices.count},
                  {"slice_spacing", frame.slices.spacing},
                  {"front_to_back", frame.slices.front_to_back},
                  {"light_resolution", scene.quality.light_resolution},
                  {"samples_counted", opt.brick.count_samples},
                  {"samples", render_stats.eye_samples + render_stats.light_samples + shadow_stats.light_samples},
                  {"wall_ms", {{"setup", setup_ms}, {"shadow_pass", shadow_ms}, {"render_pass", render_ms},
                               {"composite_pass", composite_ms}, {"frame", shadow_ms + render_ms + composite_ms}}},
                  {"shadow_pass", pass_json(shadow_stats)},
                  {"render_pass", pass_json(render_stats)}};
  return result;
}

RenderResult render(const Scene& scene, const Volume& volume, const RenderOptions& opt) {
  if (opt.method == Method::Slicing) return render_slicing(scene, volume, opt);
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
