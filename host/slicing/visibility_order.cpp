#include "host/slicing/visibility_order.h"

#include <algorithm>
#include <numeric>

namespace dtvr {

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

}  // namespace dtvr
