#include "host/slicing/frame_plan.h"

#include <algorithm>
#include <numeric>

#include "host/core/transfer_function.h"

namespace dtvr {

std::vector<char> visible_bricks(const std::vector<Brick>& bricks, const Volume& volume,
                                 const TransferFunction& tf, int table_size) {
  std::vector<char> visible(bricks.size());
  for (size_t b = 0; b < bricks.size(); ++b) visible[b] = brick_visible(bricks[b], volume, tf, table_size);
  return visible;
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

namespace {

// Brick a sends its map to brick b when some light ray passes through a and then into
// b's light box (the region b's light buffer must be right for), within b's light rect.
void link_shadow_maps(const FrameSetup& frame, const std::vector<Brick>& bricks, FramePlan& plan) {
  // Each brick sweeps the light from the volume's start itself: nothing to send.
  if (frame.light_from_volume_start) return;
  const int n = int(bricks.size());
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      BrickPlan &from = plan.bricks[a], &to = plan.bricks[b];
      if (a == b || !from.visible || !to.visible) continue;
      if (!ray_can_pass(bricks[a].box, to.light_box, frame.slices.light_dir)) continue;
      if (intersect(from.light_rect, to.light_rect).empty()) continue;
      from.sends.push_back(ShadowMapSend{b, to.light_rect, to.light_box});
      to.senders.push_back(a);
    }
}

// Pass 3's order and group: the visible bricks front to back, and by id with the root.
void plan_compositing(const FrameSetup& frame, const std::vector<Brick>& bricks,
                      const BrickPlacement& placement, FramePlan& plan) {
  for (int b : eye_order(bricks, frame))
    if (plan.bricks[b].visible) {
      plan.bricks[b].eye_position = int(plan.eye_order.size());
      plan.eye_order.push_back(b);
    }
  plan.group = plan.eye_order;
  std::sort(plan.group.begin(), plan.group.end());
  if (plan.group.empty()) return;
  const auto on_rank0 = std::find_if(plan.group.begin(), plan.group.end(),
                                     [&](int b) { return placement.rank_of_brick(b) == 0; });
  const auto root = on_rank0 != plan.group.end() ? on_rank0 : plan.group.begin();
  plan.root = *root;
  plan.root_in_group = int(root - plan.group.begin());
  plan.root_rank = placement.rank_of_brick(plan.root);
}

}  // namespace

FramePlan make_frame_plan(const FrameSetup& frame, const std::vector<Brick>& bricks,
                          const std::vector<char>& visible, const BrickPlacement& placement) {
  FramePlan plan;
  plan.bricks.resize(bricks.size());
  for (size_t b = 0; b < bricks.size(); ++b) {
    BrickPlan& p = plan.bricks[b];
    p.visible = visible[b] != 0;
    p.light_box = brick_light_box(bricks[b], frame);
    p.light_rect = brick_light_rect(bricks[b], frame);
    plan.hidden += !p.visible;
  }
  link_shadow_maps(frame, bricks, plan);
  plan_compositing(frame, bricks, placement, plan);
  plan.renders.resize(placement.rank_of_worker.size());
  plan.shadow_senders.resize(placement.rank_of_worker.size());
  for (size_t b = 0; b < bricks.size(); ++b) {
    if (!plan.bricks[b].visible) continue;
    const int w = placement.worker_of_brick[b];
    plan.renders[w].push_back(int(b));
    if (!plan.bricks[b].sends.empty()) plan.shadow_senders[w].push_back(int(b));
  }
  return plan;
}

namespace {

// Makes `brick` resident within the cap: least recently used bricks out first.
ResidencyStep make_room(DeviceMemory& m, int brick, size_t cap) {
  ResidencyStep step;
  step.brick = brick;
  m.lru.erase(std::remove(m.lru.begin(), m.lru.end(), brick), m.lru.end());
  if (cap > 0 && !m.resident[brick]) {
    size_t used = 0;
    for (int o : m.lru) used += m.voxel_bytes[o];
    while (!m.lru.empty() && used + m.voxel_bytes[brick] > cap) {
      const int oldest = m.lru.front();
      used -= m.voxel_bytes[oldest];
      m.resident[oldest] = false;
      step.release.push_back(oldest);
      m.lru.erase(m.lru.begin());
    }
  }
  step.upload = !m.resident[brick];
  m.resident[brick] = true;
  m.lru.push_back(brick);
  return step;
}

}  // namespace

ResidencyPlan plan_residency(const std::vector<int>& shadow_bricks, const std::vector<int>& render_bricks,
                             DeviceMemory memory, size_t cap) {
  ResidencyPlan plan;
  for (int b : shadow_bricks) plan.shadow_pass.push_back(make_room(memory, b, cap));
  for (int b : render_bricks) plan.render_pass.push_back(make_room(memory, b, cap));
  plan.after = std::move(memory);
  return plan;
}

}  // namespace dtvr
