/* lightvolume.cl — the second method: ray casting with a precomputed 3D light volume.
 * Same optical model as the slicer and the reference integrator (SPEC §2), two kernels
 * per frame:
 *
 *   light_sweep: fills the light volume, a grid ALIGNED TO THE LIGHT: the slicer's 2D
 *                light grid (FrameParams light_u/light_v/light_u0/..., res_u x res_v
 *                texels over the volume box's projection along the light) times `nw`
 *                depth nodes w_k = w0 + k * dw along the propagation direction light_dir,
 *                from the box's nearest corner (w0) to its farthest. One work-item per
 *                texel marches its light ray once and writes T at every node: T(w_0) = 1,
 *                T(w_k) = T(w_{k-1}) * exp(-sigma * len), len the part of [w_{k-1}, w_k]
 *                inside the box and sigma sampled at that part's midpoint (the reference's
 *                midpoint rule, exact in a homogeneous box). Why light-aligned rather than
 *                the classic slice-by-slice propagation on the voxel grid (T(slice k) =
 *                bilinear T(slice k-1) * (1 - alpha)): the classic scheme re-interpolates
 *                the transmittance at every slice, which smears shadows (numerical
 *                diffusion, first order in the grid spacing for oblique lights); here
 *                each texel is one exact light ray and only the final lookup interpolates.
 *   cast_rays:   one work-item per pixel: the eye ray of SPEC §3 clipped to the box, cut
 *                into n = ceil(length / step) equal segments (as the reference does),
 *                each sampled at its midpoint (trilinear, SPEC §1; TF table as the slicer),
 *                lit by a trilinear lookup of the light volume at that point, composited
 *                front to back with the segment's exact opacity -expm1(-sigma h), and
 *                stopped once the opacity exceeds eye_termination.
 *
 * Light early termination as in the slicer: a light ray whose transmittance fell below
 * light_termination is attenuated no further.
 *
 * Light volume layout: node (i, j, k) at lv[(k * res_v + j) * res_u + i] (texels of one
 * depth contiguous, so neighbouring work-items write neighbouring floats).
 * FrameParams: the whole volume is the one brick (buf_origin 0, buf_dims = vol_dims),
 * brick_lo/brick_hi hold the volume box.
 * Defines: VOXEL_T (uchar, ushort, float).
 * On CPU devices the host runs lightvolume_vec.cl instead: these kernels with VW
 * explicit lanes per work-item (PoCL leaves these per-pixel loops scalar).
 */
#include "sampling.h"

/* Extinction at a world point inside the box. */
inline float lv_sigma(const FrameParams* P, __global const VOXEL_T* vol,
                      __global const float* tf_sigma, float x, float y, float z) {
  int ti;
  float tw;
  tf_position(P, sample_volume(P, vol, x, y, z), &ti, &tw);
  return tf_lookup(tf_sigma, ti, tw);
}

/* The parametric interval [*t0, *t1] of o + t * d inside the volume box (faces inside);
 * empty when *t0 > *t1. */
inline void lv_clip_to_box(const FrameParams* P, float ox, float oy, float oz, float dx, float dy,
                           float dz, float* t0, float* t1) {
  *t0 = -INFINITY;
  *t1 = INFINITY;
  clip_slab(ox, dx, P->brick_lo[0], P->brick_hi[0], t0, t1);
  clip_slab(oy, dy, P->brick_lo[1], P->brick_hi[1], t0, t1);
  clip_slab(oz, dz, P->brick_lo[2], P->brick_hi[2], t0, t1);
}

__kernel void light_sweep(FrameParams P, float w0, float dw, int nw, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, __global float* lv,
                          __global int* counts) {
  const int i = get_global_id(0), j = get_global_id(1);
  if (i >= P.light_res_u || j >= P.light_res_v) return;
  /* The texel's light ray: q + w * light_dir, q on the light plane through the origin. */
  const float a = P.light_u0 + ((float)i + 0.5f) * P.light_du;
  const float b = P.light_v0 + ((float)j + 0.5f) * P.light_dv;
  const float qx = a * P.light_u[0] + b * P.light_v[0];
  const float qy = a * P.light_u[1] + b * P.light_v[1];
  const float qz = a * P.light_u[2] + b * P.light_v[2];
  float wa, wb;
  lv_clip_to_box(&P, qx, qy, qz, P.light_dir[0], P.light_dir[1], P.light_dir[2], &wa, &wb);
  const int plane = P.light_res_u * P.light_res_v;
  int idx = j * P.light_res_u + i;
  float T = 1.0f;
  int samples = 0;
  lv[idx] = T;
  for (int k = 1; k < nw; ++k) {
    idx += plane;
    const float lo = fmax(w0 + (float)(k - 1) * dw, wa);
    const float hi = fmin(w0 + (float)k * dw, wb);
    if (hi > lo && T >= P.light_termination) {
      const float w = 0.5f * (lo + hi);
      const float s = lv_sigma(&P, vol, tf_sigma, qx + w * P.light_dir[0], qy + w * P.light_dir[1],
                               qz + w * P.light_dir[2]);
      T *= exp(-s * (hi - lo));
      ++samples;
    }
    lv[idx] = T;
  }
  counts[j * P.light_res_u + i] = samples;
}

/* Trilinear transmittance from the light volume at world point (x, y, z); indices clamped
 * to the grid (points of the box lie inside it along w, and within half a texel of its
 * texel centres across). */
inline float lv_lookup(const FrameParams* P, float w0, float dw, int nw, __global const float* lv,
                       float x, float y, float z) {
  const float lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const float lvv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const float lw = x * P->light_dir[0] + y * P->light_dir[1] + z * P->light_dir[2];
  const float fu = (lu - P->light_u0) / P->light_du - 0.5f;
  const float fv = (lvv - P->light_v0) / P->light_dv - 0.5f;
  const float fw = (lw - w0) / dw;
  const float flu = floor(fu), flv = floor(fv), flw = floor(fw);
  const float au = fu - flu, av = fv - flv, aw = fw - flw;
  const int ru = P->light_res_u, rv = P->light_res_v;
  const int i0 = clamp((int)flu, 0, ru - 1), i1 = clamp((int)flu + 1, 0, ru - 1);
  const int j0 = clamp((int)flv, 0, rv - 1), j1 = clamp((int)flv + 1, 0, rv - 1);
  const int k0 = clamp((int)flw, 0, nw - 1), k1 = clamp((int)flw + 1, 0, nw - 1);
  const int plane = ru * rv;
  const int r00 = k0 * plane + j0 * ru, r10 = k0 * plane + j1 * ru;
  const int r01 = k1 * plane + j0 * ru, r11 = k1 * plane + j1 * ru;
  const float c00 = mix(lv[r00 + i0], lv[r00 + i1], au);
  const float c10 = mix(lv[r10 + i0], lv[r10 + i1], au);
  const float c01 = mix(lv[r01 + i0], lv[r01 + i1], au);
  const float c11 = mix(lv[r11 + i0], lv[r11 + i1], au);
  return mix(mix(c00, c10, av), mix(c01, c11, av), aw);
}

__kernel void cast_rays(FrameParams P, float step, float w0, float dw, int nw,
                        __global const VOXEL_T* vol, __global const float* tf_sigma,
                        __global const float* tf_r, __global const float* tf_g,
                        __global const float* tf_b, __global const float* lv,
                        __global float* image, __global int* counts) {
  const int x = get_global_id(0), y = get_global_id(1);
  if (x >= P.image_w || y >= P.image_h) return;
  const int pixel = y * P.image_w + x;
  float ox, oy, oz, dx, dy, dz; /* the eye ray of SPEC §3 (unit direction: t is world distance) */
  eye_ray(&P, x, y, &ox, &oy, &oz, &dx, &dy, &dz);

  float t0, t1;
  lv_clip_to_box(&P, ox, oy, oz, dx, dy, dz, &t0, &t1);
  t0 = fmax(t0, 0.0f); /* only t >= 0 counts (SPEC §3) */
  float cr = 0.0f, cg = 0.0f, cb = 0.0f, T = 1.0f;
  int samples = 0;
  if (t1 > t0) {
    const int n = max(1, (int)ceil((t1 - t0) / step));
    const float h = (t1 - t0) / (float)n;
    for (int s = 0; s < n; ++s) {
      const float t = t0 + ((float)s + 0.5f) * h;
      const float x3 = ox + t * dx, y3 = oy + t * dy, z3 = oz + t * dz;
      int ti;
      float tw;
      tf_position(&P, sample_volume(&P, vol, x3, y3, z3), &ti, &tw);
      const float sigma = tf_lookup(tf_sigma, ti, tw);
      ++samples;
      if (sigma <= 0.0f) continue;
      /* -expm1, not 1 - exp: for sigma h near 1e-5 float exp lands within ulps of 1 (as
       * in the slice kernels). */
      const float alpha = -expm1(-sigma * h);
      const float through = lv_lookup(&P, w0, dw, nw, lv, x3, y3, z3);
      const float lit = P.ambient + (1.0f - P.ambient) * through;
      const float w = T * alpha * lit;
      cr += w * tf_lookup(tf_r, ti, tw) * P.light_color[0];
      cg += w * tf_lookup(tf_g, ti, tw) * P.light_color[1];
      cb += w * tf_lookup(tf_b, ti, tw) * P.light_color[2];
      T *= 1.0f - alpha;
      if (1.0f - T > P.eye_termination) break;
    }
  }
  image[4 * pixel + 0] = cr;
  image[4 * pixel + 1] = cg;
  image[4 * pixel + 2] = cb;
  image[4 * pixel + 3] = 1.0f - T;
  counts[pixel] = samples;
}
