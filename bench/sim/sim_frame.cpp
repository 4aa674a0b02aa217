#include "bench/sim/sim_frame.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>

#include "bench/sim/smpi_communicator.h"
#include "comm/subgroup_communicator.h"
#include "host/core/error.h"
#include "host/slicing/pass_results.h"
#include "host/slicing/shadow_message.h"

namespace dtvr {

namespace {

constexpr int kShadowTag = 1;               // brick level, as the renderer's
constexpr int kImageTag = (1 << 30) + 2;    // rank level, as the renderer's

// Stand-ins for what the kernels would leave: every texel of a map attenuates and every
// pixel of a framelet holds colour. The sparse wire formats then send the whole
// rectangle, the most a real map or framelet of that rectangle can cost (real ones leave
// texels at 1 and pixels at 0 where the brick's material does not reach).
constexpr float kMapValue = 0.5f;
constexpr float kPixel[4] = {0.25f, 0.2f, 0.15f, 0.5f};

// A frame's setup and plan: pure functions of the job and the view, the same on every
// rank, so ranks sharing the process (no privatization) make them once per frame instead
// of once per rank (at 1024 bricks a plan tests a million brick pairs).
struct PlannedFrame {
  Scene scene;
  FrameSetup setup;
  FramePlan plan;
  // The kernels' work, counted here and not while the frame runs: SMPI charges the CPU
  // time of code between MPI calls to the frame, and counting the sweeps is the model's
  // cost, not dtvr's (the launch cost it stands for is in the device model).
  // Per brick, per pass-1 send: one sweep makes the maps of up to DTVR_MAX_RECEIVERS
  // sends (BrickRenderer::shadow_maps), charged to the first of them, the rest none.
  std::vector<std::vector<KernelWork>> shadow_work;
  std::vector<KernelWork> render_work;               // per brick
};

void count_work(const SimJob& job, PlannedFrame& p) {
  const size_t n = job.bricks.size();
  p.shadow_work.resize(n);
  p.render_work.resize(n);
  for (size_t b = 0; b < n; ++b) {
    if (!p.plan.bricks[b].visible) continue;
    const std::vector<ShadowMapSend>& sends = p.plan.bricks[b].sends;
    const size_t per_sweep = job.options.maps_per_sweep > 0 ? size_t(job.options.maps_per_sweep) : DTVR_MAX_RECEIVERS;
    for (size_t first = 0; first < sends.size(); first += per_sweep) {
      const size_t end = std::min(sends.size(), first + per_sweep);
      const std::vector<ShadowMapSend> group(sends.begin() + long(first), sends.begin() + long(end));
      p.shadow_work[b].push_back(shadow_maps_work(p.setup, job.bricks[b], group));
      p.shadow_work[b].resize(end);  // the group's other maps cost no sweep of their own
    }
    p.render_work[b] = render_work(p.setup, job.bricks[b]);
  }
}

const PlannedFrame& planned_frame(const SimJob& job, const Scene& scene, int index) {
  static std::map<int, std::unique_ptr<PlannedFrame>> frames;  // one job per process
  std::unique_ptr<PlannedFrame>& p = frames[index];
  if (!p) {
    p = std::make_unique<PlannedFrame>();
    p->scene = scene;
    p->setup = make_frame_setup(p->scene, job.volume);
    p->plan = make_frame_plan(p->setup, job.bricks, job.visible, job.placement);
    count_work(job, *p);
  }
  return *p;
}

struct Frame {
  const SimJob& job;
  const PlannedFrame& planned;
  const FrameSetup& setup;
  const FramePlan& plan;
  BrickNetwork& network;
  const DeviceModel& device;
  int my_rank, my_worker;
  SimFrameTimes times;
};

// Pass 1: for each brick of this rank, its map for each brick it shades.
void shadow_pass(Frame& f) {
  for (int b : f.plan.shadow_senders[size_t(f.my_worker)]) {
    const Brick& brick = f.job.bricks[size_t(b)];
    const std::vector<ShadowMapSend>& sends = f.plan.bricks[size_t(b)].sends;
    for (size_t i = 0; i < sends.size(); ++i) {
      const ShadowMapSend& s = sends[i];
      const KernelWork& work = f.planned.shadow_work[size_t(b)][i];
      const double seconds = f.device.seconds(work);
      run_on_device(seconds);
      f.times.work.add(work);
      f.times.device_ms += 1000.0 * seconds;
      Plane map;
      map.rect = shadow_map_rect(f.setup, brick, s);
      map.values.assign(size_t(std::max(map.rect.w, 0)) * size_t(std::max(map.rect.h, 0)), kMapValue);
      const std::vector<uint8_t> msg = pack_plane(map, map.rect, f.job.options.wire);
      f.network.endpoint(b).send(s.receiver, kShadowTag, msg.data(), msg.size());
      f.times.pass1_bytes += msg.size();
      ++f.times.pass1_messages;
    }
  }
}

Framelet stand_in_framelet(const FrameSetup& setup, const Brick& brick) {
  Framelet out;
  out.rect = framelet_rect(setup, brick);
  const size_t n = out.rect.empty() ? 0 : size_t(out.rect.w) * size_t(out.rect.h);
  out.r.assign(n, kPixel[0]);
  out.g.assign(n, kPixel[1]);
  out.b.assign(n, kPixel[2]);
  out.a.assign(n, kPixel[3]);
  return out;
}

// Pass 2: the received maps (decoded as the renderer decodes them), then the render.
std::vector<Framelet> render_pass(Frame& f) {
  const Rect grid{0, 0, f.setup.light.res_u, f.setup.light.res_v};
  std::vector<Framelet> framelets;
  for (int b : f.plan.renders[size_t(f.my_worker)]) {
    for (int a : f.plan.bricks[size_t(b)].senders)
      unpack_plane(f.network.endpoint(b).recv(a, kShadowTag), f.job.options.wire, grid);
    const Brick& brick = f.job.bricks[size_t(b)];
    const KernelWork& work = f.planned.render_work[size_t(b)];
    const double seconds = f.device.seconds(work);
    run_on_device(seconds);
    f.times.work.add(work);
    f.times.device_ms += 1000.0 * seconds;
    f.times.pass2_device_ms += 1000.0 * seconds;
    framelets.push_back(stand_in_framelet(f.setup, brick));
  }
  return framelets;
}

// Pass 3 for this rank's visible brick (at most one: sim_job.h), as composite_pass does.
Image composite_pass(Frame& f, const std::vector<Framelet>& framelets, CompositeStrategy strategy) {
  const std::vector<int>& mine = f.plan.renders[size_t(f.my_worker)];
  if (mine.empty()) return Image();
  const int b = mine[0];
  const int width = f.setup.scene->image.width, height = f.setup.scene->image.height;
  const Framelet& framelet = framelets[0];
  if (f.plan.group.size() == 1) {
    Image layer(width, height);
    composite_under(layer, framelet);
    return layer;
  }
  // As the renderer: only the framelet's rectangle goes in, and the messages carry only
  // the parts of their pieces some framelet reaches (comm/compositing.h).
  const std::vector<float> rows = interleave_rgba(framelet);
  const PixelRect valid{framelet.rect.x0, framelet.rect.y0, framelet.rect.x0 + framelet.rect.w,
                        framelet.rect.y0 + framelet.rect.h};
  SubgroupCommunicator group(f.network.endpoint(b), f.plan.group);
  CpuComposeBackend backend;
  CompositeStats stats;
  stats.clock_ms = simulated_ms;
  Image image = composite_rect(group, width, height, valid, rows.data(), size_t(std::max(0, valid.w())) * 4,
                               f.plan.bricks[size_t(b)].eye_position, strategy, f.plan.root_in_group, backend,
                               &stats, f.job.options.wire);
  f.times.pass3_bytes = stats.bytes_sent;
  f.times.composite_steps = stats.steps;
  if (b == f.plan.root) f.times.gather_ms = stats.gather_ms;
  return image;
}

// The root brick's rank hands the image to rank 0, as DistributedRenderer::hand_to_rank0.
void hand_to_rank0(Frame& f, Communicator& ranks, const Image& image) {
  const int root_rank = f.plan.root_rank;
  if (root_rank == 0 || f.plan.group.empty()) return;
  const double start = simulated_ms();
  if (f.my_rank == root_rank) ranks.send(0, kImageTag, image.rgba.data(), image.rgba.size() * 4);
  if (f.my_rank == 0) ranks.recv(root_rank, kImageTag);
  if (f.my_rank == 0) f.times.gather_ms += simulated_ms() - start;
}

}  // namespace

SimFrameTimes simulate_frame(const SimJob& job, const Scene& scene, int index, CompositeStrategy strategy,
                             Communicator& ranks, BrickNetwork& network, const DeviceModel& device) {
  const PlannedFrame& planned = planned_frame(job, scene, index);
  Frame f{job, planned, planned.setup, planned.plan, network, device, ranks.rank(), ranks.rank(), {}};
  const uint64_t bytes_before = ranks.bytes_sent();
  ranks.barrier();
  const double t0 = simulated_ms();
  if (job.bricks.size() > 1) shadow_pass(f);
  ranks.barrier();
  const double t1 = simulated_ms();
  const std::vector<Framelet> framelets = render_pass(f);
  ranks.barrier();
  const double t2 = simulated_ms();
  hand_to_rank0(f, ranks, composite_pass(f, framelets, strategy));
  const double t3 = simulated_ms();
  f.times.frame_ms = t3 - t0;
  f.times.pass1_ms = t1 - t0;
  f.times.pass2_ms = t2 - t1;
  f.times.pass3_ms = t3 - t2;
  f.times.bytes_sent = ranks.bytes_sent() - bytes_before;
  ranks.barrier();  // the next frame starts together (dtvr orbit's next render does)
  return f.times;
}

}  // namespace dtvr
