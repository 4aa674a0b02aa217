// What the per-brick passes produce: shadow-map planes (pass 1), framelets (pass 2) and
// their device-time statistics, and the one host-side composite of a framelet.
#pragma once
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/core/image.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

// A float plane over a rectangle of the image or of the light grid.
// A shadow map with translucency (SPEC §2b, spread 0) also says what the brick does to
// scattered light along each light ray: with T the map's transmittance and b_c
// (`generated`) the light it scatters into channel c from unit direct light, light
// entering as (T_in, S_in) leaves as (T T_in, T^k_c S_in + b_c T_in): a linear map, so
// the maps of the bricks along a ray compose in their order along the light.
struct Plane {
  Rect rect;
  std::vector<float> values;        // rect.w * rect.h, row-major
  std::vector<float> generated[3];  // b_r, b_g, b_b; empty without translucency
};

// The light entering a receiver's light buffer over `rect` from the maps of the bricks
// before it, `incoming` in their order along the light (T from 1, S from 0); with
// `k` the scattered light's attenuations. Fills `T` and, when `scattered` is not null,
// scattered[0..2].
void compose_maps(const std::vector<Plane>& incoming, const Rect& rect, const glm::dvec3& k,
                  std::vector<float>& T, std::vector<float>* scattered);

// A brick's framelet: premultiplied RGBA planes over `rect` of the image.
struct Framelet {
  Rect rect;
  std::vector<float> r, g, b, a;
};

struct PassStats {
  double eye_ms = 0, light_ms = 0, other_ms = 0;  // device time from profiling events
  double spread_ms = 0;  // translucency's spread steps (kernels/slice.cl spread_block)
  int slices = 0;
  // Sweeps through the brick (one per pass-1 sweep, however many maps it makes, and
  // one per pass 2) and the light kernel's launches in them.
  int sweeps = 0, light_launches = 0;
  uint64_t eye_samples = 0, light_samples = 0;  // with count_samples only
  uint64_t eye_work_items = 0, light_work_items = 0;
  void add(const PassStats& o);
};

// Composites framelet `f` behind what `image` holds ("under", premultiplied).
void composite_under(Image& image, const Framelet& f);
// The framelet's pixels as interleaved RGBA, row after row: what composite_under puts on
// a transparent image, bit for bit (0 + v, so a -0 becomes +0 there too).
std::vector<float> interleave_rgba(const Framelet& f);
// The --stats fields of one pass.
nlohmann::json pass_stats_json(const PassStats& s);

}  // namespace dtvr
