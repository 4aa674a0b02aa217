#include "host/slicing/pass_results.h"

namespace dtvr {

void PassStats::add(const PassStats& o) {
  eye_ms += o.eye_ms;
  light_ms += o.light_ms;
  other_ms += o.other_ms;
  spread_ms += o.spread_ms;
  slices += o.slices;
  eye_samples += o.eye_samples;
  light_samples += o.light_samples;
  eye_work_items += o.eye_work_items;
  light_work_items += o.light_work_items;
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

nlohmann::json pass_stats_json(const PassStats& s) {
  return {{"device_ms_eye", s.eye_ms},   {"device_ms_light", s.light_ms},
          {"device_ms_other", s.other_ms}, {"device_ms_spread", s.spread_ms}, {"slices", s.slices},
          {"eye_samples", s.eye_samples}, {"light_samples", s.light_samples},
          {"eye_work_items", s.eye_work_items}, {"light_work_items", s.light_work_items}};
}

}  // namespace dtvr
