#include "host/slicing/slice_kernels.h"

#include "host/core/error.h"
#include "host/slicing/brick.h"

namespace dtvr {

SliceKernels::SliceKernels(ClDevice& device, VoxelType voxels, int vector_width, bool count_samples,
                           bool half_buffers)
    : device_(device), vector_width_(vector_width) {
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
  const std::string mode = preintegrated_ ? " -DPREINTEGRATED=1" : "";
  eye_ = KernelArgs(device_.kernel(file_, defines_ + mode, "eye_slice"));
  light_ = KernelArgs(device_.kernel(file_, defines_ + mode, "light_slice"));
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
}

void SliceKernels::bind_light(BrickBuffers& buffers, const LightPlanes& light) {
  light_.set("vol", buffers.voxels());
  light_.set("tf_sigma", buffers.table().sigma);
  light_.set("light", *light.values);
  light_.set("counts", *light.counts);
  if (!preintegrated_) return;
  light_.set("light_prev", *light.previous);
  light_.set("cum_sigma", buffers.cumulative().sigma);
}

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
