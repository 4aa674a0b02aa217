#include "bench/sim/kernel_model.h"

#include <cstdlib>
#include <string>

#include <simgrid/s4u/Host.hpp>
#include <simgrid/s4u/NetZone.hpp>
#include <smpi/smpi.h>

#include "host/core/error.h"
#include "bench/sim/slice_samples.h"
#include "host/slicing/sweep_plan.h"

namespace dtvr {

void KernelWork::add(const KernelWork& o) {
  eye_items += o.eye_items;
  light_items += o.light_items;
  eye_samples += o.eye_samples;
  light_samples += o.light_samples;
  launches += o.launches;
}

Rect framelet_rect(const FrameSetup& f, const Brick& brick) {
  return screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height,
                     box_corners(brick.box));
}

Rect shadow_map_rect(const FrameSetup& f, const Brick& brick, const ShadowMapSend& send) {
  return intersect(light_rect(f.light, box_corners(brick.box)), send.region);
}

// Work-items, samples and launches of the sweep over `regions`, as BrickRenderer::sweep
// counts them (pass 1's light samples: shadow_maps_work).
static KernelWork sweep_work(const FrameSetup& f, const SweepRegions& regions) {
  KernelWork w;
  for (const SliceLaunch& l : plan_sweep(f, regions)) {
    if (!l.eye.empty()) {
      w.eye_items += uint64_t(l.eye.w) * uint64_t(l.eye.h);
      w.eye_samples += eye_samples(f, regions.eye, l.position, l.eye);
      ++w.launches;
    }
    if (!l.light.empty()) {
      w.light_items += uint64_t(l.light.w) * uint64_t(l.light.h);
      if (regions.eye_pass) w.light_samples += light_samples(f, regions.light, l.position, {l.light});
      ++w.launches;
    }
  }
  return w;
}

KernelWork shadow_maps_work(const FrameSetup& f, const Brick& brick, const std::vector<ShadowMapSend>& sends) {
  SweepRegions s;
  s.eye_pass = false;
  s.eye = brick.box;
  s.light = brick.box;
  std::vector<Rect> maps;
  std::vector<Box> receivers;
  for (const ShadowMapSend& send : sends) {
    maps.push_back(shadow_map_rect(f, brick, send));
    receivers.push_back(send.exclude);
    s.lrect = unite(s.lrect, maps.back());
  }
  if (s.lrect.empty()) return KernelWork{};
  KernelWork w = sweep_work(f, s);
  w.light_samples = shadow_samples(f, brick.box, maps, receivers);
  return w;
}

KernelWork render_work(const FrameSetup& f, const Brick& brick) {
  SweepRegions s;
  s.eye_pass = true;
  s.eye = brick.box;
  s.light = brick_light_box(brick, f);
  s.frame = framelet_rect(f, brick);
  s.lrect = brick_light_rect(brick, f);
  if (s.frame.empty() || s.lrect.empty()) return KernelWork{};
  return sweep_work(f, s);
}

static double per(uint64_t n, double per_s) { return per_s > 0 ? double(n) / per_s : 0.0; }

double DeviceModel::seconds(const KernelWork& w) const {
  return per(w.eye_items, eye_items_per_s) + per(w.light_items, light_items_per_s) +
         per(w.eye_samples, eye_samples_per_s) + per(w.light_samples, light_samples_per_s) +
         double(w.launches) * launch_s;
}

// The text of property `name` of this rank's host, else of the zone that holds it (a
// <cluster> gives its properties to its zone, not to each host); null when neither has it.
static const char* host_property(const char* name) {
  const simgrid::s4u::Host* host = simgrid::s4u::Host::current();
  const char* text = host->get_property(name);
  return text ? text : host->get_englobing_zone()->get_property(name);
}

// A positive number from host_property(name); 0 when it is absent and optional.
static double host_number(const char* name, bool optional = false) {
  const char* text = host_property(name);
  if (!text && optional) return 0;
  if (!text)
    throw Error("platform: host " + simgrid::s4u::Host::current()->get_name() + " (and its zone) has no property " + name);
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*end != '\0' || !(v > 0)) throw Error(std::string("platform: property ") + name + " = \"" + text + "\" is not a positive number");
  return v;
}

DeviceModel this_host_device_model() {
  DeviceModel m;
  m.eye_items_per_s = host_number("dtvr/eye-items-per-s");
  m.light_items_per_s = host_number("dtvr/light-items-per-s");
  m.launch_s = 1e-6 * host_number("dtvr/launch-us");
  m.eye_samples_per_s = host_number("dtvr/eye-samples-per-s", true);
  m.light_samples_per_s = host_number("dtvr/light-samples-per-s", true);
  return m;
}

void run_on_device(double seconds) {
  if (seconds > 0) smpi_execute_flops(seconds * simgrid::s4u::Host::current()->get_speed());
}

}  // namespace dtvr
