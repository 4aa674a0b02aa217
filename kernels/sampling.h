/* sampling.h — per-sample building blocks of the slice kernels (OpenCL C 1.2):
 * brick ownership, trilinear sampling (SPEC §1), transfer-function lookup (SPEC §2) and
 * bilinear light-buffer lookup. Scalar code on purpose: PoCL vectorizes scalar kernels
 * across work-items, but not float3/float4 arithmetic inside one (../shared/POCL.md).
 *
 * Expects: VOXEL_T (uchar, ushort or float), the type of the brick buffer.
 */
#ifndef DTVR_SAMPLING_H
#define DTVR_SAMPLING_H
#include "buffer_storage.h"
#include "dtvr_shared.h"

/* Does world point (x, y, z) belong to this brick? Faces on the volume's max side are
 * inside; a face shared with a neighbour belongs to the brick above it. */
inline int brick_owns(const FrameParams* P, float x, float y, float z) {
  return x >= P->brick_lo[0] && y >= P->brick_lo[1] && z >= P->brick_lo[2] &&
         (x < P->brick_hi[0] || (P->hi_inclusive[0] && x <= P->brick_hi[0])) &&
         (y < P->brick_hi[1] || (P->hi_inclusive[1] && y <= P->brick_hi[1])) &&
         (z < P->brick_hi[2] || (P->hi_inclusive[2] && z <= P->brick_hi[2]));
}

inline int in_closed_box(const float* lo, const float* hi, float x, float y, float z) {
  return x >= lo[0] && y >= lo[1] && z >= lo[2] && x <= hi[0] && y <= hi[1] && z <= hi[2];
}

/* Does the light kernel attenuate by the sample at (x, y, z)? See FrameParams. */
inline int light_sweeps(const FrameParams* P, float x, float y, float z) {
  return P->light_grown ? in_closed_box(P->light_lo, P->light_hi, x, y, z) : brick_owns(P, x, y, z);
}

/* Slab test of the light ray q + t * light_dir against one axis of the receiver's box. */
inline void clip_slab(float o, float d, float lo, float hi, float* tmin, float* tmax) {
  if (fabs(d) < 1e-12f) {
    if (o < lo || o > hi) *tmin = INFINITY;
    return;
  }
  const float t1 = (lo - o) / d, t2 = (hi - o) / d;
  *tmin = fmax(*tmin, fmin(t1, t2));
  *tmax = fmin(*tmax, fmax(t1, t2));
}

/* For pass 1's map towards one receiver: whether the sample on plane `position` of the
 * light ray through (qx, qy, qz) (its point on the light plane, slice coordinate qn)
 * lies before the ray enters the receiver's light box. Rays that miss the box are never
 * read by the receiver; they are left alone. */
inline int before_receiver(const FrameParams* P, float qx, float qy, float qz, float qn, float ln,
                           float position) {
  float tmin = -INFINITY, tmax = INFINITY;
  clip_slab(qx, P->light_dir[0], P->excl_lo[0], P->excl_hi[0], &tmin, &tmax);
  clip_slab(qy, P->light_dir[1], P->excl_lo[1], P->excl_hi[1], &tmin, &tmax);
  clip_slab(qz, P->light_dir[2], P->excl_lo[2], P->excl_hi[2], &tmin, &tmax);
  return tmin <= tmax && position < qn + tmin * ln;
}

/* Trilinear sample of the raw value, clamp to edge of the whole volume (SPEC §1), read
 * from the brick buffer, which holds every voxel a point the brick owns can touch. */
inline float sample_volume(const FrameParams* P, __global const VOXEL_T* vol, float x, float y,
                           float z) {
  const float u = x * P->to_voxel_scale[0] + P->to_voxel_offset[0];
  const float v = y * P->to_voxel_scale[1] + P->to_voxel_offset[1];
  const float w = z * P->to_voxel_scale[2] + P->to_voxel_offset[2];
  const float fu = floor(u), fv = floor(v), fw = floor(w);
  const float au = u - fu, av = v - fv, aw = w - fw;
  const int iu = (int)fu, iv = (int)fv, iw = (int)fw;
  const int u0 = clamp(iu, 0, P->vol_dims[0] - 1) - P->buf_origin[0];
  const int u1 = clamp(iu + 1, 0, P->vol_dims[0] - 1) - P->buf_origin[0];
  const int v0 = clamp(iv, 0, P->vol_dims[1] - 1) - P->buf_origin[1];
  const int v1 = clamp(iv + 1, 0, P->vol_dims[1] - 1) - P->buf_origin[1];
  const int w0 = clamp(iw, 0, P->vol_dims[2] - 1) - P->buf_origin[2];
  const int w1 = clamp(iw + 1, 0, P->vol_dims[2] - 1) - P->buf_origin[2];
  const int sx = P->buf_dims[0], sxy = P->buf_dims[0] * P->buf_dims[1];
  const int r00 = v0 * sx + w0 * sxy, r10 = v1 * sx + w0 * sxy;
  const int r01 = v0 * sx + w1 * sxy, r11 = v1 * sx + w1 * sxy;
  const float c00 = mix((float)vol[r00 + u0], (float)vol[r00 + u1], au);
  const float c10 = mix((float)vol[r10 + u0], (float)vol[r10 + u1], au);
  const float c01 = mix((float)vol[r01 + u0], (float)vol[r01 + u1], au);
  const float c11 = mix((float)vol[r11 + u0], (float)vol[r11 + u1], au);
  return mix(mix(c00, c10, av), mix(c01, c11, av), aw);
}

/* TF coordinate (SPEC §1) to a fractional table position. */
inline void tf_position(const FrameParams* P, float value, int* i, float* w) {
  const float x = clamp((value - P->value_lo) * P->value_scale, 0.0f, 1.0f);
  const float t = x * (float)(P->tf_size - 1);
  const int it = min((int)t, P->tf_size - 2);
  *i = it;
  *w = t - (float)it;
}

inline float tf_lookup(__global const float* table, int i, float w) {
  return mix(table[i], table[i + 1], w);
}

/* Bilinear transmittance from the light buffer at world point (x, y, z). Texel indices are
 * clamped to this brick's light rectangle, which covers every texel its samples touch. */
inline float light_lookup(const FrameParams* P, __global const BUF_T* light, float x, float y,
                          float z) {
  const float lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const float lv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const float fu = (lu - P->light_u0) / P->light_du - 0.5f - (float)P->lrect_x0;
  const float fv = (lv - P->light_v0) / P->light_dv - 0.5f - (float)P->lrect_y0;
  const float flu = floor(fu), flv = floor(fv);
  const float au = fu - flu, av = fv - flv;
  const int i0 = clamp((int)flu, 0, P->lrect_w - 1), i1 = clamp((int)flu + 1, 0, P->lrect_w - 1);
  const int j0 = clamp((int)flv, 0, P->lrect_h - 1), j1 = clamp((int)flv + 1, 0, P->lrect_h - 1);
  const float t0 = mix(BUF_LOAD(light, j0 * P->lrect_w + i0), BUF_LOAD(light, j0 * P->lrect_w + i1), au);
  const float t1 = mix(BUF_LOAD(light, j1 * P->lrect_w + i0), BUF_LOAD(light, j1 * P->lrect_w + i1), au);
  return mix(t0, t1, av);
}

#endif
