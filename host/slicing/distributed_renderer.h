// The paper's distributed renderer (§4-§6): the volume's bricks are mapped to workers —
// the OpenCL devices of every rank — by measured speed, and each frame runs in three
// passes:
//   1. every brick sweeps its slices through a light buffer alone and sends the part of
//      its transparency map that matters to each brick after it along the light whose
//      light-space footprint it overlaps;
//   2. every brick multiplies what it received into its light buffer (a kernel on device
//      memory) and renders its framelet;
//   3. the framelets are composited in the eye's visibility order by the selected
//      strategy (chosen by the group's size by default) and gathered on rank 0.
// Who takes part in each pass, who sends to whom and in which order is the frame's plan
// (frame_plan.h), which every rank computes alike; render() builds it and runs the passes.
// A single process (ranks == nullptr) with one or several devices runs the same passes
// with one thread per device, its bricks talking through in-process mailboxes.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/slicing/brick_renderer.h"
#include "host/slicing/frame_plan.h"
#include "host/slicing/shadow_message.h"
#include "comm/wire_format.h"
#include "comm/communicator.h"
#include "comm/compositing.h"
#include "host/core/image.h"
#include "host/core/scene.h"

namespace dtvr {

struct DistributedOptions {
  std::string devices;  // this rank's devices (cl_runtime.h select_devices syntax)
  BrickRendererOptions brick;
  // Chosen by the compositing group's size by default (resolve_strategy: root up to 6
  // framelets, then binary swap or direct send); the paper's pipeline on request.
  CompositeStrategy strategy = CompositeStrategy::Auto;
  bool display_rank = false;     // rank 0 renders no brick, only receives the image
  size_t device_memory_cap = 0;  // bytes of brick voxels resident on a device; 0: no cap
  // Bytes of voxels this rank may hold in host memory; 0: no cap. A volume read on demand
  // keeps none on the host beyond the brick being uploaded, but a CPU device's buffers
  // are host memory: the cap is shared among this rank's CPU devices as their voxel cap.
  // A volume that is held whole (formats not read box by box) must fit under it.
  size_t host_memory_cap = 0;
  bool calibrate = true;         // measure device speeds; else every device counts alike
  // Pass 3's per-step work as kernels on device memory (the paper's §5) instead of on the
  // host. Off by default: framelets are read back to the host after pass 2, so device
  // compositing only adds an upload and a read-back per step.
  bool compose_on_device = false;
  // Shadow maps and framelet pieces on the wire (wire_format.h): sparse is lossless and
  // sends only what is not empty.
  WireFormat wire = WireFormat::Sparse;
  // Translucency across bricks (docs/translucency.md): exact (default) sends each brick's
  // scattered light with its shadow map and composes them, or, with a sideways spread,
  // has each brick sweep the light from the volume's start itself; local is the paper's
  // cheaper scheme, where each brick's scattered light starts at 0 in its own box (only
  // T crosses bricks): seams, and no redundant light sweeps.
  bool local_scattering = false;
};

class DistributedRenderer {
 public:
  // Every rank of `ranks` (nullptr: a single process) constructs one with the same
  // volume and brick counts. Throws dtvr::Error.
  DistributedRenderer(Communicator* ranks, const Volume& volume, const glm::ivec3& bricks,
                      const DistributedOptions& options);
  ~DistributedRenderer();

  // One frame of `scene` (resolved; any camera, light and TF). Returns the image on rank
  // 0 and an empty Image elsewhere; `stats` (may be null) gets this rank's numbers.
  Image render(const Scene& scene, nlohmann::json* stats);
  // What the constructor refuses of a volume (a volume held whole over the host memory
  // cap), for the set-up that every rank agrees on before any renders.
  static void check_volume(const Volume& volume, const DistributedOptions& options);

  const std::vector<Brick>& bricks() const { return bricks_; }
  // worker_of_brick()[b] indexes workers(): {rank, device name, speed}.
  struct Worker {
    int rank;
    int local_device;
    std::string device;
    double speed;
  };
  const std::vector<Worker>& workers() const { return workers_; }
  const std::vector<int>& worker_of_brick() const { return placement_.worker_of_brick; }

 private:
  struct Local;  // this rank's devices, brick renderers, compositing backends, network
  struct Frame;  // one frame: its plan, what the passes produce, what they measure
  bool light_from_volume_start(const Scene& scene) const;
  void find_workers();
  void place_local_bricks();
  void share_value_ranges(const Frame& f);
  void prepare_local_bricks(const Frame& f, std::vector<double>* ranges);
  void prefetch(const std::vector<VoxelRegion>& boxes);
  void check_kept_bytes() const;
  void use_transfer_function(const Scene& scene);
  void plan_residency_here(Frame& f);
  size_t voxel_cap(int local_device) const;
  // Runs fn(local device, its worker) on one thread per device of this rank that is a
  // worker; a failure aborts every brick's endpoint and the ranks so that none waits.
  void on_each_worker(const std::function<void(int, int)>& fn);
  void abort_all(const std::string& why);
  void make_resident(const ResidencyStep& step);
  std::vector<const BrickRenderer*> bricks_on_device(int d) const;
  int voxel_uploads(int d) const;
  void note_resident_bytes(Frame& f, int d) const;
  nlohmann::json device_memory_json(const Frame& f) const;
  void send_shadow_maps(Frame& f, int brick, PassStats& stats);
  void send_shadow_map(Frame& f, int brick, int receiver, Plane& map);
  void shadow_pass(Frame& f);
  Plane receive_shadow_map(const Frame& f, int from, int to, const Rect& grid);
  void render_pass(Frame& f);
  std::vector<int> senders_along_light(const Frame& f, int brick) const;
  Image composite_pass(Frame& f);
  Image hand_to_rank0(const Frame& f, Image result);
  nlohmann::json frame_stats(const Frame& f) const;
  nlohmann::json workers_json() const;

  Communicator* ranks_;
  const Volume& volume_;
  DistributedOptions options_;
  std::vector<Brick> bricks_;
  std::vector<Worker> workers_;
  BrickPlacement placement_;
  std::unique_ptr<Local> local_;
};

}  // namespace dtvr
