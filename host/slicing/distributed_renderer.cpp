#include "host/slicing/distributed_renderer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <exception>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "host/slicing/assignment.h"
#include "comm/brick_network.h"
#include "comm/collectives.h"
#include "comm/cl_compose_backend.h"
#include "host/core/error.h"
#include "host/slicing/frame_setup.h"
#include "host/io/procedural.h"
#include "comm/subgroup_communicator.h"
#include "host/io/scene_file.h"
#include "host/slicing/visibility_order.h"

namespace dtvr {

namespace {

// Rank-level tags of this file; brick-level tags (BrickNetwork) are encoded below 2^30.
constexpr int kSpeedsTag = (1 << 30) + 1;
constexpr int kImageTag = (1 << 30) + 2;
constexpr int kStatsTag = (1 << 30) + 3;
// Brick-level tags.
constexpr int kShadowTag = 1;

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// Runs fn(i) for i < n on n threads; rethrows the first failure after all have ended.
// A failing thread calls on_failure first, so that peers blocked on its messages wake.
void run_parallel(int n, const std::function<void(int)>& fn, const std::function<void(const std::string&)>& on_failure) {
  std::vector<std::thread> threads;
  std::exception_ptr first;
  std::mutex m;
  for (int i = 0; i < n; ++i)
    threads.emplace_back([&, i] {
      try {
        fn(i);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(m);
        if (!first) {
          first = std::current_exception();
          on_failure(e.what());
        }
      }
    });
  for (std::thread& t : threads) t.join();
  if (first) std::rethrow_exception(first);
}

// A fixed workload to compare device speeds (frames per second of it). It must be large
// enough that per-launch costs do not hide the difference between devices: a PoCL
// "basic" device launches in 1 us where "pthread" takes 14 us, so tiny frames rate them
// alike although pthread has twice the cores.
double measure_speed(ClDevice& device) {
  Volume v = make_procedural("blobs", {64, 64, 64});
  v.min_max(v.range_lo, v.range_hi);
  Scene s;
  s.transfer_function.points = {{0, 1, 1, 1, 0}, {1, 1, 1, 1, 0.2}};
  s.camera.projection = Projection::Orthographic;
  s.camera.eye = {0, -150, 0};
  s.camera.height = 120;
  s.light.direction = glm::normalize(glm::dvec3(0.5, -0.5, 0.7));
  s.image.width = s.image.height = 192;
  s.quality.light_resolution = 192;
  s.quality.slice_spacing = 1.0;
  resolve_scene(s, v);
  const std::vector<Brick> bricks = make_bricks(v, {1, 1, 1});
  BrickRendererOptions o;
  BrickRenderer r(device, v, bricks[0], o);
  r.set_transfer_table(make_transfer_table(s.transfer_function, 256));
  const FrameSetup f = make_frame_setup(s, v);
  std::vector<double> times;
  for (int rep = 0; rep < 4; ++rep) {
    PassStats stats;
    const auto t0 = Clock::now();
    r.render(f, {}, stats);
    if (rep > 0) times.push_back(ms_between(t0, Clock::now()));  // the first builds kernels
  }
  std::sort(times.begin(), times.end());
  return 1000.0 / std::max(times[1], 1e-3);  // the median of three
}

}  // namespace

std::vector<uint8_t> pack_plane(const Plane& plane, const Rect& part, WireFormat format) {
  std::vector<float> values(size_t(part.w) * part.h);
  for (int j = 0; j < part.h; ++j)
    std::copy_n(&plane.values[size_t(part.y0 - plane.rect.y0 + j) * plane.rect.w + (part.x0 - plane.rect.x0)],
                part.w, &values[size_t(j) * part.w]);
  const std::vector<uint8_t> body = encode_values(values.data(), values.size(), 1, 1.0f, format);
  std::vector<uint8_t> out(16 + body.size());
  const int32_t header[4] = {part.x0, part.y0, part.w, part.h};
  std::memcpy(out.data(), header, 16);
  std::copy(body.begin(), body.end(), out.begin() + 16);
  return out;
}

Plane unpack_plane(const std::vector<uint8_t>& bytes, WireFormat format) {
  if (bytes.size() < 16) throw Error("shadow map message too short");
  int32_t h[4];
  std::memcpy(h, bytes.data(), 16);
  Plane p;
  p.rect = Rect{h[0], h[1], h[2], h[3]};
  if (p.rect.w < 0 || p.rect.h < 0 || p.rect.w > (1 << 16) || p.rect.h > (1 << 16))
    throw Error("shadow map message has a bad rectangle");
  p.values.resize(size_t(p.rect.w) * p.rect.h);
  decode_values(bytes.data() + 16, bytes.size() - 16, p.values.data(), p.values.size(), 1, 1.0f, format,
                "shadow map message");
  return p;
}

struct DistributedRenderer::Local {
  std::vector<std::unique_ptr<ClDevice>> devices;
  std::map<int, std::unique_ptr<BrickRenderer>> renderers;  // local bricks
  std::map<int, std::unique_ptr<ComposeBackend>> backends;  // local bricks
  std::vector<std::vector<int>> device_bricks;              // local device -> its bricks
  std::vector<std::vector<int>> resident_lru;               // per device, oldest first
  std::unique_ptr<BrickNetwork> network;
  std::vector<std::array<double, 5>> tf_points;
  double tf_reference = -1;
  int tf_size = 0;
};

DistributedRenderer::DistributedRenderer(Communicator* ranks, const Volume& volume,
                                         const glm::ivec3& brick_counts, const DistributedOptions& options)
    : ranks_(ranks), volume_(volume), options_(options), local_(std::make_unique<Local>()) {
  const int my_rank = ranks ? ranks->rank() : 0, nranks = ranks ? ranks->size() : 1;
  if (options.display_rank && nranks < 2) throw Error("--display-rank needs at least 2 MPI ranks");
  bricks_ = make_bricks(volume, brick_counts);
  for (const DeviceInfo& info : select_devices(options.devices))
    local_->devices.push_back(std::make_unique<ClDevice>(info));

  // Workers of every rank with their measured speeds.
  // With a single worker in the whole job there is nothing to balance: skip the measurement.
  const bool calibrate = options.calibrate && (nranks > 1 || local_->devices.size() > 1);
  std::vector<double> my_speeds;
  for (auto& d : local_->devices) my_speeds.push_back(calibrate ? measure_speed(*d) : 1.0);
  const std::vector<std::vector<double>> speeds = allgather_values(ranks, my_speeds, kSpeedsTag);
  std::vector<double> worker_speed;
  for (int r = 0; r < nranks; ++r)
    for (size_t d = 0; d < speeds[r].size(); ++d) {
      Worker w{r, int(d), r == my_rank ? local_->devices[d]->info().name : "", speeds[r][d]};
      if (options.display_rank && r == 0) continue;
      workers_.push_back(w);
      worker_speed.push_back(w.speed);
    }
  std::vector<double> cost;
  for (const Brick& b : bricks_)
    cost.push_back(double(b.voxel_hi.x - b.voxel_lo.x) * (b.voxel_hi.y - b.voxel_lo.y) *
                   (b.voxel_hi.z - b.voxel_lo.z));
  worker_of_brick_ = assign_by_speed(cost, worker_speed);

  std::vector<int> owner(bricks_.size());
  local_->device_bricks.resize(local_->devices.size());
  local_->resident_lru.resize(local_->devices.size());
  for (size_t b = 0; b < bricks_.size(); ++b) {
    const Worker& w = workers_[worker_of_brick_[b]];
    owner[b] = w.rank;
    if (w.rank != my_rank) continue;
    ClDevice& device = *local_->devices[w.local_device];
    local_->renderers[int(b)] = std::make_unique<BrickRenderer>(device, volume, bricks_[b], options.brick);
    local_->device_bricks[w.local_device].push_back(int(b));
    if (options.compose_on_device)
      local_->backends[int(b)] = std::make_unique<ClComposeBackend>(device);
    else
      local_->backends[int(b)] = std::make_unique<CpuComposeBackend>();
  }
  local_->network = std::make_unique<BrickNetwork>(ranks, owner);
}

DistributedRenderer::~DistributedRenderer() = default;

Image DistributedRenderer::render(const Scene& scene, nlohmann::json* stats) {
  Local& L = *local_;
  const int my_rank = ranks_ ? ranks_->rank() : 0;
  const int n = int(bricks_.size());
  const FrameSetup frame = make_frame_setup(scene, volume_);

  const TransferFunction& tf = scene.transfer_function;
  if (tf.points != L.tf_points || tf.reference_distance != L.tf_reference ||
      scene.quality.tf_table_size != L.tf_size) {
    for (auto& [id, r] : L.renderers) r->set_transfer_function(tf, scene.quality.tf_table_size);
    L.tf_points = tf.points;
    L.tf_reference = tf.reference_distance;
    L.tf_size = scene.quality.tf_table_size;
  }

  // Bricks the TF hides completely take part in no pass: no shadow map, no framelet, no
  // message (every rank decides alike from the bricks' value ranges).
  std::vector<char> visible(n);
  int skipped = 0;
  for (int b = 0; b < n; ++b) {
    visible[b] = brick_visible(bricks_[b], volume_, tf, scene.quality.tf_table_size);
    skipped += !visible[b];
  }
  // What every rank computes alike: light rectangles, who shades whom, the eye order.
  std::vector<Rect> lrect(n);
  std::vector<Box> light_box(n);
  for (int b = 0; b < n; ++b) {
    light_box[b] = BrickRenderer::light_box(bricks_[b], frame);
    lrect[b] = BrickRenderer::light_buffer_rect(bricks_[b], frame);
  }
  std::vector<std::vector<int>> upstream(n), downstream(n);
  // Brick a sends its map to brick b when some light ray passes through a and then into
  // b's light box (the region b's light buffer must be right for).
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      if (a != b && visible[a] && visible[b] &&
          ray_can_pass(bricks_[a].box, light_box[b], frame.slices.light_dir) &&
          !intersect(lrect[a], lrect[b]).empty()) {
        upstream[b].push_back(a);
        downstream[a].push_back(b);
      }
  // Pass 3's participants: the visible bricks, in the eye's front-to-back order.
  std::vector<int> members, position(n, -1);
  for (int b : eye_order(bricks_, frame))
    if (visible[b]) {
      position[b] = int(members.size());
      members.push_back(b);
    }
  std::sort(members.begin(), members.end());
  int root = -1;
  for (int b : members)
    if (L.network->owner(b) == 0 && root < 0) root = b;
  if (root < 0 && !members.empty()) root = members.front();  // its rank sends the image on

  auto abort_all = [&](const std::string& why) {
    for (auto& [id, r] : L.renderers) L.network->endpoint(id).abort(why);
    if (ranks_) ranks_->abort(why);
  };
  // Makes brick b resident on its device within the memory cap (least recently used out).
  auto make_room = [&](int device, int b) {
    auto& lru = L.resident_lru[device];
    BrickRenderer& r = *L.renderers[b];
    lru.erase(std::remove(lru.begin(), lru.end(), b), lru.end());
    if (options_.device_memory_cap > 0 && !r.resident()) {
      size_t used = 0;
      for (int o : lru) used += L.renderers[o]->voxel_bytes();
      while (!lru.empty() && used + r.voxel_bytes() > options_.device_memory_cap) {
        used -= L.renderers[lru.front()]->voxel_bytes();
        L.renderers[lru.front()]->release_voxels();
        lru.erase(lru.begin());
      }
    }
    r.upload_voxels();
    lru.push_back(b);
  };
  for (auto& [id, r] : L.renderers) r->prepare(frame);  // buffer sizes before make_room
  const int ndev = int(L.devices.size());
  std::vector<PassStats> shadow_stats(ndev), render_stats(ndev);
  const uint64_t bytes0 = L.network->remote_bytes_sent();

  if (ranks_) ranks_->barrier();
  const auto t0 = Clock::now();
  // Pass 1: shadow maps, sent to the bricks they shade (only the overlapping part).
  uint64_t shadow_bytes = 0;
  std::atomic<uint64_t> shadow_message_bytes{0};  // every map message, local or remote
  if (n > 1)
    run_parallel(ndev, [&](int d) {
      for (int b : L.device_bricks[d]) {
        if (!visible[b] || downstream[b].empty()) continue;
        make_room(d, b);
        BrickRenderer& r = *L.renderers[b];
        for (int c : downstream[b]) {
          // Each receiver gets, per texel, this brick's attenuation before the texel's
          // ray enters the receiver's light box: beyond that point the receiver sweeps
          // the light itself, slice by slice.
          const Plane map = r.shadow_map(frame, shadow_stats[d], &light_box[c], &lrect[c]);
          const std::vector<uint8_t> msg = pack_plane(map, map.rect, options_.wire);
          L.network->endpoint(b).send(c, kShadowTag, msg.data(), msg.size());
          shadow_message_bytes += msg.size();
        }
      }
    }, abort_all);
  if (ranks_) ranks_->barrier();
  const auto t1 = Clock::now();
  shadow_bytes = L.network->remote_bytes_sent() - bytes0;

  // Pass 2: light buffers from the received maps, then framelets.
  std::map<int, Framelet> framelets;
  std::mutex framelets_mutex;
  run_parallel(ndev, [&](int d) {
    for (int b : L.device_bricks[d]) {
      if (!visible[b]) continue;
      std::vector<Plane> incoming;
      for (int a : upstream[b]) incoming.push_back(unpack_plane(L.network->endpoint(b).recv(a, kShadowTag), options_.wire));
      make_room(d, b);
      Framelet f = L.renderers[b]->render(frame, incoming, render_stats[d]);
      std::lock_guard<std::mutex> lock(framelets_mutex);
      framelets[b] = std::move(f);
    }
  }, abort_all);
  if (ranks_) ranks_->barrier();
  const auto t2 = Clock::now();

  // Pass 3: ordered compositing of the framelets, one participant per brick.
  Image result;
  std::vector<int> local_bricks;
  for (auto& [id, r] : L.renderers)
    if (visible[id]) local_bricks.push_back(id);
  std::vector<CompositeStats> cstats(local_bricks.size());
  run_parallel(int(local_bricks.size()), [&](int i) {
    const int b = local_bricks[i];
    Image layer(scene.image.width, scene.image.height);
    composite_under(layer, framelets.at(b));
    if (members.size() == 1) {
      result = std::move(layer);
      return;
    }
    SubgroupCommunicator group(L.network->endpoint(b), members);
    const int group_root = int(std::find(members.begin(), members.end(), root) - members.begin());
    Image img = composite(group, layer, position[b], options_.strategy, group_root, *L.backends[b], &cstats[i],
                          options_.wire);
    if (b == root) result = std::move(img);
  }, abort_all);
  // Nothing visible at all: the image is empty (transparent).
  if (members.empty() && my_rank == 0) result = Image(scene.image.width, scene.image.height);
  // The root brick's rank hands the image to rank 0 (the display) when it is another.
  const int root_rank = members.empty() ? 0 : L.network->owner(root);
  if (ranks_ && root_rank != 0) {
    if (my_rank == root_rank)
      ranks_->send(0, kImageTag, result.rgba.data(), result.rgba.size() * 4);
    if (my_rank == 0) {
      const std::vector<uint8_t> bytes = ranks_->recv(root_rank, kImageTag);
      result = Image(scene.image.width, scene.image.height);
      if (bytes.size() != result.rgba.size() * 4) throw Error("final image message has a bad size");
      std::memcpy(result.rgba.data(), bytes.data(), bytes.size());
    }
  }
  if (ranks_ && my_rank != root_rank && my_rank != 0) result = Image();
  const auto t3 = Clock::now();

  if (stats) {
    PassStats shadow_total, render_total;
    for (int d = 0; d < ndev; ++d) {
      shadow_total.add(shadow_stats[d]);
      render_total.add(render_stats[d]);
    }
    const uint64_t bytes = L.network->remote_bytes_sent() - bytes0;
    // Bytes sent by every rank, gathered on all ranks (small messages, not counted).
    const uint64_t samples = shadow_total.light_samples + render_total.eye_samples + render_total.light_samples;
    const auto all_bytes =
        allgather_values<double>(ranks_, {double(bytes), double(shadow_bytes), double(samples)}, kStatsTag);
    nlohmann::json per_rank = nlohmann::json::array(), workers = nlohmann::json::array();
    double all_samples = 0;
    for (const auto& v : all_bytes) {
      per_rank.push_back({{"bytes_sent", v[0]}, {"shadow_bytes_sent", v[1]}, {"samples", v[2]}});
      all_samples += v[2];
    }
    for (size_t w = 0; w < workers_.size(); ++w) {
      int count = 0;
      for (int b = 0; b < n; ++b) count += worker_of_brick_[b] == int(w);
      workers.push_back({{"rank", workers_[w].rank}, {"device", workers_[w].local_device},
                         {"speed", workers_[w].speed}, {"bricks", count}});
    }
    nlohmann::json devs = nlohmann::json::array();
    for (auto& d : L.devices) devs.push_back(d->info().name);
    double composite_bytes = 0;
    for (const CompositeStats& c : cstats) composite_bytes += double(c.bytes_sent);
    *stats = {{"method", "slicing"},
              {"device", L.devices.front()->info().name},
              {"devices", devs},
              {"ranks", ranks_ ? ranks_->size() : 1},
              {"bricks", n},
              {"bricks_skipped", skipped},
              {"workers", workers},
              {"compositing", composite_strategy_name(options_.strategy)},
              {"wire", wire_format_name(options_.wire)},
              {"slices", frame.slices.count},
              {"slice_spacing", frame.slices.spacing},
              {"front_to_back", frame.slices.front_to_back},
              {"light_resolution", scene.quality.light_resolution},
              {"samples_counted", options_.brick.count_samples},
              {"samples", samples},              // this rank's
              {"samples_all_ranks", all_samples},
              {"wall_ms", {{"shadow_pass", ms_between(t0, t1)}, {"render_pass", ms_between(t1, t2)},
                           {"composite_pass", ms_between(t2, t3)}, {"frame", ms_between(t0, t3)}}},
              {"shadow_pass", pass_stats_json(shadow_total)},
              {"render_pass", pass_stats_json(render_total)},
              {"bytes_sent_per_rank", per_rank},
              {"composite_bytes_sent_here", composite_bytes},
              {"shadow_map_bytes_sent_here", double(shadow_message_bytes.load())}};
  }
  return result;
}

}  // namespace dtvr
