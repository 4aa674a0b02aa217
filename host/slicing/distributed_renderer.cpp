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
#include "host/core/process_stats.h"
#include "comm/message_fault.h"
#include "host/slicing/fault_injection.h"
#include "host/slicing/frame_setup.h"
#include "host/io/procedural.h"
#include "comm/subgroup_communicator.h"
#include "host/io/scene_file.h"

namespace dtvr {

namespace {

VoxelRegion buffer_region(const Brick& b) { return VoxelRegion{b.buf_origin, b.buf_dims}; }

// Rank-level tags of this file; brick-level tags (BrickNetwork) are encoded below 2^30.
constexpr int kSpeedsTag = (1 << 30) + 1;
constexpr int kImageTag = (1 << 30) + 2;
constexpr int kStatsTag = (1 << 30) + 3;
constexpr int kValueRangesTag = (1 << 30) + 4;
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

struct DistributedRenderer::Local {
  std::vector<std::unique_ptr<ClDevice>> devices;
  std::map<int, std::unique_ptr<BrickRenderer>> renderers;  // local bricks
  std::map<int, std::unique_ptr<ComposeBackend>> backends;  // local bricks
  std::vector<int> worker_of_device;                        // -1: a device that renders nothing
  std::vector<std::vector<int>> resident_lru;               // per device (DeviceMemory::lru)
  std::unique_ptr<BrickNetwork> network;
  std::vector<VoxelRegion> prefetched;                      // the boxes the volume's source was told of
  bool ranges_known = false;                                // share_value_ranges has run
  std::vector<std::array<double, 5>> tf_points;             // the TF the renderers hold
  double tf_reference = -1;
  int tf_size = 0;
};

struct DistributedRenderer::Frame {
  Frame(const Scene& s, const Volume& volume) : scene(s), setup(make_frame_setup(s, volume)) {}
  // What the passes measure on this rank.
  struct Counts {
    std::vector<PassStats> shadow, render;   // per local device
    std::vector<CompositeStats> composite;   // per local visible brick
    uint64_t bytes_before = 0, shadow_bytes = 0;     // remote bytes: before the frame, in pass 1
    std::atomic<uint64_t> shadow_message_bytes{0};  // every map message, local or remote
    // Per local device: the most voxel bytes resident at once, and the voxel uploads
    // before the frame (what a memory cap does, measured on the buffers themselves).
    std::vector<size_t> peak_resident;
    std::vector<int> uploads_before;
    // shadow_worked, render_worked: this rank's own work in the pass ended (its devices
    // idle from then until the pass's barrier: what a slower rank costs this one).
    Clock::time_point start, shadow_worked, shadow_done, render_worked, render_done, composite_done;
    // This process's CPU seconds at the start and after passes 1, 2 and 3.
    double cpu_start = 0, cpu_shadow = 0, cpu_render = 0, cpu_composite = 0;
  };
  const Scene& scene;
  FrameSetup setup;
  FramePlan plan;
  std::vector<ResidencyPlan> residency;  // per local device
  std::map<int, Framelet> framelets;     // pass 2's, by local brick
  Counts counts;
};

DistributedRenderer::DistributedRenderer(Communicator* ranks, const Volume& volume,
                                         const glm::ivec3& brick_counts, const DistributedOptions& options)
    : ranks_(ranks), volume_(volume), options_(options), local_(std::make_unique<Local>()) {
  const int nranks = ranks ? ranks->size() : 1;
  if (options.display_rank && nranks < 2) throw Error("--display-rank needs at least 2 MPI ranks");
  check_volume(volume, options);
  bricks_ = make_bricks(volume, brick_counts);
  for (const DeviceInfo& info : select_devices(options.devices))
    local_->devices.push_back(std::make_unique<ClDevice>(info));
  find_workers();
  std::vector<double> worker_speed;
  for (const Worker& w : workers_) worker_speed.push_back(w.speed);
  placement_.worker_of_brick = assign_by_speed(brick_costs(bricks_), worker_speed);
  place_local_bricks();
}

// A volume left in its file (issue #13): each rank reads only its own bricks, so the value
// ranges that decide which bricks can show anything — part of the plan every rank
// computes alike — are measured by the bricks' owners and shared, at the first frame,
// from the same read of each brick that builds its skip grid and fills its upload.
void DistributedRenderer::share_value_ranges(const Frame& f) {
  if (local_->ranges_known) return;
  if (volume_.resident()) {  // make_bricks measured every brick
    local_->ranges_known = true;
    return;
  }
  std::vector<double> mine;  // (brick, min, max) triples
  prepare_local_bricks(f, &mine);
  for (const std::vector<double>& ranges : allgather_values(ranks_, mine, kValueRangesTag))
    for (size_t i = 0; i + 2 < ranges.size(); i += 3) {
      Brick& b = bricks_.at(size_t(ranges[i]));
      b.value_min = ranges[i + 1];
      b.value_max = ranges[i + 2];
    }
  local_->ranges_known = true;
}

// Fits every local brick's buffer to the frame, tells the volume's source the boxes (a
// gzip stream decodes them once), then builds each skip grid from one read of its box,
// which also gives the brick's value range (into `ranges`, when asked). The read is not
// kept for the upload: holding every brick until its upload cost the peak a brick's
// worth of host memory and bought no time once part rows were sieved (docs/data.md).
void DistributedRenderer::prepare_local_bricks(const Frame& f, std::vector<double>* ranges) {
  std::vector<VoxelRegion> boxes;
  for (auto& [id, r] : local_->renderers) {
    r->fit(f.setup);
    boxes.push_back(buffer_region(r->brick()));
  }
  prefetch(boxes);
  for (auto& [id, r] : local_->renderers) {
    r->prepare(f.setup);
    if (ranges) {
      Brick& b = bricks_[size_t(id)];
      r->measure_value_range(b);
      ranges->insert(ranges->end(), {double(b.id), b.value_min, b.value_max});
    }
    r->drop_held_voxels();
  }
}


DistributedRenderer::~DistributedRenderer() = default;

// The workers of every rank with their measured speeds.
void DistributedRenderer::find_workers() {
  const int my_rank = ranks_ ? ranks_->rank() : 0, nranks = ranks_ ? ranks_->size() : 1;
  // With a single worker in the whole job there is nothing to balance: skip the measurement.
  const bool calibrate = options_.calibrate && (nranks > 1 || local_->devices.size() > 1);
  std::vector<double> my_speeds;
  for (auto& d : local_->devices) my_speeds.push_back(calibrate ? measure_speed(*d) : 1.0);
  const std::vector<std::vector<double>> speeds = allgather_values(ranks_, my_speeds, kSpeedsTag);
  local_->worker_of_device.assign(local_->devices.size(), -1);
  for (int r = 0; r < nranks; ++r)
    for (size_t d = 0; d < speeds[r].size(); ++d) {
      if (options_.display_rank && r == 0) continue;
      if (r == my_rank) local_->worker_of_device[d] = int(workers_.size());
      workers_.push_back(Worker{r, int(d), r == my_rank ? local_->devices[d]->info().name : "", speeds[r][d]});
      placement_.rank_of_worker.push_back(r);
    }
}

// Renderers and compositing backends for the bricks of this rank, and the brick network.
void DistributedRenderer::place_local_bricks() {
  const int my_rank = ranks_ ? ranks_->rank() : 0;
  std::vector<int> owner(bricks_.size());
  local_->resident_lru.resize(local_->devices.size());
  for (size_t b = 0; b < bricks_.size(); ++b) {
    const Worker& w = workers_[placement_.worker_of_brick[b]];
    owner[b] = w.rank;
    if (w.rank != my_rank) continue;
    ClDevice& device = *local_->devices[w.local_device];
    local_->renderers[int(b)] = std::make_unique<BrickRenderer>(device, volume_, bricks_[b], options_.brick);
    if (options_.compose_on_device)
      local_->backends[int(b)] = std::make_unique<ClComposeBackend>(device);
    else
      local_->backends[int(b)] = std::make_unique<CpuComposeBackend>();
  }
  local_->network = std::make_unique<BrickNetwork>(ranks_, owner);
}

// Translucency's sideways spread couples bricks beside each other slice by slice (SPEC
// §2b), which pass 1's maps cannot carry: the exact scheme then has each brick sweep the
// light from the volume's first plane itself (FrameSetup::light_from_volume_start).
// Without spread the maps carry the scattered light exactly (Plane), and the local scheme
// keeps only T across bricks.
bool DistributedRenderer::light_from_volume_start(const Scene& scene) const {
  return scene.light.scattering.spreads() && bricks_.size() > 1 && !options_.local_scattering;
}

Image DistributedRenderer::render(const Scene& scene, nlohmann::json* stats) {
  use_transfer_function(scene);
  Frame f(scene, volume_);
  f.setup.light_from_volume_start = light_from_volume_start(scene);
  share_value_ranges(f);
  f.plan = make_frame_plan(f.setup, bricks_,
                           visible_bricks(bricks_, volume_, scene.transfer_function, scene.quality.tf_table_size),
                           placement_);
  plan_residency_here(f);
  Frame::Counts& c = f.counts;
  c.shadow.resize(local_->devices.size());
  c.render.resize(local_->devices.size());
  c.bytes_before = local_->network->remote_bytes_sent();
  c.peak_resident.assign(local_->devices.size(), 0);
  for (size_t d = 0; d < local_->devices.size(); ++d) c.uploads_before.push_back(voxel_uploads(int(d)));

  if (ranks_) ranks_->barrier();
  c.start = Clock::now();
  c.cpu_start = cpu_seconds();
  if (bricks_.size() > 1) shadow_pass(f);
  c.shadow_worked = Clock::now();
  if (ranks_) ranks_->barrier();
  c.cpu_shadow = cpu_seconds();
  c.shadow_done = Clock::now();
  c.shadow_bytes = local_->network->remote_bytes_sent() - c.bytes_before;
  render_pass(f);
  c.render_worked = Clock::now();
  if (ranks_) ranks_->barrier();
  c.cpu_render = cpu_seconds();
  c.render_done = Clock::now();
  Image image = hand_to_rank0(f, composite_pass(f));
  c.composite_done = Clock::now();
  c.cpu_composite = cpu_seconds();
  if (stats) *stats = frame_stats(f);
  return image;
}

void DistributedRenderer::use_transfer_function(const Scene& scene) {
  Local& L = *local_;
  const TransferFunction& tf = scene.transfer_function;
  if (tf.points == L.tf_points && tf.reference_distance == L.tf_reference &&
      scene.quality.tf_table_size == L.tf_size)
    return;
  for (auto& [id, r] : L.renderers) r->set_transfer_function(tf, scene.quality.tf_table_size);
  L.tf_points = tf.points;
  L.tf_reference = tf.reference_distance;
  L.tf_size = scene.quality.tf_table_size;
}

// Fits every local brick's buffers to the frame (so that their voxel bytes are what the
// passes upload), then plans each device's uploads and releases under the memory cap.
void DistributedRenderer::plan_residency_here(Frame& f) {
  Local& L = *local_;
  DeviceMemory bricks_here;
  bricks_here.voxel_bytes.assign(bricks_.size(), 0);
  bricks_here.resident.assign(bricks_.size(), 0);
  prepare_local_bricks(f, nullptr);
  for (auto& [id, r] : L.renderers) {
    bricks_here.voxel_bytes[id] = r->voxel_bytes();
    bricks_here.resident[id] = r->resident();
  }
  f.residency.resize(L.devices.size());
  for (size_t d = 0; d < L.devices.size(); ++d) {
    const int w = L.worker_of_device[d];
    if (w < 0) continue;
    DeviceMemory memory = bricks_here;
    memory.lru = L.resident_lru[d];
    f.residency[d] = plan_residency(f.plan.shadow_senders[w], f.plan.renders[w], std::move(memory), voxel_cap(d));
  }
}

// Tells the volume's source the boxes this rank will read, unless it was told of boxes
// holding them all: a gzip stream decodes only then (a ghost that widened), not per frame.
void DistributedRenderer::prefetch(const std::vector<VoxelRegion>& boxes) {
  if (volume_.resident() || !volume_.source) return;
  std::vector<VoxelRegion>& told = local_->prefetched;
  const bool known = std::all_of(boxes.begin(), boxes.end(), [&](const VoxelRegion& r) {
    return std::any_of(told.begin(), told.end(), [&](const VoxelRegion& t) { return t.contains(r); });
  });
  if (known) return;
  volume_.source->prefetch(boxes);
  told = boxes;
  check_kept_bytes();
}

// Under --host-memory-mb, what a stream keeps decoded is host memory too: it must fit
// under the cap, and the CPU devices get what it leaves (voxel_cap).
void DistributedRenderer::check_kept_bytes() const {
  const size_t kept = volume_.source->kept_bytes();
  if (!options_.host_memory_cap || kept < options_.host_memory_cap) return;
  throw Error("--host-memory-mb: this rank keeps " + std::to_string(kept >> 20) + " MiB of " +
              volume_.source->name() + " decoded (gzip data cannot be read box by box), not under the cap of " +
              std::to_string(options_.host_memory_cap >> 20) + " MiB");
}

// The tightest of the user's device cap, the device's own memory (voxel_budget_bytes) and,
// on CPU devices whose buffers are host memory, their share of --host-memory-mb less what a
// gzip stream keeps decoded.
size_t DistributedRenderer::voxel_cap(int d) const {
  const DeviceInfo& info = local_->devices[size_t(d)]->info();
  size_t cap = size_t(voxel_budget_bytes(info));
  if (options_.device_memory_cap) cap = std::min(cap, options_.device_memory_cap);
  if (!options_.host_memory_cap || info.type != "CPU") return cap;
  size_t cpu_devices = 0;
  for (const auto& device : local_->devices) cpu_devices += device->info().type == "CPU";
  const size_t kept = volume_.resident() || !volume_.source ? 0 : volume_.source->kept_bytes();
  return std::min(cap, (options_.host_memory_cap - std::min(kept, options_.host_memory_cap)) / cpu_devices);
}

void DistributedRenderer::check_volume(const Volume& volume, const DistributedOptions& options) {
  const size_t whole = volume.bytes.size();
  if (!options.host_memory_cap || whole <= options.host_memory_cap) return;
  throw Error("--host-memory-mb: the volume is held whole in host memory (" + std::to_string(whole >> 20) +
              " MiB; only raw, NRRD and HDF5 files are read brick by brick), over the cap of " +
              std::to_string(options.host_memory_cap >> 20) + " MiB");
}

void DistributedRenderer::on_each_worker(const std::function<void(int, int)>& fn) {
  run_parallel(int(local_->devices.size()), [&](int d) {
    const int w = local_->worker_of_device[d];
    if (w >= 0) fn(d, w);
  }, [this](const std::string& why) { abort_all(why); });
}

void DistributedRenderer::abort_all(const std::string& why) {
  for (auto& [id, r] : local_->renderers) local_->network->endpoint(id).abort(why);
  if (ranks_) ranks_->abort(why);
}

// The bricks of local device d whose voxels are on it now, by their buffers' own state.
std::vector<const BrickRenderer*> DistributedRenderer::bricks_on_device(int d) const {
  std::vector<const BrickRenderer*> on_device;
  for (auto& [id, r] : local_->renderers)
    if (placement_.worker_of_brick[id] == local_->worker_of_device[d]) on_device.push_back(r.get());
  return on_device;
}

int DistributedRenderer::voxel_uploads(int d) const {
  int uploads = 0;
  for (const BrickRenderer* r : bricks_on_device(d)) uploads += r->uploads();
  return uploads;
}

void DistributedRenderer::note_resident_bytes(Frame& f, int d) const {
  size_t bytes = 0;
  for (const BrickRenderer* r : bricks_on_device(d))
    if (r->resident()) bytes += r->voxel_bytes();
  f.counts.peak_resident[d] = std::max(f.counts.peak_resident[d], bytes);
}

nlohmann::json DistributedRenderer::device_memory_json(const Frame& f) const {
  nlohmann::json memory = nlohmann::json::array();
  for (size_t d = 0; d < local_->devices.size(); ++d)
    memory.push_back({{"device", local_->devices[d]->info().name},
                      {"cap_bytes", voxel_cap(int(d))},
                      {"peak_resident_bytes", f.counts.peak_resident[d]},
                      {"uploads", voxel_uploads(int(d)) - f.counts.uploads_before[d]}});
  return memory;
}

void DistributedRenderer::make_resident(const ResidencyStep& step) {
  for (int b : step.release) local_->renderers.at(b)->release_voxels();
  if (step.upload) local_->renderers.at(step.brick)->upload_voxels();
}

// Pass 1 for one brick: its map for each brick it shades, over that brick's light buffer.
// One sweep makes the maps of up to BrickRenderer::kMaxMapsPerSweep receivers (each a
// plane of its own: what a receiver's map leaves out depends on the receiver); with
// translucency one sweep per receiver still (the scattered planes are not multiplied).
void DistributedRenderer::send_shadow_maps(Frame& f, int brick, PassStats& stats) {
  BrickRenderer& r = *local_->renderers.at(brick);
  const std::vector<ShadowMapSend>& sends = f.plan.bricks[brick].sends;
  const size_t group = f.scene.light.scattering.on() ? 1 : size_t(BrickRenderer::kMaxMapsPerSweep);
  for (size_t first = 0; first < sends.size(); first += group) {
    std::vector<BrickRenderer::MapRequest> requests;
    for (size_t i = first; i < std::min(sends.size(), first + group); ++i)
      requests.push_back({sends[i].region, sends[i].exclude});
    std::vector<Plane> maps = r.shadow_maps(f.setup, stats, requests);
    for (size_t i = 0; i < maps.size(); ++i) send_shadow_map(f, brick, sends[first + i].receiver, maps[i]);
  }
}

void DistributedRenderer::send_shadow_map(Frame& f, int brick, int receiver, Plane& map) {
  if (options_.local_scattering)
    for (auto& g : map.generated) g.clear();  // only T crosses bricks
  std::vector<uint8_t> msg = pack_plane(map, map.rect, options_.wire);
  corrupt_message_for_test(msg, "shadow");
  local_->network->endpoint(brick).send(receiver, kShadowTag, msg.data(), msg.size());
  f.counts.shadow_message_bytes += msg.size();
}

void DistributedRenderer::shadow_pass(Frame& f) {
  inject_fault_at_pass("shadow", ranks_ ? ranks_->rank() : 0);
  on_each_worker([&](int d, int w) {
    const std::vector<int>& senders = f.plan.shadow_senders[w];
    for (size_t i = 0; i < senders.size(); ++i) {
      make_resident(f.residency[d].shadow_pass[i]);
      send_shadow_maps(f, senders[i], f.counts.shadow[d]);
      note_resident_bytes(f, d);
    }
  });
}

// The bricks that shade `b`, in the order the light meets them: translucency's maps
// compose in that order (Plane). Bricks are cells of one rectilinear grid, so a ray that
// crosses a before c steps, on every axis, towards the light's travel direction: the
// centres' projections on it keep that order.
std::vector<int> DistributedRenderer::senders_along_light(const Frame& f, int b) const {
  std::vector<int> senders = f.plan.bricks[b].senders;
  // Shadows only: the maps multiply, in the plan's order (the product's rounding as ever).
  if (!f.scene.light.scattering.on()) return senders;
  const glm::dvec3 p = f.setup.slices.light_dir;
  auto depth = [&](int id) { return glm::dot(0.5 * (bricks_[id].box.lo + bricks_[id].box.hi), p); };
  std::stable_sort(senders.begin(), senders.end(), [&](int x, int y) { return depth(x) < depth(y); });
  return senders;
}

// The map brick `from` sent brick `to` in pass 1. A message that does not decode is an
// error naming both bricks and the sender's rank: a message from another rank is input
// too (issue #14), and "brick 3 (rank 1)" tells the user which process sent it.
Plane DistributedRenderer::receive_shadow_map(const Frame& f, int from, int to, const Rect& grid) {
  Communicator& endpoint = local_->network->endpoint(to);
  const std::vector<uint8_t> bytes = endpoint.recv(from, kShadowTag);
  try {
    return unpack_plane(bytes, options_.wire, grid, f.scene.light.scattering.on() && !options_.local_scattering);
  } catch (const Error& e) {
    throw Error("brick " + std::to_string(to) + ": bad shadow map from " + endpoint.peer_name(from) + ": " + e.what());
  }
}

// Pass 2: light buffers from the received maps, then framelets.
void DistributedRenderer::render_pass(Frame& f) {
  inject_fault_at_pass("render", ranks_ ? ranks_->rank() : 0);
  std::mutex framelets_mutex;
  const Rect grid{0, 0, f.setup.light.res_u, f.setup.light.res_v};
  on_each_worker([&](int d, int w) {
    const std::vector<int>& bricks = f.plan.renders[w];
    for (size_t i = 0; i < bricks.size(); ++i) {
      const int b = bricks[i];
      std::vector<Plane> incoming;
      for (int a : senders_along_light(f, b)) incoming.push_back(receive_shadow_map(f, a, b, grid));
      make_resident(f.residency[d].render_pass[i]);
      Framelet framelet = local_->renderers.at(b)->render(f.setup, incoming, f.counts.render[d]);
      note_resident_bytes(f, d);
      std::lock_guard<std::mutex> lock(framelets_mutex);
      f.framelets[b] = std::move(framelet);
    }
  });
  for (size_t d = 0; d < local_->devices.size(); ++d)
    if (local_->worker_of_device[d] >= 0) local_->resident_lru[d] = f.residency[d].after.lru;
}

// Pass 3: ordered compositing of the framelets, one participant per visible brick.
// Returns the image on the root brick's rank (or on the only brick's), else nothing.
Image DistributedRenderer::composite_pass(Frame& f) {
  inject_fault_at_pass("composite", ranks_ ? ranks_->rank() : 0);
  const FramePlan& plan = f.plan;
  const int width = f.scene.image.width, height = f.scene.image.height;
  std::vector<int> local_bricks;
  for (auto& [id, r] : local_->renderers)
    if (plan.bricks[id].visible) local_bricks.push_back(id);
  f.counts.composite.resize(local_bricks.size());
  Image result;
  run_parallel(int(local_bricks.size()), [&](int i) {
    const int b = local_bricks[i];
    const Framelet& framelet = f.framelets.at(b);
    if (plan.group.size() == 1) {
      Image layer(width, height);
      composite_under(layer, framelet);
      result = std::move(layer);
      return;
    }
    // Only the framelet's rectangle travels into compositing: no full-size layer.
    const std::vector<float> rows = interleave_rgba(framelet);
    const PixelRect valid{framelet.rect.x0, framelet.rect.y0, framelet.rect.x0 + framelet.rect.w,
                          framelet.rect.y0 + framelet.rect.h};
    SubgroupCommunicator group(local_->network->endpoint(b), plan.group);
    Image img = composite_rect(group, width, height, valid, rows.data(), size_t(std::max(0, valid.w())) * 4,
                               plan.bricks[b].eye_position, options_.strategy, plan.root_in_group,
                               *local_->backends.at(b), &f.counts.composite[i], options_.wire);
    if (b == plan.root) result = std::move(img);
  }, [this](const std::string& why) { abort_all(why); });
  return result;
}

// The root brick's rank hands the image to rank 0 (the display) when it is another;
// every other rank returns an empty image.
Image DistributedRenderer::hand_to_rank0(const Frame& f, Image result) {
  const int my_rank = ranks_ ? ranks_->rank() : 0, root_rank = f.plan.root_rank;
  const int width = f.scene.image.width, height = f.scene.image.height;
  // Nothing visible at all: the image is empty (transparent).
  if (f.plan.group.empty() && my_rank == 0) result = Image(width, height);
  if (ranks_ && root_rank != 0) {
    if (my_rank == root_rank) ranks_->send(0, kImageTag, result.rgba.data(), result.rgba.size() * 4);
    if (my_rank == 0) {
      const std::vector<uint8_t> bytes = ranks_->recv(root_rank, kImageTag);
      result = Image(width, height);
      if (bytes.size() != result.rgba.size() * 4) throw Error("final image message has a bad size");
      std::memcpy(result.rgba.data(), bytes.data(), bytes.size());
    }
  }
  if (ranks_ && my_rank != root_rank && my_rank != 0) result = Image();
  return result;
}

nlohmann::json DistributedRenderer::workers_json() const {
  nlohmann::json workers = nlohmann::json::array();
  for (size_t w = 0; w < workers_.size(); ++w) {
    const int count = int(std::count(placement_.worker_of_brick.begin(), placement_.worker_of_brick.end(), int(w)));
    workers.push_back({{"rank", workers_[w].rank}, {"device", workers_[w].local_device},
                       {"speed", workers_[w].speed}, {"bricks", count}});
  }
  return workers;
}

nlohmann::json DistributedRenderer::frame_stats(const Frame& f) const {
  const Frame::Counts& c = f.counts;
  PassStats shadow_total, render_total;
  for (const PassStats& s : c.shadow) shadow_total.add(s);
  for (const PassStats& s : c.render) render_total.add(s);
  const uint64_t bytes = local_->network->remote_bytes_sent() - c.bytes_before;
  // Bytes sent by every rank, gathered on all ranks (small messages, not counted).
  const uint64_t samples = shadow_total.light_samples + render_total.eye_samples + render_total.light_samples;
  // Peak resident memory (VmHWM): what a cluster job must fit per node (issue #13).
  // Busy: how long this rank worked in passes 1 and 2 before it waited at their barrier;
  // CPU: what this process used in each pass (all its threads), whatever shares the cores.
  const auto all_bytes = allgather_values<double>(
      ranks_, {double(bytes), double(c.shadow_bytes), double(samples), double(peak_resident_bytes()),
               ms_between(c.start, c.shadow_worked), ms_between(c.shadow_done, c.render_worked),
               1e3 * (c.cpu_shadow - c.cpu_start), 1e3 * (c.cpu_render - c.cpu_shadow),
               1e3 * (c.cpu_composite - c.cpu_render)}, kStatsTag);
  nlohmann::json per_rank = nlohmann::json::array();
  double all_samples = 0;
  for (const auto& v : all_bytes) {
    per_rank.push_back({{"bytes_sent", v[0]}, {"shadow_bytes_sent", v[1]}, {"samples", v[2]},
                        {"peak_resident_bytes", v[3]},
                        {"busy_ms", {{"shadow_pass", v[4]}, {"render_pass", v[5]}}},
                        {"cpu_ms", {{"shadow_pass", v[6]}, {"render_pass", v[7]}, {"composite_pass", v[8]}}}});
    all_samples += v[2];
  }
  nlohmann::json devs = nlohmann::json::array();
  for (auto& d : local_->devices) devs.push_back(d->info().name);
  double composite_bytes = 0;
  for (const CompositeStats& s : c.composite) composite_bytes += double(s.bytes_sent);
  const SliceSetup& slices = f.setup.slices;
  return {{"method", "slicing"},
          {"device", local_->devices.front()->info().name},
          {"devices", devs},
          {"ranks", ranks_ ? ranks_->size() : 1},
          {"bricks", int(bricks_.size())},
          {"bricks_skipped", f.plan.hidden},
          {"workers", workers_json()},
          {"worker_of_brick", placement_.worker_of_brick},
          {"device_memory", device_memory_json(f)},  // this rank's devices
          // what this frame's group ran, and what was asked for (auto picks by its size)
          {"compositing", composite_strategy_name(resolve_strategy(options_.strategy, int(f.plan.group.size())))},
          {"compositing_option", composite_strategy_name(options_.strategy)},
          {"wire", wire_format_name(options_.wire)},
          {"slices", slices.count},
          {"slice_spacing", slices.spacing},
          {"front_to_back", slices.front_to_back},
          {"light_resolution", f.scene.quality.light_resolution},
          {"samples_counted", options_.brick.count_samples},
          {"samples", samples},  // this rank's
          {"samples_all_ranks", all_samples},
          {"wall_ms", {{"shadow_pass", ms_between(c.start, c.shadow_done)},
                       {"render_pass", ms_between(c.shadow_done, c.render_done)},
                       {"composite_pass", ms_between(c.render_done, c.composite_done)},
                       {"frame", ms_between(c.start, c.composite_done)}}},
          {"shadow_pass", pass_stats_json(shadow_total)},
          {"render_pass", pass_stats_json(render_total)},
          {"bytes_sent_per_rank", per_rank},
          {"composite_bytes_sent_here", composite_bytes},
          {"shadow_map_bytes_sent_here", double(c.shadow_message_bytes.load())}};
}

}  // namespace dtvr
