#include "bench/sim/kernel_model.h"

#include <cstdlib>
#include <string>

#include <simgrid/s4u/Host.hpp>
#include <simgrid/s4u/NetZone.hpp>
#include <smpi/smpi.h>

#include "host/core/error.h"
#include "host/slicing/sweep_plan.h"

namespace dtvr {

void KernelWork::add(const KernelWork& o) {
  eye_items += o.eye_items;
  light_items += o.light_items;
  launches += o.launches;
}

Rect framelet_rect(const FrameSetup& f, const Brick& brick) {
  return screen_rect(f.scene->camera, f.camera, f.scene->image.width, f.scene->image.height,
                     box_corners(brick.box));
}

Rect shadow_map_rect(const FrameSetup& f, const Brick& brick, const ShadowMapSend& send) {
  return intersect(light_rect(f.light, box_corners(brick.box)), send.region);
}

// Work-items and launches of the sweep over `regions`, as BrickRenderer::sweep counts them.
static KernelWork sweep_work(const FrameSetup& f, const SweepRegions& regions) {
  KernelWork w;
  for (const SliceLaunch& l : plan_sweep(f, regions)) {
    if (!l.eye.empty()) {
      w.eye_items += uint64_t(l.eye.w) * uint64_t(l.eye.h);
      ++w.launches;
    }
    if (!l.light.empty()) {
      w.light_items += uint64_t(l.light.w) * uint64_t(l.light.h);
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
  for (const ShadowMapSend& send : sends) s.lrect = unite(s.lrect, shadow_map_rect(f, brick, send));
  if (s.lrect.empty()) return KernelWork{};
  return sweep_work(f, s);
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

double DeviceModel::seconds(const KernelWork& w) const {
  return double(w.eye_items) / eye_items_per_s + double(w.light_items) / light_items_per_s +
         double(w.launches) * launch_s;
}

// A positive number from the property `name` of this rank's host, else of the zone that
// holds it (a <cluster> gives its properties to its zone, not to each host).
static double host_number(const char* name) {
  const simgrid::s4u::Host* host = simgrid::s4u::Host::current();
  const char* text = host->get_property(name);
  if (!text) text = host->get_englobing_zone()->get_property(name);
  if (!text) throw Error("platform: host " + host->get_name() + " (and its zone) has no property " + name);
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
  return m;
}

void run_on_device(double seconds) {
  if (seconds > 0) smpi_execute_flops(seconds * simgrid::s4u::Host::current()->get_speed());
}

}  // namespace dtvr
