// One per-slice kernel case of dtvr-micro: the embedded default scene (head phantom,
// default camera and light) at a chosen image size, volume size and voxel type, as one
// brick, with the device buffers of kernels/slice.cl and their host twins for the native
// baseline. The timed work is the middle slice of the frame: eye_slice over the pixels its
// polygon projects to, light_slice over the texels, as BrickRenderer::sweep launches them.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/cl/cl_runtime.h"
#include "host/slicing/frame_setup.h"
#include "bench/native_baseline.h"
#include "host/core/scene.h"
#include "host/core/transfer_function.h"
#include "host/cl/tuning.h"
#include "host/core/volume.h"
#include "host/slicing/brick.h"

namespace dtvr {

struct SliceCaseSpec {
  int image = 512;   // image width = height = light resolution
  int volume = 128;  // voxels per side (the world box stays that of the 128^3 default)
  VoxelType type = VoxelType::UInt8;  // UInt8, UInt16 or Float32
  std::string label() const;  // "img512/vol128/uint8"
};

// The head phantom at `spec` as `spec.type` (uint16 and float32 hold the same 0..255 values).
Volume slice_case_volume(const SliceCaseSpec& spec);

class SliceFixture {
 public:
  SliceFixture(ClDevice& device, const SliceCaseSpec& spec);
  const SliceCaseSpec& spec() const { return spec_; }
  const FrameParams& params() const { return params_; }
  const Volume& volume() const { return volume_; }
  const Brick& brick() const { return brick_; }  // the whole volume
  const TransferTable& table() const { return table_; }
  float position(int k) const { return float(frame_.slices.position(k)); }
  int slice_count() const { return frame_.slices.count; }
  int middle_slice() const { return frame_.slices.count / 2; }
  // Pixels (framelet coordinates) and texels (light-rectangle coordinates) of slice k.
  Rect eye_rect(int k) const;
  Rect light_rect_of(int k) const;

  // One launch of the kernel on slice k from the pristine buffers (eye planes of zeros,
  // light of ones; restored before each launch, untimed). Returns the device time in s.
  double run_eye(int k, const KernelTuning& t);
  double run_light(int k, const KernelTuning& t);
  // The launch behind run_eye (eye) or run_light, finished: its event (none for a slice
  // that covers no pixels); `count`: the sample-counting build.
  cl::Event timed_launch(bool eye, int k, const KernelTuning& t, bool count = false);
  // Samples the kernels take on slice k (counted on the device with COUNT_SAMPLES=1).
  uint64_t eye_samples(int k, const KernelTuning& t);
  uint64_t light_samples(int k, const KernelTuning& t);
  // The same work natively (native_baseline.h) from the same pristine buffers; s from
  // the first thread starting to the last finishing.
  double run_native_eye(int k, int threads = 0);  // threads 0: all
  double run_native_light(int k, int threads = 0);
  // Queues kernel k over framelet (light-rectangle) pixels r in BrickRenderer::sweep's
  // launch shape for tuning t; no wait. Throws dtvr::Error for an empty r.
  cl::Event enqueue(cl::Kernel& k, const Rect& r, const KernelTuning& t);
  // Results of the last run, read back: eye planes (R, G, B, A) and light buffer.
  std::vector<float> device_eye(int plane);
  std::vector<float> device_light();
  const std::vector<float>& native_eye(int plane) const { return host_eye_[plane]; }
  const std::vector<float>& native_light() const { return host_light_; }
  size_t voxel_bytes() const { return voxels_.size() - kPadding; }

 private:
  static constexpr size_t kPadding = kVoxelPadding;  // narrow voxels read as words (kernels, native_baseline.h)
  cl::Kernel kernel(const char* name, const KernelTuning& t, bool count);
  void restore();
  // The host twins reset as restore() resets the device buffers.
  NativeSliceBuffers pristine_host_buffers(int threads);

  ClDevice& device_;
  SliceCaseSpec spec_;
  Scene scene_;
  Volume volume_;
  FrameSetup frame_;
  Brick brick_;
  Box box_;
  FrameParams params_{};
  TransferTable table_;
  std::vector<uint8_t> voxels_;
  cl::Buffer d_voxels_, d_sigma_, d_r_, d_g_, d_b_, d_light_, d_eye_[4], d_counts_;
  cl::Buffer d_zero_, d_ones_;
  std::vector<float> host_eye_[4], host_light_;
};

}  // namespace dtvr
