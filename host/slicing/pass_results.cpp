#include "host/slicing/pass_results.h"

#include <cmath>

namespace dtvr {

void PassStats::add(const PassStats& o) {
  eye_ms += o.eye_ms;
  light_ms += o.light_ms;
  other_ms += o.other_ms;
  spread_ms += o.spread_ms;
  slices += o.slices;
  sweeps += o.sweeps;
  light_launches += o.light_launches;
  eye_samples += o.eye_samples;
  light_samples += o.light_samples;
  eye_work_items += o.eye_work_items;
  light_work_items += o.light_work_items;
}

void compose_maps(const std::vector<Plane>& incoming, const Rect& rect, const glm::dvec3& k,
                  std::vector<float>& T, std::vector<float>* scattered) {
  const size_t n = size_t(rect.w) * rect.h;
  T.assign(n, 1.0f);
  if (scattered)
    for (int c = 0; c < 3; ++c) scattered[c].assign(n, 0.0f);
  for (const Plane& m : incoming) {
    const Rect r = intersect(m.rect, rect);
    const bool with_s = scattered && !m.generated[0].empty();
    for (int j = 0; j < r.h; ++j)
      for (int i = 0; i < r.w; ++i) {
        const size_t from = size_t(r.y0 - m.rect.y0 + j) * m.rect.w + (r.x0 - m.rect.x0 + i);
        const size_t to = size_t(r.y0 - rect.y0 + j) * rect.w + (r.x0 - rect.x0 + i);
        const float t = m.values[from];
        if (with_s)
          for (int c = 0; c < 3; ++c)
            scattered[c][to] = std::pow(t, float(k[c])) * scattered[c][to] + m.generated[c][from] * T[to];
        T[to] *= t;
      }
  }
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

std::vector<float> interleave_rgba(const Framelet& f) {
  const size_t n = f.rect.empty() ? 0 : size_t(f.rect.w) * size_t(f.rect.h);
  std::vector<float> out(n * 4);
  for (size_t s = 0; s < n; ++s) {
    out[4 * s + 0] = 0.0f + f.r[s];
    out[4 * s + 1] = 0.0f + f.g[s];
    out[4 * s + 2] = 0.0f + f.b[s];
    out[4 * s + 3] = 0.0f + f.a[s];
  }
  return out;
}

nlohmann::json pass_stats_json(const PassStats& s) {
  return {{"device_ms_eye", s.eye_ms},   {"device_ms_light", s.light_ms},
          {"device_ms_other", s.other_ms}, {"device_ms_spread", s.spread_ms}, {"slices", s.slices},
          {"sweeps", s.sweeps}, {"light_launches", s.light_launches},
          {"eye_samples", s.eye_samples}, {"light_samples", s.light_samples},
          {"eye_work_items", s.eye_work_items}, {"light_work_items", s.light_work_items}};
}

}  // namespace dtvr
