// The per-sample work of the slice kernels as native C++ on the host's cores: the yardstick
// the OpenCL kernels are measured against (issue #5). Same maths as kernels/slice.cl,
// sample for sample (trilinear voxel sample with clamped coordinates, linear TF lookup of
// the SoA tables, bilinear light-buffer lookup, opacity from the extinction coefficient,
// front-to-back "under" or back-to-front "over" compositing), written branch-free so
// that GCC vectorizes the pixel loop (narrow voxels are gathered as 32-bit words, expf
// comes from glibc's libmvec). Compiled on its own with -O3 -march=native
// -mprefer-vector-width=512 -fno-trapping-math -fno-math-errno -fopenmp
// (../shared/POCL.md: without -fno-trapping-math GCC leaves the loop scalar), and run on
// all cores with OpenMP (OMP_NUM_THREADS to change; dtvr-micro sets passive waiting).
#pragma once
#include "kernels/dtvr_shared.h"
#include "host/slicing/slice_geometry.h"
#include "host/core/volume.h"

namespace dtvr {

// Host twins of one brick's device buffers (layouts of kernels/slice.cl).
struct NativeSliceBuffers {
  const FrameParams* params = nullptr;  // exclusions must be 0
  VoxelType voxel_type = VoxelType::UInt8;  // UInt8, UInt16 or Float32 (the device types)
  const void* voxels = nullptr;  // buf_dims voxels, then at least 4 bytes of padding
  const float *tf_sigma = nullptr, *tf_r = nullptr, *tf_g = nullptr, *tf_b = nullptr;
  float* light = nullptr;
  float *eye_r = nullptr, *eye_g = nullptr, *eye_b = nullptr, *eye_a = nullptr;
  int threads = 0;  // 0: all (OpenMP's maximum)
};

// eye_slice for the pixels `pixels` (in framelet coordinates, inside the framelet).
// Returns seconds from the first thread starting to the last finishing (as a kernel's
// profiling interval: waking the threads is not counted).
double native_eye_slice(const NativeSliceBuffers& b, float position, const Rect& pixels);
// light_slice for the texels `texels` (in light-rectangle coordinates); seconds as above.
double native_light_slice(const NativeSliceBuffers& b, float position, const Rect& texels);
// Threads the native loops use (OpenMP's maximum).
int native_threads();

}  // namespace dtvr
