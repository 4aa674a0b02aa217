// The per-slice kernel cases of dtvr-micro, each followed by the native baseline of the
// same slice (same fixture, same run), so the report can give their ratio.
#include "bench/micro_cases.h"
#include "bench/micro_slice.h"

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
      if (!eye) n1->release = [fixture] { fixture->reset(); };
      out.push_back(k);
      out.push_back(n);
      out.push_back(n1);
    }
  }
}

}  // namespace dtvr
