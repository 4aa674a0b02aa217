#include "host/slicing/brick_buffers.h"

#include <algorithm>
#include <string>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "host/core/error.h"

namespace dtvr {

// Pre-integration's "no previous sample" in the previous-sample planes (any negative
// value; TF coordinates are in [0, 1], see kernels/sampling.h).
constexpr float kNoPrevious = -1.0f;

cl::Buffer& BrickBuffers::Scratch::at_least(cl::Context& ctx, size_t n, size_t element_bytes) {
  const size_t bytes = std::max<size_t>(n * element_bytes, 4);
  if (bytes > capacity) {
    capacity = bytes;
    buffer = cl::Buffer(ctx, CL_MEM_READ_WRITE, capacity);
  }
  return buffer;
}

BrickBuffers::BrickBuffers(ClDevice& device, bool half_planes) : device_(device), half_(half_planes) {}

void BrickBuffers::upload_voxels(const Volume& volume, const Brick& brick) {
  if (resident_) return;
  const size_t voxel_bytes = brick_voxel_bytes(volume, brick), bytes = voxel_bytes + kVoxelPadding;
  check_brick_allocation(device_.info(), brick.id, bytes);
  try {
    // Read straight into the mapped buffer: on a CPU device the map is the buffer itself,
    // so a brick read from its file is never held twice in host memory (issue #13).
    voxels_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, bytes);
    cl::CommandQueue& queue = device_.queue();
    void* mapped = queue.enqueueMapBuffer(voxels_, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, bytes);
    try {
      read_brick_voxels(volume, brick, static_cast<uint8_t*>(mapped));
      std::fill_n(static_cast<uint8_t*>(mapped) + voxel_bytes, kVoxelPadding, uint8_t(0));
    } catch (...) {
      queue.enqueueUnmapMemObject(voxels_, mapped);
      voxels_ = cl::Buffer();
      throw;
    }
    queue.enqueueUnmapMemObject(voxels_, mapped);
    queue.finish();
  } catch (const cl::Error& e) {
    voxels_ = cl::Buffer();
    throw Error("cannot upload brick " + std::to_string(brick.id) + " (" + std::to_string(bytes) + " bytes) to " +
                device_.info().name + ": " + cl_error_text(e));
  }
  resident_ = true;
  ++uploads_;
}

void BrickBuffers::release_voxels() {
  voxels_ = cl::Buffer();
  resident_ = false;
}

static cl::Buffer upload_floats(cl::Context& ctx, const std::vector<float>& v) {
  return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * 4, const_cast<float*>(v.data()));
}

static DeviceTable upload_table(cl::Context& ctx, const TransferTable& t) {
  return DeviceTable{upload_floats(ctx, t.sigma), upload_floats(ctx, t.r), upload_floats(ctx, t.g),
                     upload_floats(ctx, t.b)};
}

void BrickBuffers::set_table(const TransferTable& table) {
  lookup_ = upload_table(device_.context(), table);
  table_ = table;
  cumulative_current_ = false;
}

double BrickBuffers::max_sigma() const {
  return table_.sigma.empty() ? 0.0 : double(*std::max_element(table_.sigma.begin(), table_.sigma.end()));
}

const DeviceTable& BrickBuffers::cumulative() {
  if (!cumulative_current_) {
    cumulative_ = upload_table(device_.context(), make_cumulative_table(table_));
    cumulative_current_ = true;
  }
  return cumulative_;
}

// The eye and light buffers as float or half (kernels/buffer_storage.h).
void BrickBuffers::fill_plane(cl::Buffer& b, float value, size_t n) {
  if (half_) device_.queue().enqueueFillBuffer(b, cl_ushort(glm::packHalf1x16(value)), 0, n * 2);
  else device_.queue().enqueueFillBuffer(b, value, 0, n * 4);
}

void BrickBuffers::read_plane(cl::Buffer& b, size_t n, float* out, size_t first) {
  if (n == 0) return;
  if (!half_) {
    device_.queue().enqueueReadBuffer(b, CL_TRUE, first * 4, n * 4, out);
    return;
  }
  std::vector<uint16_t> h(n);
  device_.queue().enqueueReadBuffer(b, CL_TRUE, first * 2, n * 2, h.data());
  for (size_t i = 0; i < n; ++i) out[i] = glm::unpackHalf1x16(h[i]);
}

void BrickBuffers::write_plane(cl::Buffer& b, const std::vector<float>& values) {
  if (values.empty()) return;
  if (!half_) {
    device_.queue().enqueueWriteBuffer(b, CL_TRUE, 0, values.size() * 4, values.data());
    return;
  }
  std::vector<uint16_t> h(values.size());
  for (size_t i = 0; i < values.size(); ++i) h[i] = glm::packHalf1x16(values[i]);
  device_.queue().enqueueWriteBuffer(b, CL_TRUE, 0, h.size() * 2, h.data());
}

uint64_t BrickBuffers::sum_counts(cl::Buffer& counts, size_t n) {
  std::vector<int32_t> c(n);
  if (n) device_.queue().enqueueReadBuffer(counts, CL_TRUE, 0, n * 4, c.data());
  uint64_t s = 0;
  for (int32_t v : c) s += uint64_t(v);
  return s;
}

void BrickBuffers::size_pass(PassScratch& s, int channels, size_t n, bool preintegrated, bool counted) {
  cl::Context& ctx = device_.context();
  for (int c = 0; c < channels; ++c) s.values[c].at_least(ctx, n, plane_bytes());
  s.counts.at_least(ctx, n, 4);
  if (counted) device_.queue().enqueueFillBuffer(s.counts.buffer, cl_int(0), 0, n * 4);
  if (!preintegrated) return;
  fill_plane(s.previous.at_least(ctx, n, plane_bytes()), kNoPrevious, n);
}

LightPlanes BrickBuffers::light_planes(size_t n, bool preintegrated, bool counted, bool scattering, int maps) {
  size_pass(light_, 1, n, preintegrated, counted);
  if (maps > 1) light_.values[0].at_least(device_.context(), n * size_t(maps), plane_bytes());
  fill_plane(light_.values[0].buffer, 1.0f, n * size_t(maps));
  LightPlanes l;
  l.values = &light_.values[0].buffer;
  l.counts = &light_.counts.buffer;
  l.previous = preintegrated ? &light_.previous.buffer : nullptr;
  l.n = n;
  if (!scattering) return l;
  cl::Context& ctx = device_.context();
  for (int c = 0; c < 6; ++c) fill_plane(scattered_[c].at_least(ctx, n, plane_bytes()), 0.0f, n);
  for (int c = 0; c < 3; ++c) {
    l.scattered[c] = &scattered_[c].buffer;
    l.spread_to[c] = &scattered_[3 + c].buffer;
  }
  l.sigma = &sigma_.at_least(ctx, n, 4);
  return l;
}

EyePlanes BrickBuffers::eye_planes(size_t n, bool preintegrated, bool counted) {
  size_pass(eye_, 4, n, preintegrated, counted);
  EyePlanes e;
  for (int c = 0; c < 4; ++c) {
    fill_plane(eye_.values[c].buffer, 0.0f, n);
    e.rgba[c] = &eye_.values[c].buffer;
  }
  e.counts = &eye_.counts.buffer;
  e.previous = preintegrated ? &eye_.previous.buffer : nullptr;
  e.n = n;
  return e;
}

}  // namespace dtvr
