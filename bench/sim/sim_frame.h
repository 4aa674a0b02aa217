// One simulated frame of dtvr's three passes (dtvr-sim): the messages of
// DistributedRenderer::render (host/slicing/distributed_renderer.cpp) made by dtvr's own
// code — the frame plan says who sends a shadow map to whom over which rectangle, the
// maps travel as pack_plane messages over a BrickNetwork, pass 3 is comm/compositing.h's
// composite() with the host compose backend on each brick's layer — while the kernels
// are replaced by kernel_model.h's time. Timed with the simulated clock at the points the
// renderer times (barriers between the passes).
#pragma once
#include <cstdint>

#include "bench/sim/kernel_model.h"
#include "bench/sim/sim_job.h"
#include "comm/brick_network.h"

namespace dtvr {

struct SimFrameTimes {
  // Rank 0's view, as dtvr orbit reports it: from the first barrier to the image on rank 0.
  double frame_ms = 0, pass1_ms = 0, pass2_ms = 0, pass3_ms = 0;
  double gather_ms = 0;  // of pass 3: the gather on the root and the hand-over to rank 0
  // This rank's: payload bytes sent (every message), of which pass 1's and pass 3's.
  uint64_t bytes_sent = 0, pass1_bytes = 0, pass3_bytes = 0;
  int pass1_messages = 0;   // maps this rank sent
  int composite_steps = 0;  // compositing rounds of this rank's brick, gather included
  double device_ms = 0;     // modelled kernel time of this rank's bricks, passes 1 and 2
  double pass2_device_ms = 0;  // of which pass 2's
  KernelWork work;          // what the kernels would have launched, passes 1 and 2
};

// Every rank calls it with the same scene (the view of frame `index` of the run).
SimFrameTimes simulate_frame(const SimJob& job, const Scene& scene, int index, CompositeStrategy strategy,
                             Communicator& ranks, BrickNetwork& network, const DeviceModel& device);

}  // namespace dtvr
