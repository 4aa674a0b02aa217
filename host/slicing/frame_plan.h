// The plan of one frame of the distributed renderer (distributed_renderer.h): who takes
// part, who sends a shadow map to whom in pass 1 and over which region, in which order
// each worker renders its bricks, the eye's compositing order and group of pass 3, and
// which brick voxels each device uploads and releases under a memory cap.
//
// It is pure: no device, no message, no thread. Every rank computes it alike from the
// same inputs, which is how the ranks agree on who sends what to whom without asking,
// and what lets the plan be tested without a device.
#pragma once
#include <cstddef>
#include <vector>

#include "host/slicing/brick.h"
#include "host/slicing/frame_setup.h"
#include "host/slicing/slice_geometry.h"

namespace dtvr {

// Whether each brick can show anything under `tf` (brick_visible). A hidden brick takes
// part in no pass: no shadow map, no framelet, no message.
std::vector<char> visible_bricks(const std::vector<Brick>& bricks, const Volume& volume,
                                 const TransferFunction& tf, int table_size);

// Front-to-back order of all the bricks for the eye (pass 3's compositing order).
std::vector<int> eye_order(const std::vector<Brick>& bricks, const FrameSetup& frame);

// Where the bricks live: worker_of_brick[b] indexes the job's workers (its OpenCL
// devices), rank_of_worker[w] is the rank that holds worker w.
struct BrickPlacement {
  std::vector<int> worker_of_brick;
  std::vector<int> rank_of_worker;
  int rank_of_brick(int b) const { return rank_of_worker[worker_of_brick[b]]; }
};

// One pass-1 message: the sender's transparency map over `region` of the light grid
// (the receiver's light buffer), leaving out the samples inside `exclude` (the
// receiver's light box: beyond the point where a texel's ray enters it, the receiver
// sweeps the light itself, slice by slice).
struct ShadowMapSend {
  int receiver = -1;
  Rect region;
  Box exclude;
};

struct BrickPlan {
  bool visible = false;
  Box light_box;    // the region its pass-2 light sweep covers (brick_light_box)
  Rect light_rect;  // its light buffer on the light grid
  std::vector<ShadowMapSend> sends;  // pass 1, by increasing receiver
  std::vector<int> senders;          // pass 2: whose maps it multiplies in, in this order
  int eye_position = -1;             // pass 3: its place front to back; -1 when hidden
};

struct FramePlan {
  std::vector<BrickPlan> bricks;  // by brick id
  int hidden = 0;                 // bricks the TF hides
  std::vector<int> eye_order;     // the visible bricks, front to back
  // Pass 3's compositing group: the visible bricks by increasing id (the group's ranks).
  // Its root ends with the image: the first of them on rank 0, else the first of all,
  // whose rank then hands the image on to rank 0. root is -1 when nothing is visible.
  std::vector<int> group;
  int root = -1;
  int root_in_group = -1;
  int root_rank = 0;
  // Per worker, by increasing brick id: the visible bricks it renders in pass 2, and
  // those of them that send shadow maps in pass 1.
  std::vector<std::vector<int>> renders, shadow_senders;
};

// The plan of a frame of `bricks` (visible[b]: visible_bricks) placed by `placement`.
FramePlan make_frame_plan(const FrameSetup& frame, const std::vector<Brick>& bricks,
                          const std::vector<char>& visible, const BrickPlacement& placement);

// One device's brick memory between frames. A brick's voxels go up on first use; under
// a cap the least recently used ones make room. lru holds the bricks the device has
// used, least recently first (a brick in it may have lost its copy: a wider ghost layer
// drops it); voxel_bytes and resident are by brick id (bricks of other devices: 0).
struct DeviceMemory {
  std::vector<int> lru;
  std::vector<size_t> voxel_bytes;
  std::vector<char> resident;
};

// Before a pass works on `brick`: the bricks whose voxels to release first (oldest
// first), and whether the brick's voxels must then be uploaded.
struct ResidencyStep {
  int brick = -1;
  std::vector<int> release;
  bool upload = false;
};

struct ResidencyPlan {
  std::vector<ResidencyStep> shadow_pass, render_pass;  // one per brick the pass works on
  DeviceMemory after;                                    // the memory as the frame ends
};

// The steps of a device that works on `shadow_bricks` in pass 1, then `render_bricks`
// in pass 2, within `cap` bytes of voxels (0: no cap; a brick larger than the cap still
// goes up, alone). A brick that is resident stays, and releases nothing.
ResidencyPlan plan_residency(const std::vector<int>& shadow_bricks, const std::vector<int>& render_bricks,
                             DeviceMemory memory, size_t cap);

}  // namespace dtvr
