#include "bench/composite_layers.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "comm/compose_backend.h"

namespace dtvr::bench {

PixelRect layer_rect(const CompositeLayout& layout, int rank) {
  const double vx0 = 0.5 * (1.0 - layout.coverage) * layout.width;
  const double vy0 = 0.5 * (1.0 - layout.coverage) * layout.height;
  const double slab = layout.coverage * layout.width / layout.ranks;
  const double grow = layout.overlap * slab;
  auto clamp = [](double v, int hi) { return std::clamp(int(v), 0, hi); };
  PixelRect r;
  r.x0 = clamp(vx0 + rank * slab - grow, layout.width);
  r.x1 = clamp(vx0 + (rank + 1) * slab + grow, layout.width);
  r.y0 = clamp(vy0, layout.height);
  r.y1 = clamp(vy0 + layout.coverage * layout.height, layout.height);
  return r;
}

Image make_layer(const CompositeLayout& layout, int rank) {
  Image im(layout.width, layout.height);
  const PixelRect r = layer_rect(layout, rank);
  std::mt19937 rng(4242u + 131u * uint32_t(rank));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      if (u(rng) < 0.1f) continue;
      const float a = 0.05f + 0.9f * u(rng);
      float* p = im.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = a * u(rng);
      p[3] = a;
    }
  return im;
}

std::vector<int> visibility_positions(int ranks) {
  std::vector<int> positions(ranks);
  std::iota(positions.begin(), positions.end(), 0);
  std::mt19937 rng(99u + uint32_t(ranks));
  std::shuffle(positions.begin(), positions.end(), rng);
  return positions;
}

Image reference_composite(const CompositeLayout& layout) {
  const std::vector<int> position = visibility_positions(layout.ranks);
  std::vector<int> rank_at(layout.ranks);
  for (int r = 0; r < layout.ranks; ++r) rank_at[position[r]] = r;
  Image out = make_layer(layout, rank_at[0]);
  for (int p = 1; p < layout.ranks; ++p) {
    const Image behind = make_layer(layout, rank_at[p]);
    compose_pixels(out.rgba.data(), behind.rgba.data(), size_t(out.width) * out.height, false);
  }
  return out;
}

}  // namespace dtvr::bench
