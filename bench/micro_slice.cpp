#include "bench/micro_slice.h"

#include <algorithm>
#include <cstring>

#include "host/io/scene_file.h"
#include "host/slicing/brick.h"
#include "host/core/error.h"
#include "host/io/volume_io.h"

namespace dtvr {

std::string SliceCaseSpec::label() const {
  return "img" + std::to_string(image) + "/vol" + std::to_string(volume) + "/" + voxel_type_name(type);
}

Volume slice_case_volume(const SliceCaseSpec& spec) {
  VolumeDesc desc;
  desc.procedural = "head_phantom";
  desc.dims = glm::ivec3(spec.volume);
  Volume v = load_volume(desc);
  v.spacing *= 128.0 / spec.volume;  // the default scene's camera frames a 128-unit box
  if (spec.type == VoxelType::UInt8) return v;
  if (spec.type != VoxelType::UInt16 && spec.type != VoxelType::Float32)
    throw Error("dtvr-micro: voxel type must be uint8, uint16 or float32");
  const size_t n = v.voxel_count(), size = voxel_type_size(spec.type);
  std::vector<uint8_t> bytes(n * size);
  for (size_t i = 0; i < n; ++i) {
    if (spec.type == VoxelType::UInt16) {
      const uint16_t x = v.bytes[i];
      std::memcpy(&bytes[i * size], &x, size);
    } else {
      const float x = v.bytes[i];
      std::memcpy(&bytes[i * size], &x, size);
    }
  }
  v.bytes = std::move(bytes);
  v.type = spec.type;
  return v;
}

SliceFixture::SliceFixture(ClDevice& device, const SliceCaseSpec& spec)
    : device_(device), spec_(spec), scene_(default_scene()), volume_(slice_case_volume(spec)) {
  scene_.image.width = scene_.image.height = spec.image;
  scene_.quality.light_resolution = spec.image;
  resolve_scene(scene_, volume_);
  frame_ = make_frame_setup(scene_, volume_);
  brick_ = make_bricks(volume_, glm::ivec3(1))[0];
  const Brick& brick = brick_;
  box_ = brick.box;
  // The parameters BrickRenderer uses for a brick that is the whole volume.
  const Rect fr = screen_rect(scene_.camera, frame_.camera, spec.image, spec.image, box_corners(box_));
  const Rect lr = light_rect(frame_.light, box_corners(box_));
  table_ = make_transfer_table(scene_.transfer_function, scene_.quality.tf_table_size);
  params_ = brick_frame_params(frame_, brick, fr, lr, int(table_.sigma.size()));

  voxels_ = brick_voxels(volume_, brick);
  voxels_.resize(voxels_.size() + kPadding, 0);
  cl::Context& ctx = device_.context();
  auto upload = [&](const void* data, size_t bytes) {
    return cl::Buffer(ctx, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data));
  };
  d_voxels_ = upload(voxels_.data(), voxels_.size());
  d_sigma_ = upload(table_.sigma.data(), table_.sigma.size() * 4);
  d_r_ = upload(table_.r.data(), table_.r.size() * 4);
  d_g_ = upload(table_.g.data(), table_.g.size() * 4);
  d_b_ = upload(table_.b.data(), table_.b.size() * 4);
  const size_t ne = size_t(fr.w) * fr.h, nl = size_t(lr.w) * lr.h, nmax = std::max(ne, nl);
  const std::vector<float> zeros(nmax, 0.0f), ones(nmax, 1.0f);
  d_zero_ = upload(zeros.data(), nmax * 4);
  d_ones_ = upload(ones.data(), nmax * 4);
  d_light_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, nl * 4);
  for (cl::Buffer& b : d_eye_) b = cl::Buffer(ctx, CL_MEM_READ_WRITE, ne * 4);
  d_counts_ = cl::Buffer(ctx, CL_MEM_READ_WRITE, nmax * 4);
}

Rect SliceFixture::eye_rect(int k) const {
  const std::vector<glm::dvec3> poly = slice_polygon(frame_.slices.normal, frame_.slices.position(k), box_);
  if (poly.empty()) return Rect{};
  const Rect frame{params_.frame_x0, params_.frame_y0, params_.frame_w, params_.frame_h};
  Rect r = intersect(screen_rect(scene_.camera, frame_.camera, spec_.image, spec_.image, poly), frame);
  r.x0 -= frame.x0;
  r.y0 -= frame.y0;
  return r;
}

Rect SliceFixture::light_rect_of(int k) const {
  const std::vector<glm::dvec3> poly = slice_polygon(frame_.slices.normal, frame_.slices.position(k), box_);
  if (poly.empty()) return Rect{};
  const Rect lrect{params_.lrect_x0, params_.lrect_y0, params_.lrect_w, params_.lrect_h};
  Rect r = intersect(light_rect(frame_.light, poly), lrect);
  r.x0 -= lrect.x0;
  r.y0 -= lrect.y0;
  return r;
}

cl::Kernel SliceFixture::kernel(const char* name, const KernelTuning& t, bool count) {
  check_tuning(t, "dtvr-micro");
  std::string defines = std::string("-DVOXEL_T=") + device_voxel_type(volume_.type) +
                        " -DCOUNT_SAMPLES=" + (count ? "1" : "0") + " -DVW=" + std::to_string(t.vector_width);
  cl::Kernel k = device_.kernel("slice.cl", defines, name);
  k.setArg(0, sizeof(FrameParams), &params_);
  k.setArg(2, d_voxels_);
  k.setArg(3, d_sigma_);
  if (std::string(name) == "eye_slice") {
    k.setArg(4, d_r_);
    k.setArg(5, d_g_);
    k.setArg(6, d_b_);
    k.setArg(7, d_light_);
    for (int c = 0; c < 4; ++c) k.setArg(8 + c, d_eye_[c]);
    k.setArg(12, d_counts_);
  } else {
    k.setArg(4, d_light_);
    k.setArg(5, d_counts_);
  }
  return k;
}

void SliceFixture::restore() {
  cl::CommandQueue& q = device_.queue();
  const size_t ne = size_t(params_.frame_w) * params_.frame_h * 4;
  const size_t nl = size_t(params_.lrect_w) * params_.lrect_h * 4;
  for (cl::Buffer& b : d_eye_) q.enqueueCopyBuffer(d_zero_, b, 0, 0, ne);
  q.enqueueCopyBuffer(d_ones_, d_light_, 0, 0, nl);
  q.enqueueCopyBuffer(d_zero_, d_counts_, 0, 0, std::max(ne, nl));
  q.finish();
}

// As BrickRenderer::sweep: a work-item takes vector_width pixels of a row, the
// work-group keeps local_x pixels, the range is rounded up to whole groups.
cl::Event SliceFixture::enqueue(cl::Kernel& k, const Rect& r, const KernelTuning& t) {
  if (r.empty()) throw Error("dtvr-micro: a slice launch over no pixels");
  const int vw = t.vector_width;
  const int first = r.x0 / vw, end = (r.x0 + r.w + vw - 1) / vw;
  const int lx = std::max(1, t.local_x / vw), ly = t.local_y;
  const size_t gw = size_t(end - first + lx - 1) / lx * lx, gh = size_t(r.h + ly - 1) / ly * ly;
  cl::Event e;
  device_.queue().enqueueNDRangeKernel(k, cl::NDRange(first, r.y0), cl::NDRange(gw, gh),
                                       cl::NDRange(lx, ly), nullptr, &e);
  return e;
}

cl::Event SliceFixture::timed_launch(bool eye, int k, const KernelTuning& t, bool count) {
  cl::Kernel kern = kernel(eye ? "eye_slice" : "light_slice", t, count);
  kern.setArg(1, position(k));
  restore();
  const Rect r = eye ? eye_rect(k) : light_rect_of(k);
  if (r.empty()) return cl::Event();
  cl::Event e = enqueue(kern, r, t);
  e.wait();
  return e;
}

static double span_s(const cl::Event& e) { return e() ? event_span_ms(e, e) * 1e-3 : 0.0; }

double SliceFixture::run_eye(int k, const KernelTuning& t) { return span_s(timed_launch(true, k, t)); }

double SliceFixture::run_light(int k, const KernelTuning& t) { return span_s(timed_launch(false, k, t)); }

static uint64_t sum_ints(cl::CommandQueue& q, cl::Buffer& b, size_t n) {
  std::vector<int32_t> c(n);
  q.enqueueReadBuffer(b, CL_TRUE, 0, n * 4, c.data());
  uint64_t s = 0;
  for (int32_t v : c) s += uint64_t(v);
  return s;
}

uint64_t SliceFixture::eye_samples(int k, const KernelTuning& t) {
  timed_launch(true, k, t, true);
  return sum_ints(device_.queue(), d_counts_, size_t(params_.frame_w) * params_.frame_h);
}

uint64_t SliceFixture::light_samples(int k, const KernelTuning& t) {
  timed_launch(false, k, t, true);
  return sum_ints(device_.queue(), d_counts_, size_t(params_.lrect_w) * params_.lrect_h);
}

NativeSliceBuffers SliceFixture::pristine_host_buffers(int threads) {
  host_light_.assign(size_t(params_.lrect_w) * params_.lrect_h, 1.0f);
  for (auto& p : host_eye_) p.assign(size_t(params_.frame_w) * params_.frame_h, 0.0f);
  NativeSliceBuffers b;
  b.params = &params_;
  b.voxel_type = volume_.type;
  b.voxels = voxels_.data();
  b.tf_sigma = table_.sigma.data();
  b.tf_r = table_.r.data();
  b.tf_g = table_.g.data();
  b.tf_b = table_.b.data();
  b.light = host_light_.data();
  b.eye_r = host_eye_[0].data();
  b.eye_g = host_eye_[1].data();
  b.eye_b = host_eye_[2].data();
  b.eye_a = host_eye_[3].data();
  b.threads = threads;
  return b;
}

double SliceFixture::run_native_eye(int k, int threads) {
  return native_eye_slice(pristine_host_buffers(threads), position(k), eye_rect(k));
}

double SliceFixture::run_native_light(int k, int threads) {
  return native_light_slice(pristine_host_buffers(threads), position(k), light_rect_of(k));
}

std::vector<float> SliceFixture::device_eye(int plane) {
  std::vector<float> out(size_t(params_.frame_w) * params_.frame_h);
  device_.queue().enqueueReadBuffer(d_eye_[plane], CL_TRUE, 0, out.size() * 4, out.data());
  return out;
}

std::vector<float> SliceFixture::device_light() {
  std::vector<float> out(size_t(params_.lrect_w) * params_.lrect_h);
  device_.queue().enqueueReadBuffer(d_light_, CL_TRUE, 0, out.size() * 4, out.data());
  return out;
}

}  // namespace dtvr
