// A run of consecutive slices as a frame's eye pass runs them (BrickRenderer::sweep): for
// each plane eye_slice and then light_slice, all enqueued without a host wait, with the
// renderer's own kernels and buffers (SliceKernels, BrickBuffers), post-classified or
// pre-integrated. dtvr-micro's per-slice cases time one launch from pristine buffers after
// a host wait; on PoCL's pthread device that launch often runs on one thread only (the
// second is still asleep or queued behind the first, docs/performance.md "Why one slice
// does not scale"), while a frame keeps both busy. This is the frame's figure.
#pragma once
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "bench/micro_slice.h"
#include "host/slicing/brick_buffers.h"
#include "host/slicing/slice_kernels.h"

namespace dtvr {

class SliceRun {
 public:
  // Planes [first, first + count) of `f`'s frame; the first one's launches are queued but
  // not timed (they start the queue, and with pre-integration give the second plane its
  // previous samples, as in the middle of a frame).
  SliceRun(ClDevice& device, SliceFixture& f, const KernelTuning& t, bool preintegrated, int first, int count);
  // One run from the start values (eye planes 0, light 1, no previous samples): seconds
  // from the second plane's first launch starting to the last launch ending.
  double run();
  // Eye and light samples of the timed planes (counted by kernels built with COUNT_SAMPLES).
  uint64_t eye_samples() const { return eye_samples_; }
  uint64_t light_samples() const { return light_samples_; }
  // The timed launches' own device times summed (the rest of run() is gaps between them), s.
  double last_eye_s() const { return eye_s_; }
  double last_light_s() const { return light_s_; }
  // The last run's timed launches in queue order: (start, end) in the device's profiling
  // clock, ns (bench/slice_threads.py lines them up with the scheduler's trace).
  const std::vector<std::pair<uint64_t, uint64_t>>& last_launches() const { return launches_; }

 private:
  double sweep(SliceKernels& k, bool counted);

  ClDevice& device_;
  SliceFixture& f_;
  KernelTuning tuning_;
  bool preintegrated_;
  int first_, count_;
  BrickBuffers buffers_;
  std::unique_ptr<SliceKernels> timed_, counting_;
  uint64_t eye_samples_ = 0, light_samples_ = 0;
  double eye_s_ = 0, light_s_ = 0;
  std::vector<std::pair<uint64_t, uint64_t>> launches_;
};

}  // namespace dtvr
