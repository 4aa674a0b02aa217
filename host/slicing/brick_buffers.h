// The device memory of one brick renderer: the brick's voxels (resident on demand, so a
// device can stream more bricks than fit), the transfer-function tables the kernels look
// up (and their running integrals for pre-integrated classification), and the per-pass
// planes: the light buffer (with translucency its scattered light too), the framelet's
// four channels, sample counts and pre-integration's previous samples. The
// planes grow on demand (contents not kept) and hold float or IEEE half values
// (kernels/buffer_storage.h).
#pragma once
#include <cstdint>

#include <CL/opencl.hpp>

#include "host/cl/cl_runtime.h"
#include "host/core/transfer_function.h"
#include "host/core/volume.h"
#include "host/slicing/brick.h"
#include "kernels/dtvr_shared.h"

namespace dtvr {

// A TF table on the device, one buffer per channel (kernels read structure of arrays).
struct DeviceTable {
  cl::Buffer sigma, r, g, b;
};

// The planes of one pass over `n` pixels (texels), filled with their start values.
// `previous` (pre-integration's previous TF coordinate) is null without pre-integration.
// With translucency (SPEC §2b, kernels/scattering.h) also the scattered light of each
// channel, in two sets that the spread steps alternate between (`scattered` is where
// each slice starts and ends), and the light kernel's extinction per texel.
struct LightPlanes {
  cl::Buffer* values = nullptr;  // transmittance, from 1
  cl::Buffer* counts = nullptr;  // samples taken (int), from 0 when counted
  cl::Buffer* previous = nullptr;
  cl::Buffer* scattered[3] = {};  // S_r, S_g, S_b, from 0; null without translucency
  cl::Buffer* spread_to[3] = {};  // the other set
  cl::Buffer* sigma = nullptr;    // float extinction of the last light slice
  size_t n = 0;
};
struct EyePlanes {
  cl::Buffer* rgba[4] = {};  // premultiplied colour and opacity, from 0
  cl::Buffer* counts = nullptr;
  cl::Buffer* previous = nullptr;
  size_t n = 0;
};

class BrickBuffers {
 public:
  BrickBuffers(ClDevice& device, bool half_planes);

  bool resident() const { return resident_; }
  // How many times the voxels went up to the device (what a memory cap makes stream).
  int uploads() const { return uploads_; }
  // Uploads the brick's buffer range unless resident. Throws dtvr::Error when the device
  // cannot hold it.
  void upload_voxels(const Volume& volume, const Brick& brick);
  void release_voxels();
  const cl::Buffer& voxels() const { return voxels_; }

  void set_table(const TransferTable& table);
  int table_size() const { return int(table_.sigma.size()); }
  double max_sigma() const;  // the table's largest extinction (0 for an empty table)
  const DeviceTable& table() const { return lookup_; }
  // The running integrals of the table (make_cumulative_table), computed and uploaded
  // on the first call after set_table.
  const DeviceTable& cumulative();

  // The pass's planes; with `counted` the counts start from 0 (else they are only bound).
  // `maps` transmittance planes of n texels each, one after another (pass 1's maps for
  // several receivers in one sweep); the other planes are one each.
  LightPlanes light_planes(size_t n, bool preintegrated, bool counted, bool scattering = false, int maps = 1);
  EyePlanes eye_planes(size_t n, bool preintegrated, bool counted);
  // n values from element `first` of `plane`.
  void read_plane(cl::Buffer& plane, size_t n, float* out, size_t first = 0);
  void write_plane(cl::Buffer& plane, const std::vector<float>& values);  // float or half
  uint64_t sum_counts(cl::Buffer& counts, size_t n);  // on the host (stats only)

 private:
  // A device buffer that grows on demand (contents not kept).
  struct Scratch {
    cl::Buffer buffer;
    size_t capacity = 0;  // bytes
    cl::Buffer& at_least(cl::Context& ctx, size_t n, size_t element_bytes);
  };
  struct PassScratch {
    Scratch values[4], counts, previous;
  };
  size_t plane_bytes() const { return half_ ? 2 : 4; }  // per value
  void fill_plane(cl::Buffer& b, float value, size_t n);
  // Sizes `s`'s counts and `channels` value planes (and previous samples) for n values.
  void size_pass(PassScratch& s, int channels, size_t n, bool preintegrated, bool counted);

  ClDevice& device_;
  bool half_;
  cl::Buffer voxels_;
  bool resident_ = false;
  int uploads_ = 0;
  TransferTable table_;  // host copy, for the running integrals
  DeviceTable lookup_, cumulative_;
  bool cumulative_current_ = false;
  PassScratch light_, eye_;
  Scratch scattered_[6], sigma_;  // translucency: two sets of S_rgb, the extinction
};

}  // namespace dtvr
