#include "bench/native_baseline.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "host/core/error.h"

// glibc declares its vector expf (libmvec) only under -ffast-math, which would also
// change the rounding of everything else; this declaration lets GCC call it from the
// vectorized loops with IEEE arithmetic elsewhere (libmvec's expf is within 4 ulp).
extern "C" float expf(float) throw() __attribute__((simd("notinbranch")));

namespace dtvr {
namespace {

// OpenCL's mix(): a + (b - a) * t.
inline float mixf(float a, float b, float t) { return a + (b - a) * t; }
inline float clampf(float v, float lo, float hi) { return std::min(std::max(v, lo), hi); }

// AXIS of kernels/sampling.h: the coordinate clamped into [origin, origin + n - 1], its two
// buffer indices and the fraction.
inline void axis(float coord, int origin, int n, int& i0, int& i1, float& frac) {
  const float c = clampf(coord, float(origin), float(origin + n - 1));
  const float f = std::floor(c);
  frac = c - f;
  i0 = int(f) - origin;
  i1 = std::min(i0 + 1, n - 1);
}

// Voxel loads. GCC cannot vectorize gathers of bytes or shorts, so narrow voxels are read
// as the 32-bit word at their address (one dword gather, scale 1) and masked; the buffer
// carries 4 bytes of padding for the last voxels (see NativeSliceBuffers). Little endian.
inline float load_voxel(const float* v, int i) { return v[i]; }
inline float load_voxel(const uint8_t* v, int i) {
  uint32_t w;
  std::memcpy(&w, v + i, 4);
  return float(w & 0xffu);
}
inline float load_voxel(const uint16_t* v, int i) {
  uint32_t w;
  std::memcpy(&w, v + i, 4);
  return float(w & 0xffffu);
}

template <class T>
inline float sample_volume(const FrameParams& P, const T* vol, float x, float y, float z) {
  int u0, u1, v0, v1, w0, w1;
  float au, av, aw;
  axis(x * P.to_voxel_scale[0] + P.to_voxel_offset[0], P.buf_origin[0], P.buf_dims[0], u0, u1, au);
  axis(y * P.to_voxel_scale[1] + P.to_voxel_offset[1], P.buf_origin[1], P.buf_dims[1], v0, v1, av);
  axis(z * P.to_voxel_scale[2] + P.to_voxel_offset[2], P.buf_origin[2], P.buf_dims[2], w0, w1, aw);
  const int sx = P.buf_dims[0], sxy = P.buf_dims[0] * P.buf_dims[1];
  const int r00 = v0 * sx + w0 * sxy, r10 = v1 * sx + w0 * sxy;
  const int r01 = v0 * sx + w1 * sxy, r11 = v1 * sx + w1 * sxy;
  const float c00 = mixf(load_voxel(vol, r00 + u0), load_voxel(vol, r00 + u1), au);
  const float c10 = mixf(load_voxel(vol, r10 + u0), load_voxel(vol, r10 + u1), au);
  const float c01 = mixf(load_voxel(vol, r01 + u0), load_voxel(vol, r01 + u1), au);
  const float c11 = mixf(load_voxel(vol, r11 + u0), load_voxel(vol, r11 + u1), au);
  return mixf(mixf(c00, c10, av), mixf(c01, c11, av), aw);
}

inline bool brick_owns(const FrameParams& P, float x, float y, float z) {
  return (x >= P.brick_lo[0]) & (y >= P.brick_lo[1]) & (z >= P.brick_lo[2]) &
         ((x < P.brick_hi[0]) | ((x <= P.brick_hi[0]) & (P.hi_inclusive[0] != 0))) &
         ((y < P.brick_hi[1]) | ((y <= P.brick_hi[1]) & (P.hi_inclusive[1] != 0))) &
         ((z < P.brick_hi[2]) | ((z <= P.brick_hi[2]) & (P.hi_inclusive[2] != 0)));
}

inline bool in_closed_box(const float* lo, const float* hi, float x, float y, float z) {
  return (x >= lo[0]) & (y >= lo[1]) & (z >= lo[2]) & (x <= hi[0]) & (y <= hi[1]) & (z <= hi[2]);
}

inline void tf_position(const FrameParams& P, float value, int& ti, float& tw) {
  const float tx = clampf((value - P.value_lo) * P.value_scale, 0.0f, 1.0f) * float(P.tf_size - 1);
  ti = std::min(int(tx), P.tf_size - 2);
  tw = tx - float(ti);
}

inline float light_lookup(const FrameParams& P, const float* light, float x, float y, float z) {
  const float lu = x * P.light_u[0] + y * P.light_u[1] + z * P.light_u[2];
  const float lv = x * P.light_v[0] + y * P.light_v[1] + z * P.light_v[2];
  const float fu = (lu - P.light_u0) / P.light_du - 0.5f - float(P.lrect_x0);
  const float fv = (lv - P.light_v0) / P.light_dv - 0.5f - float(P.lrect_y0);
  int i0, i1, j0, j1;
  float au, av;
  axis(fu, 0, P.lrect_w, i0, i1, au);
  axis(fv, 0, P.lrect_h, j0, j1, av);
  const float t0 = mixf(light[j0 * P.lrect_w + i0], light[j0 * P.lrect_w + i1], au);
  const float t1 = mixf(light[j1 * P.lrect_w + i0], light[j1 * P.lrect_w + i1], au);
  return mixf(t0, t1, av);
}

// Runs row(y) for y in [y0, y1) on all threads. Returns the span from the first thread
// starting to the last one finishing, the native counterpart of a kernel's profiling
// interval (which also leaves out waking the workers: on a loaded machine a sleeping
// thread can wait milliseconds for a core, which would otherwise dominate the timing).
template <class Row>
double parallel_rows(int threads, int y0, int y1, const Row& row) {
  double first = 1e300, last = 0;
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    // Only threads that took rows count: one that wakes after the others took them all
    // would otherwise stretch the span by its wake-up, up to a scheduler tick.
    double start = -1;
#pragma omp for schedule(dynamic, 4) nowait
    for (int y = y0; y < y1; ++y) {
      if (start < 0) start = omp_get_wtime();
      row(y);
    }
    const double end = omp_get_wtime();
    if (start >= 0) {
#pragma omp critical
      {
        first = std::min(first, start);
        last = std::max(last, end);
      }
    }
  }
  return last > first ? last - first : 0.0;
}

template <class T>
double eye_rows(const NativeSliceBuffers& b, float position, const Rect& r) {
  return parallel_rows(b.threads, r.y0, r.y0 + r.h, [&](int ly) {
    // Local copies: stores through the plane pointers cannot alias them, which is what
    // lets GCC vectorize the pixel loop.
    const FrameParams P = *b.params;
    const T* __restrict vol = static_cast<const T*>(b.voxels);
    const float* __restrict tf_sigma = b.tf_sigma;
    const float* __restrict tf_r = b.tf_r;
    const float* __restrict tf_g = b.tf_g;
    const float* __restrict tf_b = b.tf_b;
    const float* __restrict light = b.light;
    float* __restrict eye_r = b.eye_r;
    float* __restrict eye_g = b.eye_g;
    float* __restrict eye_b = b.eye_b;
    float* __restrict eye_a = b.eye_a;
    const int x0 = r.x0, x1 = r.x0 + r.w;
    const float py = 1.0f - 2.0f * (float(ly + P.frame_y0) + 0.5f) / float(P.image_h);
    const float sy = py * P.tan_y;
#pragma omp simd
    for (int lx = x0; lx < x1; ++lx) {
      const float px = 2.0f * (float(lx + P.frame_x0) + 0.5f) / float(P.image_w) - 1.0f;
      const float sx = px * P.tan_x;
      float ox = P.eye[0], oy = P.eye[1], oz = P.eye[2];
      float dx = P.fwd[0], dy = P.fwd[1], dz = P.fwd[2];
      if (P.perspective) {
        dx += sx * P.right[0] + sy * P.up[0];
        dy += sx * P.right[1] + sy * P.up[1];
        dz += sx * P.right[2] + sy * P.up[2];
        const float inv = 1.0f / std::sqrt(dx * dx + dy * dy + dz * dz);
        dx *= inv;
        dy *= inv;
        dz *= inv;
      } else {
        ox += sx * P.right[0] + sy * P.up[0];
        oy += sx * P.right[1] + sy * P.up[1];
        oz += sx * P.right[2] + sy * P.up[2];
      }
      const float dn = dx * P.slice_normal[0] + dy * P.slice_normal[1] + dz * P.slice_normal[2];
      const float on = ox * P.slice_normal[0] + oy * P.slice_normal[1] + oz * P.slice_normal[2];
      const float adn = std::max(std::fabs(dn), 1e-7f);
      const float t = (position - on) / (dn < 0.0f ? -adn : adn);
      bool active = (std::fabs(dn) >= 1e-7f) & (t >= 0.0f);
      const float x = active ? ox + t * dx : 0.0f;
      const float y = active ? oy + t * dy : 0.0f;
      const float z = active ? oz + t * dz : 0.0f;
      active &= brick_owns(P, x, y, z);
      const int idx = ly * P.frame_w + lx;
      const float acc_r = eye_r[idx], acc_g = eye_g[idx], acc_b = eye_b[idx], acc_a = eye_a[idx];
      const bool front_to_back = dn > 0.0f;
      active &= !(front_to_back & (acc_a > P.eye_termination));
      int ti;
      float tw;
      tf_position(P, sample_volume(P, vol, x, y, z), ti, tw);
      const float sigma = mixf(tf_sigma[ti], tf_sigma[ti + 1], tw);
      const float alpha = active ? 1.0f - expf(-sigma * P.slice_spacing / adn) : 0.0f;
      const float through = light_lookup(P, light, x, y, z) * expf(-sigma * P.light_half_step);
      const float lit = P.ambient + (1.0f - P.ambient) * through;
      const float cr = alpha * mixf(tf_r[ti], tf_r[ti + 1], tw) * P.light_color[0] * lit;
      const float cg = alpha * mixf(tf_g[ti], tf_g[ti + 1], tw) * P.light_color[1] * lit;
      const float cb = alpha * mixf(tf_b[ti], tf_b[ti + 1], tw) * P.light_color[2] * lit;
      const float rest = 1.0f - acc_a, keep = 1.0f - alpha;
      eye_r[idx] = front_to_back ? acc_r + rest * cr : cr + keep * acc_r;
      eye_g[idx] = front_to_back ? acc_g + rest * cg : cg + keep * acc_g;
      eye_b[idx] = front_to_back ? acc_b + rest * cb : cb + keep * acc_b;
      eye_a[idx] = front_to_back ? acc_a + rest * alpha : alpha + keep * acc_a;
    }
  });
}

template <class T>
double light_rows(const NativeSliceBuffers& b, float position, const Rect& r) {
  return parallel_rows(b.threads, r.y0, r.y0 + r.h, [&](int lj) {
    const FrameParams P = *b.params;  // local copies, as in eye_rows
    const T* __restrict vol = static_cast<const T*>(b.voxels);
    const float* __restrict tf_sigma = b.tf_sigma;
    float* __restrict light = b.light;
    const int x0 = r.x0, x1 = r.x0 + r.w;
    const float ln = P.light_dir[0] * P.slice_normal[0] + P.light_dir[1] * P.slice_normal[1] +
                     P.light_dir[2] * P.slice_normal[2];
    const float bv = P.light_v0 + (float(lj + P.lrect_y0) + 0.5f) * P.light_dv;
#pragma omp simd
    for (int li = x0; li < x1; ++li) {
      const int idx = lj * P.lrect_w + li;
      const float trans = light[idx];
      const float a = P.light_u0 + (float(li + P.lrect_x0) + 0.5f) * P.light_du;
      const float qx = a * P.light_u[0] + bv * P.light_v[0];
      const float qy = a * P.light_u[1] + bv * P.light_v[1];
      const float qz = a * P.light_u[2] + bv * P.light_v[2];
      const float qn = qx * P.slice_normal[0] + qy * P.slice_normal[1] + qz * P.slice_normal[2];
      const float lambda = (position - qn) / ln;
      const float x = qx + lambda * P.light_dir[0];
      const float y = qy + lambda * P.light_dir[1];
      const float z = qz + lambda * P.light_dir[2];
      const bool active = (trans >= P.light_termination) &
                          (P.light_grown ? in_closed_box(P.light_lo, P.light_hi, x, y, z)
                                         : brick_owns(P, x, y, z));
      int ti;
      float tw;
      tf_position(P, sample_volume(P, vol, x, y, z), ti, tw);
      const float sigma = active ? mixf(tf_sigma[ti], tf_sigma[ti + 1], tw) : 0.0f;
      light[idx] = trans * expf(-sigma * P.light_step);
    }
  });
}

template <template <class> class F, class... A>
double by_type(VoxelType t, A&&... a) {
  switch (t) {
    case VoxelType::UInt8: return F<uint8_t>::run(a...);
    case VoxelType::UInt16: return F<uint16_t>::run(a...);
    case VoxelType::Float32: return F<float>::run(a...);
    default: throw Error("native baseline: voxel type must be uint8, uint16 or float32");
  }
}
template <class T>
struct EyeLoop {
  static double run(const NativeSliceBuffers& b, float p, const Rect& r) { return eye_rows<T>(b, p, r); }
};
template <class T>
struct LightLoop {
  static double run(const NativeSliceBuffers& b, float p, const Rect& r) { return light_rows<T>(b, p, r); }
};

}  // namespace

double native_eye_slice(const NativeSliceBuffers& b, float position, const Rect& pixels) {
  if (b.params->exclusions) throw Error("native baseline: exclusion boxes are not supported");
  return by_type<EyeLoop>(b.voxel_type, b, position, pixels);
}

double native_light_slice(const NativeSliceBuffers& b, float position, const Rect& texels) {
  if (b.params->exclusions) throw Error("native baseline: exclusion boxes are not supported");
  return by_type<LightLoop>(b.voxel_type, b, position, texels);
}

int native_threads() { return omp_get_max_threads(); }

}  // namespace dtvr
