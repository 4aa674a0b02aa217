#include "host/slicing/slice_kernels.h"

#include <vector>

#include "host/core/error.h"
#include "host/slicing/brick.h"

namespace dtvr {

SliceKernels::SliceKernels(ClDevice& device, VoxelType voxels, int vector_width, bool count_samples,
                           bool half_buffers)
    : device_(device), vector_width_(vector_width), half_buffers_(half_buffers) {
  if (vector_width != 1 && vector_width != 4 && vector_width != 8 && vector_width != 16)
    throw Error("vector width must be 1, 4, 8 or 16, got " + std::to_string(vector_width));
  file_ = "slice.cl";
  defines_ = std::string("-DVOXEL_T=") + device_voxel_type(voxels) + " -DCOUNT_SAMPLES=" +
             (count_samples ? "1" : "0") + " -DVW=" + std::to_string(vector_width);
  const std::string storage = half_buffers ? " -DBUFFER_HALF=1" : "";
  defines_ += storage;
  build();
  multiply_ = KernelArgs(device_.kernel("shadow.cl", storage, "multiply_rect"));
}

void SliceKernels::build() {
  const std::string mode = std::string(preintegrated_ ? " -DPREINTEGRATED=1" : "") +
                           (scattering_ ? " -DSCATTERING=1" : "") +
                           (preintegrated_ && sub_samples_ > 1 ? " -DSUB_SAMPLES=" + std::to_string(sub_samples_) : "");
  eye_warm_ = light_warm_ = false;
  eye_ = KernelArgs(device_.kernel(file_, defines_ + mode, "eye_slice"));
  light_ = KernelArgs(device_.kernel(file_, defines_ + mode, "light_slice"));
  if (!scattering_) return;
  for (KernelArgs& k : spread_) k = KernelArgs(device_.kernel(file_, defines_ + mode, "spread_block"));
}

void SliceKernels::use_scattering(bool on) {
  if (on == scattering_) return;
  scattering_ = on;
  build();
}

void SliceKernels::use_sub_samples(int n) {
  if (n == sub_samples_) return;
  sub_samples_ = n;
  if (preintegrated_) build();
}

void SliceKernels::use_preintegration(bool on) {
  if (on == preintegrated_) return;
  preintegrated_ = on;
  build();
}

void SliceKernels::bind_params(const FrameParams& P) {
  // By value at every width: from a __constant buffer the one-lane light kernel was
  // 1.06-1.12x slower (bench/results/kernel_unification.json).
  eye_.set_bytes("params", sizeof(FrameParams), &P);
  light_.set_bytes("params", sizeof(FrameParams), &P);
  if (!scattering_) return;
  for (KernelArgs& k : spread_) k.set_bytes("params", sizeof(FrameParams), &P);
}

void SliceKernels::warm_launch_variants(cl::CommandQueue& queue, const FrameParams& P, bool eye, int lx, int ly) {
  const bool warm_eye = eye && !eye_warm_;
  if (light_warm_ && !warm_eye) return;
  FrameParams empty = P;
  empty.frame_w = empty.frame_h = empty.lrect_w = empty.lrect_h = 0;
  bind_params(empty);
  std::vector<cl::Kernel*> kernels;
  if (!light_warm_) {  // the light kernel and the spread steps: bound in every pass
    light_.set("position", 0.0f);
    kernels.push_back(&light_.kernel());
    if (scattering_) set_spread_region(empty, Rect{}, Rect{});
  }
  if (warm_eye) {
    eye_.set("position", 0.0f);
    kernels.push_back(&eye_.kernel());
  }
  for (cl::Kernel* k : kernels)
    for (int offset : {0, lx})
      queue.enqueueNDRangeKernel(*k, cl::NDRange(size_t(offset), 0), cl::NDRange(size_t(lx), size_t(ly)),
                                 cl::NDRange(size_t(lx), size_t(ly)));
  if (scattering_ && !light_warm_)  // the spread steps launch at offset 0 only, in their own shape
    for (KernelArgs& k : spread_) {
      k.set("steps", 0);
      const size_t group = size_t(spread_group());
      queue.enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(group, 1), cl::NDRange(group, 1));
    }
  queue.finish();
  bind_params(P);
  light_warm_ = true;
  eye_warm_ = eye_warm_ || warm_eye;
}

void SliceKernels::bind_light(BrickBuffers& buffers, const LightPlanes& light) {
  light_.set("vol", buffers.voxels());
  light_.set("tf_sigma", buffers.table().sigma);
  light_.set("light", *light.values);
  light_.set("counts", *light.counts);
  if (scattering_) {
    light_.set("scat_r", *light.scattered[0]);
    light_.set("scat_g", *light.scattered[1]);
    light_.set("scat_b", *light.scattered[2]);
    light_.set("light_sigma", *light.sigma);
    bind_spread_planes(light);
  }
  if (!preintegrated_) return;
  light_.set("light_prev", *light.previous);
  light_.set("cum_sigma", buffers.cumulative().sigma);
}

void SliceKernels::bind_spread_planes(const LightPlanes& light) {
  const char* in[3] = {"in_r", "in_g", "in_b"};
  const char* out[3] = {"out_r", "out_g", "out_b"};
  for (int c = 0; c < 3; ++c) {
    sets_[0][c] = light.scattered[c];
    sets_[1][c] = light.spread_to[c];
  }
  for (int k = 0; k < 2; ++k) {
    spread_[k].set("light_sigma", *light.sigma);
    for (int c = 0; c < 3; ++c) {
      spread_[k].set(in[c], *sets_[k][c]);
      spread_[k].set(out[c], *sets_[1 - k][c]);
    }
  }
  held_ = 0;
}

void SliceKernels::bind_scattered_set(int set) {
  const char* names[3] = {"scat_r", "scat_g", "scat_b"};
  for (int c = 0; c < 3; ++c) {
    light_.set(names[c], *sets_[set][c]);
    eye_.set(names[c], *sets_[set][c]);
  }
  held_ = set;
}

void SliceKernels::spread_done() { bind_scattered_set(1 - held_); }

void SliceKernels::end_sweep(cl::CommandQueue& queue, size_t texels) {
  if (!scattering_ || held_ == 0) return;
  const size_t bytes = texels * (half_buffers_ ? 2 : 4);
  for (int c = 0; c < 3; ++c) queue.enqueueCopyBuffer(*sets_[1][c], *sets_[0][c], 0, 0, bytes);
  bind_scattered_set(0);
}

void SliceKernels::set_spread_region(const FrameParams& P, const Rect& swept, const Rect& written) {
  for (KernelArgs& k : spread_) {
    k.set("x0", swept.x0 - P.lrect_x0);
    k.set("y0", swept.y0 - P.lrect_y0);
    k.set("x1", swept.x0 + swept.w - P.lrect_x0);
    k.set("y1", swept.y0 + swept.h - P.lrect_y0);
    k.set("wx0", written.x0 - P.lrect_x0);
    k.set("wy0", written.y0 - P.lrect_y0);
    k.set("wx1", written.x0 + written.w - P.lrect_x0);
    k.set("wy1", written.y0 + written.h - P.lrect_y0);
  }
}

int SliceKernels::spread_group() const { return DTVR_SPREAD_GROUP(vector_width_); }

void SliceKernels::bind_eye(BrickBuffers& buffers, const LightPlanes& light, const EyePlanes& eye) {
  const DeviceTable& table = buffers.table();
  eye_.set("vol", buffers.voxels());
  eye_.set("tf_sigma", table.sigma);
  eye_.set("tf_r", table.r);
  eye_.set("tf_g", table.g);
  eye_.set("tf_b", table.b);
  eye_.set("light", *light.values);
  eye_.set("eye_r", *eye.rgba[0]);
  eye_.set("eye_g", *eye.rgba[1]);
  eye_.set("eye_b", *eye.rgba[2]);
  eye_.set("eye_a", *eye.rgba[3]);
  eye_.set("counts", *eye.counts);
  if (scattering_) {
    eye_.set("scat_r", *light.scattered[0]);
    eye_.set("scat_g", *light.scattered[1]);
    eye_.set("scat_b", *light.scattered[2]);
  }
  if (!preintegrated_) return;
  const DeviceTable& cumulative = buffers.cumulative();
  eye_.set("eye_prev", *eye.previous);
  eye_.set("cum_sigma", cumulative.sigma);
  eye_.set("cum_r", cumulative.r);
  eye_.set("cum_g", cumulative.g);
  eye_.set("cum_b", cumulative.b);
}

void SliceKernels::bind_multiply(cl::Buffer& light, int light_w, cl::Buffer& map, const Rect& at) {
  multiply_.set("light", light);
  multiply_.set("light_w", light_w);
  multiply_.set("map", map);
  multiply_.set("x0", at.x0);
  multiply_.set("y0", at.y0);
  multiply_.set("w", at.w);
  multiply_.set("h", at.h);
}

}  // namespace dtvr
