#include "bench/micro_slice_run.h"

#include <vector>

namespace dtvr {

SliceRun::SliceRun(ClDevice& device, SliceFixture& f, const KernelTuning& t, bool preintegrated, int first,
                   int count)
    : device_(device), f_(f), tuning_(t), preintegrated_(preintegrated), first_(first), count_(count),
      buffers_(device, false) {
  buffers_.upload_voxels(f.volume(), f.brick());
  buffers_.set_table(f.table());
  for (bool counted : {false, true}) {
    auto k = std::make_unique<SliceKernels>(device, f.volume().type, t.vector_width, counted, false);
    k->use_preintegration(preintegrated);
    k->bind_params(f.params());
    (counted ? counting_ : timed_) = std::move(k);
  }
  sweep(*counting_, true);
  sweep(*timed_, false);  // warm-up: PoCL compiles each launch shape on first use
}

double SliceRun::run() { return sweep(*timed_, false); }

double SliceRun::sweep(SliceKernels& k, bool counted) {
  const FrameParams& P = f_.params();
  const size_t ne = size_t(P.frame_w) * P.frame_h, nl = size_t(P.lrect_w) * P.lrect_h;
  const LightPlanes light = buffers_.light_planes(nl, preintegrated_, counted);
  const EyePlanes eye = buffers_.eye_planes(ne, preintegrated_, counted);
  k.bind_light(buffers_, light);
  k.bind_eye(buffers_, light, eye);
  cl::CommandQueue& q = device_.queue();
  q.finish();
  std::vector<cl::Event> eye_events, light_events;
  for (int p = first_; p < first_ + count_; ++p) {
    if (counted && p == first_ + 1) {  // count the timed planes only
      q.enqueueFillBuffer(*eye.counts, cl_int(0), 0, ne * 4);
      q.enqueueFillBuffer(*light.counts, cl_int(0), 0, nl * 4);
    }
    k.eye().set("position", f_.position(p));
    eye_events.push_back(f_.enqueue(k.eye().kernel(), f_.eye_rect(p), tuning_));
    k.light().set("position", f_.position(p));
    light_events.push_back(f_.enqueue(k.light().kernel(), f_.light_rect_of(p), tuning_));
  }
  q.finish();
  if (counted) {
    eye_samples_ = buffers_.sum_counts(*eye.counts, ne);
    light_samples_ = buffers_.sum_counts(*light.counts, nl);
    return 0;
  }
  eye_s_ = light_s_ = 0;
  launches_.clear();
  for (size_t i = 1; i < eye_events.size(); ++i) {
    eye_s_ += event_span_ms(eye_events[i], eye_events[i]) * 1e-3;
    light_s_ += event_span_ms(light_events[i], light_events[i]) * 1e-3;
    for (const cl::Event* e : {&eye_events[i], &light_events[i]})
      launches_.push_back({e->getProfilingInfo<CL_PROFILING_COMMAND_START>(), e->getProfilingInfo<CL_PROFILING_COMMAND_END>()});
  }
  return event_span_ms(eye_events[1], light_events.back()) * 1e-3;
}

}  // namespace dtvr
