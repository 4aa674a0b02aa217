// The per-slice kernel cases of dtvr-micro, each followed by the native baseline of the
// same slice (same fixture, same run), so the report can give their ratio.
#include <functional>

#include "bench/micro_cases.h"
#include "bench/micro_slice.h"
#include "bench/micro_slice_run.h"

namespace dtvr {

namespace {

std::vector<SliceCaseSpec> slice_specs(bool full) {
  std::vector<SliceCaseSpec> specs;
  for (VoxelType t : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32})
    specs.push_back(SliceCaseSpec{512, 128, t});
  if (!full) return specs;
  for (int image : {256, 1024, 2048}) specs.push_back(SliceCaseSpec{image, 128, VoxelType::UInt8});
  for (int volume : {64, 256, 512}) specs.push_back(SliceCaseSpec{512, volume, VoxelType::UInt8});
  return specs;
}

// Bytes the work-items request (not DRAM traffic: most gathers hit the caches): per
// launched pixel the four eye planes read and written, per sample 8 voxels, 8 TF
// entries (sigma, r, g, b at two positions) and 4 light texels.
double eye_bytes(const Rect& r, uint64_t samples, size_t voxel) {
  return 32.0 * r.w * r.h + double(samples) * (8.0 * voxel + 48.0);
}
// Per launched texel its transmittance read and written; per sample 8 voxels, 2 TF entries.
double light_bytes(const Rect& r, uint64_t samples, size_t voxel) {
  return 8.0 * r.w * r.h + double(samples) * (8.0 * voxel + 8.0);
}

// The planes a run takes: as many as make a frame's middle (the first one untimed).
constexpr int kRunPlanes = 17;

// slice_run cases (bench/micro_slice_run.h) of one spec, post-classified and pre-integrated:
// eye plus light samples of 16 consecutive middle planes over the run's span.
void add_run_cases(ClDevice& d, const std::function<SliceFixture&()>& get, const SliceCaseSpec& spec,
                   const KernelTuning& t, const std::string& tuning, std::vector<std::shared_ptr<MicroCase>>& out) {
  for (bool pre : {false, true}) {
    auto c = std::make_shared<MicroCase>();
    c->name = "slice_run/" + spec.label() + (pre ? "/preintegrated" : "/post") + "/planes" +
              std::to_string(kRunPlanes - 1) + tuning;
    c->group = "slice_run";
    c->unit = "samples";
    c->iterations = 15;
    auto run = std::make_shared<std::unique_ptr<SliceRun>>();
    c->prepare = [&d, get, t, pre, run](MicroCase& m) {
      SliceFixture& f = get();
      *run = std::make_unique<SliceRun>(d, f, t, pre, f.middle_slice() - kRunPlanes / 2, kRunPlanes);
      m.items = double((*run)->eye_samples() + (*run)->light_samples());
    };
    c->run = [run] { return (*run)->run(); };
    c->release = [run] { run->reset(); };
    out.push_back(c);
  }
}

}  // namespace

void add_slice_cases(ClDevice& d, const MicroOptions& o, std::vector<std::shared_ptr<MicroCase>>& out) {
  const KernelTuning t = o.tuning;
  const std::string tuning = "/vw" + std::to_string(t.vector_width) + "/" + std::to_string(t.local_x) +
                             "x" + std::to_string(t.local_y);
  for (const SliceCaseSpec& spec : slice_specs(o.full)) {
    // One fixture for the four cases of a spec: made by the first that runs, freed by the last.
    auto fixture = std::make_shared<std::shared_ptr<SliceFixture>>();
    auto get = [&d, fixture, spec]() -> SliceFixture& {
      if (!*fixture) *fixture = std::make_shared<SliceFixture>(d, spec);
      return **fixture;
    };
    const size_t voxel = voxel_type_size(spec.type);
    for (bool eye : {true, false}) {
      const std::string kernel = eye ? "eye_slice" : "light_slice";
      auto k = std::make_shared<MicroCase>();
      auto n = std::make_shared<MicroCase>();
      k->name = kernel + "/" + spec.label() + tuning;
      n->name = "native_" + kernel + "/" + spec.label();
      k->group = "slice";
      n->group = "native";
      k->unit = n->unit = "samples";
      k->iterations = n->iterations = 21;  // the machine is shared: more runs, steadier medians
      k->native_case = n->name;
      k->prepare = [get, t, eye, voxel](MicroCase& c) {
        SliceFixture& f = get();
        const int m = f.middle_slice();
        const Rect r = eye ? f.eye_rect(m) : f.light_rect_of(m);
        const uint64_t samples = eye ? f.eye_samples(m, t) : f.light_samples(m, t);
        c.items = double(samples);
        c.bytes = eye ? eye_bytes(r, samples, voxel) : light_bytes(r, samples, voxel);
        c.flops = double(samples) * (eye ? kEyeSampleFlops : kLightSampleFlops);
        eye ? f.run_eye(m, t) : f.run_light(m, t);  // warm-up
      };
      k->run = [get, t, eye] {
        SliceFixture& f = get();
        return eye ? f.run_eye(f.middle_slice(), t) : f.run_light(f.middle_slice(), t);
      };
      // The native case does the same samples; it takes the kernel case's counts.
      std::weak_ptr<MicroCase> counted = k;
      n->prepare = [get, eye, counted](MicroCase& c) {
        if (auto kc = counted.lock()) {
          c.items = kc->items;
          c.bytes = kc->bytes;
          c.flops = kc->flops;
        }
        SliceFixture& f = get();
        eye ? f.run_native_eye(f.middle_slice()) : f.run_native_light(f.middle_slice());
      };
      n->run = [get, eye] {
        SliceFixture& f = get();
        return eye ? f.run_native_eye(f.middle_slice()) : f.run_native_light(f.middle_slice());
      };
      // The baseline on one thread too: on a shared machine a preempted thread stalls
      // the all-core loop, so this shows how much of the gap is scheduling.
      auto n1 = std::make_shared<MicroCase>(*n);
      n1->name = "native1_" + kernel + "/" + spec.label();
      n1->run = [get, eye] {
        SliceFixture& f = get();
        return eye ? f.run_native_eye(f.middle_slice(), 1) : f.run_native_light(f.middle_slice(), 1);
      };
      out.push_back(k);
      out.push_back(n);
      out.push_back(n1);
    }
    if (spec.type != VoxelType::Float32) add_run_cases(d, get, spec, t, tuning, out);
    auto last_release = out.back()->release;
    out.back()->release = [fixture, last_release] {
      if (last_release) last_release();
      fixture->reset();
    };
  }
}

}  // namespace dtvr
