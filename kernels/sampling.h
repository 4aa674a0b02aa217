/* sampling.h — per-sample building blocks of the slice kernels (OpenCL C 1.2):
 * brick ownership, trilinear sampling (SPEC §1), transfer-function lookup (SPEC §2) and
 * bilinear light-buffer lookup. Scalar code on purpose: PoCL vectorizes scalar kernels
 * across work-items, but not float3/float4 arithmetic inside one (../shared/POCL.md).
 *
 * Expects: VOXEL_T (uchar, ushort or float), the type of the brick buffer.
 * PREINTEGRATED (0/1) adds the pre-integrated classification helpers.
 */
#ifndef DTVR_SAMPLING_H
#define DTVR_SAMPLING_H
#ifndef PREINTEGRATED
#define PREINTEGRATED 0
#endif
#include "buffer_storage.h"
#include "dtvr_shared.h"

/* The eye ray of SPEC §3 through the centre of image pixel (x, y). Perspective: origin
 * `eye`, unit direction normalize(fwd + px tan_x right + py tan_y up); orthographic:
 * origin shifted on the view plane, direction fwd. */
inline void eye_ray(const FrameParams* P, int x, int y, float* ox, float* oy, float* oz, float* dx,
                    float* dy, float* dz) {
  const float px = 2.0f * ((float)x + 0.5f) / (float)P->image_w - 1.0f;
  const float py = 1.0f - 2.0f * ((float)y + 0.5f) / (float)P->image_h;
  const float sx = px * P->tan_x, sy = py * P->tan_y;
  *ox = P->eye[0], *oy = P->eye[1], *oz = P->eye[2];
  *dx = P->fwd[0], *dy = P->fwd[1], *dz = P->fwd[2];
  if (P->perspective) {
    *dx += sx * P->right[0] + sy * P->up[0];
    *dy += sx * P->right[1] + sy * P->up[1];
    *dz += sx * P->right[2] + sy * P->up[2];
    const float inv = rsqrt(*dx * *dx + *dy * *dy + *dz * *dz);
    *dx *= inv;
    *dy *= inv;
    *dz *= inv;
  } else {
    *ox += sx * P->right[0] + sy * P->up[0];
    *oy += sx * P->right[1] + sy * P->up[1];
    *oz += sx * P->right[2] + sy * P->up[2];
  }
}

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

/* Raw value to the TF coordinate x in [0, 1] (SPEC §1). */
inline float tf_coordinate(const FrameParams* P, float value) {
  return clamp((value - P->value_lo) * P->value_scale, 0.0f, 1.0f);
}

/* TF coordinate to a fractional table position. */
inline void tf_cell(const FrameParams* P, float x, int* i, float* w) {
  const float t = x * (float)(P->tf_size - 1);
  const int it = min((int)t, P->tf_size - 2);
  *i = it;
  *w = t - (float)it;
}

/* Raw value (SPEC §1) to a fractional table position. */
inline void tf_position(const FrameParams* P, float value, int* i, float* w) {
  tf_cell(P, tf_coordinate(P, value), i, w);
}

inline float tf_lookup(__global const float* table, int i, float w) {
  return mix(table[i], table[i + 1], w);
}

#if PREINTEGRATED
/* Pre-integrated classification (quality.preintegrated): a sample classifies the ray
 * segment from the previous sample on the same ray (the previous slice plane) to itself,
 * assuming the scalar runs linearly between the two, through the running integrals of
 * the table (host/transfer_function.h make_cumulative_table), exact for any segment
 * length. The previous sample's TF coordinate is kept per pixel (texel) in a buffer
 * plane; a negative value there (the host fills -1 per framelet and light buffer) marks
 * a ray's first sample in this brick. Its previous sample belongs to the brick before
 * (or lies outside the volume, or behind the eye): previous_sample() takes it from the
 * ghost voxels where the brick buffer holds it, so a split classifies every segment as
 * the single brick does; where it cannot the sample is classified as a point.
 *
 * Where a ray enters the volume (its previous plane lies outside the box or behind the
 * eye) or leaves it (its next plane lies outside), a point sample stands for half a
 * segment on that side, as with post-classification: a segment reaching back to the
 * previous plane would put the medium up to a segment before the box face (on average
 * half a segment early) and the last segment would end up to a segment before the exit,
 * a bias of the same sign on every ray (measured: twice the post-classified error on a
 * smooth TF); the half on each side makes that error zero-mean again. */
#define PREV_OUTSIDE (-1.0f)     /* the previous plane lies outside the volume / behind the eye */
#define PREV_UNREACHABLE (-2.0f) /* in the volume, but beyond this brick's ghost voxels */

/* Whether the segment xf..xb is classified by the plain table at its middle value: when
 * there is no previous sample (then at xb), and when both ends lie within one table cell,
 * where the table is linear and its middle value is the segment's exact mean (and the
 * difference of running integrals would only add float cancellation). */
inline int segment_is_point(const FrameParams* P, float xf, float xb) {
  return xf < 0.0f || fabs(xb - xf) * (float)(P->tf_size - 1) < 1.0f;
}

inline float point_of_segment(float xf, float xb) { return xf < 0.0f ? xb : 0.5f * (xf + xb); }

/* Whether continuous voxel coordinate u of one axis lies in the volume box, and whether
 * a trilinear sample there reads only voxels the brick buffer holds. */
inline int axis_in_volume(float u, int n) { return u >= -0.5f && u <= (float)n - 0.5f; }
inline int axis_in_buffer(float u, int n, int origin, int dims) {
  const int i = (int)floor(u);
  return clamp(i, 0, n - 1) >= origin && clamp(i + 1, 0, n - 1) <= origin + dims - 1;
}

inline int in_volume(const FrameParams* P, float x, float y, float z) {
  return axis_in_volume(x * P->to_voxel_scale[0] + P->to_voxel_offset[0], P->vol_dims[0]) &&
         axis_in_volume(y * P->to_voxel_scale[1] + P->to_voxel_offset[1], P->vol_dims[1]) &&
         axis_in_volume(z * P->to_voxel_scale[2] + P->to_voxel_offset[2], P->vol_dims[2]);
}

/* The TF coordinate at the previous plane's point (x, y, z) of a ray, when the brick
 * buffer can sample it there; else PREV_OUTSIDE or PREV_UNREACHABLE. */
inline float previous_sample(const FrameParams* P, __global const VOXEL_T* vol, float x, float y,
                             float z) {
  if (!in_volume(P, x, y, z)) return PREV_OUTSIDE;
  const int ok =
      axis_in_buffer(x * P->to_voxel_scale[0] + P->to_voxel_offset[0], P->vol_dims[0], P->buf_origin[0], P->buf_dims[0]) &&
      axis_in_buffer(y * P->to_voxel_scale[1] + P->to_voxel_offset[1], P->vol_dims[1], P->buf_origin[1], P->buf_dims[1]) &&
      axis_in_buffer(z * P->to_voxel_scale[2] + P->to_voxel_offset[2], P->vol_dims[2], P->buf_origin[2], P->buf_dims[2]);
  return ok ? tf_coordinate(P, sample_volume(P, vol, x, y, z)) : PREV_UNREACHABLE;
}

/* The sample's share of the segment behind it: half where the ray enters the volume
 * between the planes (see above), else all of it. */
inline float entry_share(float xf) { return xf == PREV_OUTSIDE ? 0.5f : 1.0f; }

inline float cumulative_at(const FrameParams* P, __global const float* integral, float x) {
  int i;
  float w;
  tf_cell(P, x, &i, &w);
  return tf_lookup(integral, i, w);
}

/* Mean extinction over the segment: optical depth / length. */
inline float segment_sigma(const FrameParams* P, __global const float* tf_sigma,
                           __global const float* cum_sigma, float xf, float xb) {
  if (segment_is_point(P, xf, xb)) {
    int i;
    float w;
    tf_cell(P, point_of_segment(xf, xb), &i, &w);
    return tf_lookup(tf_sigma, i, w);
  }
  return fmax((cumulative_at(P, cum_sigma, xb) - cumulative_at(P, cum_sigma, xf)) / (xb - xf), 0.0f);
}

/* Sigma-weighted mean of one colour channel over the segment (colour weighted by the
 * extinction, not also by the attenuation inside the segment: see README). */
inline float segment_colour(const FrameParams* P, __global const float* tf_c,
                            __global const float* cum_sigma, __global const float* cum_c,
                            float xf, float xb) {
  if (segment_is_point(P, xf, xb)) {
    int i;
    float w;
    tf_cell(P, point_of_segment(xf, xb), &i, &w);
    return tf_lookup(tf_c, i, w);
  }
  const float ds = cumulative_at(P, cum_sigma, xb) - cumulative_at(P, cum_sigma, xf);
  if (ds == 0.0f) return 0.0f; /* no extinction: the colour has no weight */
  return fmax((cumulative_at(P, cum_c, xb) - cumulative_at(P, cum_c, xf)) / ds, 0.0f);
}
#endif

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
