// The fused spread steps (kernels/spread_block.h) against the same steps one launch each
// (scattering.h spread_step, what the slicer launched before): on random planes with
// extinction missing in patches, swept rectangles at the plane's edges and inside it, 1 to
// 16 steps, at every vector width, the texels the launch writes must hold the per-step
// result bit for bit, and the texels outside what it writes must be left alone.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

#include "host/cl/cl_runtime.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_source.h"
#include "kernels/dtvr_shared.h"

using namespace dtvr;

namespace {

// One step a launch, over the whole plane: spread_slice as the slicer had it.
const std::vector<KernelFile> kPerStep = {{"spread_per_step_test.cl", R"(
#include "scattering.h"
__kernel void spread_once(FrameParams params, int x0, int y0, int x1, int y1, __global const float* light_sigma,
                          __global const float* in_r, __global const float* in_g, __global const float* in_b,
                          __global float* out_r, __global float* out_g, __global float* out_b) {
  const FrameParams* P = &params;
  const int i0 = get_global_id(0) * VW, j = get_global_id(1);
  if (i0 >= P->lrect_w || j >= P->lrect_h) return;
  spread_step(P, P->lrect_w, P->lrect_h, i0, j, x0, y0, x1, y1, light_sigma, in_r, in_g, in_b, out_r, out_g, out_b);
}
)"}};

const int kW = 300, kH = 150;  // two strips at 16 lanes, two row groups
const float kUntouched = 7.0f;

struct Rect4 {
  int x0, y0, x1, y1;
};

struct Planes {
  std::vector<float> c[3];
};

cl::Buffer upload(ClDevice& d, const std::vector<float>& v) {
  return cl::Buffer(d.context(), CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, v.size() * 4,
                    const_cast<float*>(v.data()));
}

std::vector<float> download(ClDevice& d, cl::Buffer& b) {
  std::vector<float> v(size_t(kW) * kH);
  d.queue().enqueueReadBuffer(b, CL_TRUE, 0, v.size() * 4, v.data());
  return v;
}

void bind(KernelArgs& k, const FrameParams& P, const Rect4& s, cl::Buffer& sigma, cl::Buffer* in, cl::Buffer* out) {
  const char* ins[3] = {"in_r", "in_g", "in_b"};
  const char* outs[3] = {"out_r", "out_g", "out_b"};
  k.set_bytes("params", sizeof(FrameParams), &P);
  k.set("x0", s.x0);
  k.set("y0", s.y0);
  k.set("x1", s.x1);
  k.set("y1", s.y1);
  k.set("light_sigma", sigma);
  for (int c = 0; c < 3; ++c) {
    k.set(ins[c], in[c]);
    k.set(outs[c], out[c]);
  }
}

Planes per_step(ClDevice& d, int vw, const FrameParams& P, const Rect4& s, const Planes& start,
                const std::vector<float>& sigma, int steps) {
  KernelArgs k(d.kernel("spread_per_step_test.cl", "-DSCATTERING=1 -DVW=" + std::to_string(vw), "spread_once"));
  cl::Buffer sig = upload(d, sigma), a[3], b[3];
  for (int c = 0; c < 3; ++c) {
    a[c] = upload(d, start.c[c]);
    b[c] = upload(d, start.c[c]);
  }
  for (int step = 0; step < steps; ++step) {
    bind(k, P, s, sig, step % 2 ? b : a, step % 2 ? a : b);
    d.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(size_t((kW + vw - 1) / vw), size_t(kH)));
  }
  Planes out;
  for (int c = 0; c < 3; ++c) out.c[c] = download(d, steps % 2 ? b[c] : a[c]);
  return out;
}

Planes fused(ClDevice& d, int vw, const FrameParams& P, const Rect4& s, const Rect4& w, const Planes& start,
             const std::vector<float>& sigma, int steps) {
  KernelArgs k(d.kernel("slice.cl", "-DVOXEL_T=uchar -DSCATTERING=1 -DVW=" + std::to_string(vw), "spread_block"));
  cl::Buffer sig = upload(d, sigma), in[3], out[3];
  const std::vector<float> untouched(size_t(kW) * kH, kUntouched);
  for (int c = 0; c < 3; ++c) {
    in[c] = upload(d, start.c[c]);
    out[c] = upload(d, untouched);
  }
  bind(k, P, s, sig, in, out);
  k.set("wx0", w.x0);
  k.set("wy0", w.y0);
  k.set("wx1", w.x1);
  k.set("wy1", w.y1);
  k.set("steps", steps);
  const int group = DTVR_SPREAD_GROUP(vw), strip = DTVR_SPREAD_STRIP * vw;
  const cl::NDRange global(size_t((w.x1 - w.x0 + strip - 1) / strip * group),
                           size_t((w.y1 - w.y0 + DTVR_SPREAD_ROWS - 1) / DTVR_SPREAD_ROWS));
  d.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, global, cl::NDRange(size_t(group), 1));
  Planes result;
  for (int c = 0; c < 3; ++c) result.c[c] = download(d, out[c]);
  return result;
}

}  // namespace

TEST_CASE("spread_block: the fused steps give the per-step result bit for bit where they write, and nothing else",
          "[device][scattering]") {
  add_kernel_files(kPerStep);
  ClDevice device(select_device(""));
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Planes start;
  for (auto& c : start.c) {
    c.resize(size_t(kW) * kH);
    for (float& v : c) v = unit(rng);
  }
  std::vector<float> sigma(size_t(kW) * kH);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i)  // no extinction in patches: whole row pieces only copy
      sigma[size_t(j) * kW + i] = ((i / 24 + j / 10) % 3 == 0) ? 0.0f : 2.0f * unit(rng);
  FrameParams P{};
  P.lrect_w = kW;
  P.lrect_h = kH;
  P.spread_u = 0.1f;  // 2 sigma (u + v) <= 0.88: every step convex
  P.spread_v = 0.12f;
  for (const Rect4 swept : {Rect4{0, 0, kW, kH}, Rect4{37, 11, 237, 131}, Rect4{5, 140, 295, 150}})
    for (int vw : {1, 8, 16})
      for (int steps : {1, 2, 5, DTVR_SPREAD_BLOCK}) {
        INFO("swept " << swept.x0 << "," << swept.y0 << " - " << swept.x1 << "," << swept.y1 << ", VW " << vw
                      << ", steps " << steps);
        // What the slicer writes: the swept texels grown by one, x0 down to whole lanes.
        const Rect4 w{std::max(0, swept.x0 - 1) / vw * vw, std::max(0, swept.y0 - 1), std::min(kW, swept.x1 + 1),
                      std::min(kH, swept.y1 + 1)};
        const Planes want = per_step(device, vw, P, swept, start, sigma, steps);
        const Planes got = fused(device, vw, P, swept, w, start, sigma, steps);
        int wrong = 0, touched = 0;
        for (int c = 0; c < 3; ++c)
          for (int j = 0; j < kH; ++j)
            for (int i = 0; i < kW; ++i) {
              const size_t at = size_t(j) * kW + i;
              if (i >= w.x0 && i < w.x1 && j >= w.y0 && j < w.y1)
                wrong += std::memcmp(&got.c[c][at], &want.c[c][at], 4) != 0;
              else
                touched += got.c[c][at] != kUntouched;
            }
        CHECK(wrong == 0);
        CHECK(touched == 0);
      }
}
