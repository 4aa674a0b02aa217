// The serial reference of ordered compositing, written out independently of
// compose_pixels(): C = sum_p C_p * prod_{q<p} (1 - A_q), front to back. Shared by the
// in-process compositing tests and the MPI compositing test program.
#pragma once
#include <vector>

#include "host/core/image.h"

namespace dtvr::testing {

// layers[r] is rank r's layer; order[r] its position in the front-to-back order.
inline Image serial_composite(const std::vector<Image>& layers, const std::vector<int>& order) {
  std::vector<int> rank_at(order.size());
  for (size_t r = 0; r < order.size(); ++r) rank_at[order[r]] = int(r);
  Image out(layers[0].width, layers[0].height);
  for (size_t i = 0; i < out.rgba.size(); i += 4) {
    double transmit = 1.0, c[4] = {0, 0, 0, 0};
    for (int r : rank_at) {
      for (int k = 0; k < 4; ++k) c[k] += transmit * layers[r].rgba[i + k];
      transmit *= 1.0 - layers[r].rgba[i + 3];
    }
    for (int k = 0; k < 4; ++k) out.rgba[i + k] = float(c[k]);
  }
  return out;
}

}  // namespace dtvr::testing
