/* sampling.h — per-sample building blocks of the per-pixel kernels (slice.cl,
 * lightvolume.cl), for VW lanes at once (lanes.h; VW = 1 is one sample): eye rays
 * (SPEC §3), brick ownership, trilinear sampling (SPEC §1), transfer-function lookup
 * (SPEC §2), bilinear light-buffer lookup and the pre-integrated classification.
 *
 * Every lane's address is clamped into its buffer, so a lane that takes no sample (the
 * kernels keep it and select its result away) may compute on any finite coordinates:
 * the kernels move such lanes to finite points rather than branch, because a branch on
 * one lane of a vector cannot skip the others.
 *
 * Expects: VOXEL_T (uchar, ushort or float), the type of the brick buffer; VW.
 * PREINTEGRATED (0/1) adds the pre-integrated classification helpers.
 */
#ifndef DTVR_SAMPLING_H
#define DTVR_SAMPLING_H
#ifndef PREINTEGRATED
#define PREINTEGRATED 0
#endif
#include "buffer_storage.h"
#include "dtvr_shared.h"
#include "lanes.h"

DEFINE_GATHER(gather_float, float)
DEFINE_GATHER(gather_voxel, VOXEL_T)

/* The eye rays of SPEC §3 through the pixel centres at normalized device coordinates
 * (px per lane, py). Perspective: origin `eye`, unit direction normalize(fwd + px tan_x
 * right + py tan_y up); orthographic: origin shifted on the view plane, direction fwd. */
static inline void eye_rays(const FrameParams* P, FV px, float py, FV* o_x, FV* o_y,
                            FV* o_z, FV* d_x, FV* d_y, FV* d_z) {
  FV ox = (FV)(P->eye[0]), oy = (FV)(P->eye[1]), oz = (FV)(P->eye[2]);
  FV dx = (FV)(P->fwd[0]), dy = (FV)(P->fwd[1]), dz = (FV)(P->fwd[2]);
  const FV sx = px * P->tan_x;
  const float sy = py * P->tan_y;
  if (P->perspective) {
    dx += sx * P->right[0] + sy * P->up[0];
    dy += sx * P->right[1] + sy * P->up[1];
    dz += sx * P->right[2] + sy * P->up[2];
    const FV inv = rsqrt(dx * dx + dy * dy + dz * dz);
    dx *= inv;
    dy *= inv;
    dz *= inv;
  } else {
    ox += sx * P->right[0] + sy * P->up[0];
    oy += sx * P->right[1] + sy * P->up[1];
    oz += sx * P->right[2] + sy * P->up[2];
  }
  *o_x = ox, *o_y = oy, *o_z = oz;
  *d_x = dx, *d_y = dy, *d_z = dz;
}

/* Which lanes' world points (x, y, z) belong to this brick. Faces on the volume's max
 * side are inside (hi_inclusive); a face shared with a neighbour belongs to the brick
 * above it. */
static inline IV brick_owns(const FrameParams* P, FV x, FV y, FV z) {
  return (x >= P->brick_lo[0]) & (y >= P->brick_lo[1]) & (z >= P->brick_lo[2]) &
         ((x < P->brick_hi[0]) | ((x <= P->brick_hi[0]) & MASK_OF(P->hi_inclusive[0]))) &
         ((y < P->brick_hi[1]) | ((y <= P->brick_hi[1]) & MASK_OF(P->hi_inclusive[1]))) &
         ((z < P->brick_hi[2]) | ((z <= P->brick_hi[2]) & MASK_OF(P->hi_inclusive[2])));
}

static inline IV in_closed_box(const float* lo, const float* hi, FV x, FV y, FV z) {
  return (x >= lo[0]) & (y >= lo[1]) & (z >= lo[2]) & (x <= hi[0]) & (y <= hi[1]) & (z <= hi[2]);
}

/* Slab test of rays o + t * d against one axis [lo, hi] of a box: narrows [tmin, tmax];
 * a ray parallel to the slab and outside it gets tmin = INFINITY (an empty interval). */
static inline void clip_slab(FV o, FV d, float lo, float hi, FV* tmin, FV* tmax) {
  const IV parallel = fabs(d) < 1e-12f;
  const FV safe_d = select(d, (FV)(1.0f), parallel);
  const FV t1 = (lo - o) / safe_d, t2 = (hi - o) / safe_d;
  const FV miss = select(*tmin, (FV)(INFINITY), (o < lo) | (o > hi));
  *tmin = select(fmax(*tmin, fmin(t1, t2)), miss, parallel);
  *tmax = select(fmin(*tmax, fmax(t1, t2)), *tmax, parallel);
}

/* One axis of a trilinear or bilinear lookup: the coordinate clamped into the buffer
 * [origin, origin + n), its lower index i0 and upper i1 relative to the buffer, and the
 * weight frac of i1. Clamping the coordinate (not the indices) puts a clamped sample's
 * whole weight on the edge voxel, which is SPEC §1's clamp to edge. */
#define AXIS(coord, origin, n, i0, i1, frac)                                  \
  const FV coord##_c = clamp(coord, (float)(origin), (float)((origin) + (n)-1)); \
  const FV coord##_f = floor(coord##_c);                                        \
  const FV frac = coord##_c - coord##_f;                                        \
  const IV i0 = CONVERT_IV(coord##_f) - (origin);                               \
  const IV i1 = min(i0 + 1, (IV)((n)-1));

/* Trilinear interpolation in a 3D buffer read through gather(p, index): rows r00 (lower
 * second and third index), r10 (upper second), r01 (upper third), r11 (both upper),
 * columns i0, i1 within each row; au, av, aw are the weights of the upper index of the
 * first, second and third axis. */
#define TRILINEAR(gather, p, r00, r10, r01, r11, i0, i1, au, av, aw)                        \
  mix(mix(mix(gather(p, (r00) + (i0)), gather(p, (r00) + (i1)), au),                       \
          mix(gather(p, (r10) + (i0)), gather(p, (r10) + (i1)), au), av),                  \
      mix(mix(gather(p, (r01) + (i0)), gather(p, (r01) + (i1)), au),                       \
          mix(gather(p, (r11) + (i0)), gather(p, (r11) + (i1)), au), av),                  \
      aw)

/* Narrow voxels by pairs (vector widths): the 32-bit word at voxel r + i0 holds voxels i0
 * and i0 + 1 of a row in its low bytes (little endian), so one load serves both of a row's
 * lookups, where TRILINEAR loads each (4 loads per sample instead of 8). i1 is i0 + 1
 * except at the buffer's last column, where the coordinate was clamped onto the voxel and
 * the weight of i1 is exactly 0: the neighbour's value (of the next row, or padding) then
 * changes nothing, bit for bit. */
#if VW > 1
static inline FV row_pair_mix(__global const VOXEL_T* vol, IV idx, FV a) {
  const IV w = WORDS(vol, idx, (int)sizeof(VOXEL_T));
  const IV m = (IV)(sizeof(VOXEL_T) == 1 ? 0xff : 0xffff);
  return mix(CONVERT_FV(w & m), CONVERT_FV((w >> (8 * (int)sizeof(VOXEL_T))) & m), a);
}
#define TRILINEAR_PAIRS(p, r00, r10, r01, r11, i0, au, av, aw)                       \
  mix(mix(row_pair_mix(p, (r00) + (i0), au), row_pair_mix(p, (r10) + (i0), au), av), \
      mix(row_pair_mix(p, (r01) + (i0), au), row_pair_mix(p, (r11) + (i0), au), av), aw)
#endif

/* Trilinear samples of the raw value at world points (x, y, z) (SPEC §1), from the brick
 * buffer, which holds every voxel a point the brick owns can touch. */
static inline FV sample_volume(const FrameParams* P, __global const VOXEL_T* vol, FV x,
                               FV y, FV z) {
  const FV u = x * P->to_voxel_scale[0] + P->to_voxel_offset[0];
  const FV v = y * P->to_voxel_scale[1] + P->to_voxel_offset[1];
  const FV w = z * P->to_voxel_scale[2] + P->to_voxel_offset[2];
  AXIS(u, P->buf_origin[0], P->buf_dims[0], u0, u1, au)
  AXIS(v, P->buf_origin[1], P->buf_dims[1], v0, v1, av)
  AXIS(w, P->buf_origin[2], P->buf_dims[2], w0, w1, aw)
  const int sx = P->buf_dims[0], sxy = P->buf_dims[0] * P->buf_dims[1];
  const IV r00 = v0 * sx + w0 * sxy, r10 = v1 * sx + w0 * sxy;
  const IV r01 = v0 * sx + w1 * sxy, r11 = v1 * sx + w1 * sxy;
#if VW > 1
  if (sizeof(VOXEL_T) < 4) return TRILINEAR_PAIRS(vol, r00, r10, r01, r11, u0, au, av, aw);
#endif
  return TRILINEAR(gather_voxel, vol, r00, r10, r01, r11, u0, u1, au, av, aw);
}

/* TF table position of raw values (SPEC §1: x = clamp((value - value_lo) * value_scale,
 * 0, 1), tables at x = i / (tf_size - 1)): lower entry ti and weight tw. */
#define TF_POSITION(P, value, ti, tw)                                                   \
  const FV tx_ = clamp(((value) - (P)->value_lo) * (P)->value_scale, 0.0f, 1.0f) *       \
                 (float)((P)->tf_size - 1);                                            \
  const IV ti = min(CONVERT_IV(tx_), (IV)((P)->tf_size - 2));                           \
  const FV tw = tx_ - CONVERT_FV(ti);

static inline FV tf_lookup(__global const float* table, IV i, FV w) {
  return mix(gather_float(table, i), gather_float(table, i + 1), w);
}

/* Whether continuous voxel coordinates u of one axis lie in the volume box. */
static inline IV axis_in_volume(FV u, int n) { return (u >= -0.5f) & (u <= (float)n - 0.5f); }
static inline IV in_volume(const FrameParams* P, FV x, FV y, FV z) {
  return axis_in_volume(x * P->to_voxel_scale[0] + P->to_voxel_offset[0], P->vol_dims[0]) &
         axis_in_volume(y * P->to_voxel_scale[1] + P->to_voxel_offset[1], P->vol_dims[1]) &
         axis_in_volume(z * P->to_voxel_scale[2] + P->to_voxel_offset[2], P->vol_dims[2]);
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
 * smooth TF); the half on each side makes that error zero-mean again.
 *
 * Both cases (point and segment) are computed for every lane and selected per lane. */
#define PREV_OUTSIDE (-1.0f)     /* the previous plane lies outside the volume / behind the eye */
#define PREV_UNREACHABLE (-2.0f) /* in the volume, but beyond this brick's ghost voxels */

/* Raw values to TF coordinates x in [0, 1] (SPEC §1). */
static inline FV tf_coordinate(const FrameParams* P, FV value) {
  return clamp((value - P->value_lo) * P->value_scale, 0.0f, 1.0f);
}
/* Table position of TF coordinates x: lower entry ti, weight tw. */
#define TF_CELL(P, x, ti, tw)                                                         \
  const FV ti##_t = (x) * (float)((P)->tf_size - 1);                                  \
  const IV ti = min(CONVERT_IV(ti##_t), (IV)((P)->tf_size - 2));                      \
  const FV tw = ti##_t - CONVERT_FV(ti);
/* The lanes whose segment xf..xb is classified by the plain table at its middle value:
 * when there is no previous sample (then at xb), and when both ends lie within one table
 * cell, where the table is linear and its middle value is the segment's exact mean (and
 * the difference of running integrals would only add float cancellation). */
static inline IV segment_is_point(const FrameParams* P, FV xf, FV xb) {
  return (xf < 0.0f) | (fabs(xb - xf) * (float)(P->tf_size - 1) < 1.0f);
}
/* Declares, for segments xf..xb: `point` (segment_is_point), the table positions of the
 * middle (pm, wm), of xb (pb, wb) and of xf (pf, wf), and `run`, the segment's extent in x
 * (1 where the point case holds, so that every lane's division stays finite). */
#define SEGMENT(P, xf, xb)                                                            \
  const IV point = segment_is_point(P, xf, xb);                                       \
  TF_CELL(P, select(0.5f * ((xf) + (xb)), (xb), (xf) < 0.0f), pm, wm)                 \
  TF_CELL(P, (xb), pb, wb)                                                            \
  TF_CELL(P, fmax((xf), 0.0f), pf, wf)                                                \
  const FV run = select((xb) - (xf), (FV)(1.0f), point);
/* A running integral's difference between the segment's ends. */
static inline FV cumulative_diff(__global const float* integral, IV pb, FV wb, IV pf, FV wf) {
  return tf_lookup(integral, pb, wb) - tf_lookup(integral, pf, wf);
}
/* Which of the two classifications the lanes `taken` need: SEGMENT_LONG where some lane's
 * segment is longer than a table cell (the running integrals, four gathers a table),
 * SEGMENT_POINT where some lane's is a point (the plain table, two). A group of lanes that
 * needs only one skips the other's gathers (with the 4096-entry default table nearly every
 * segment in tissue is longer than a cell, and in air every one is a point); SEGMENT_MEAN
 * then leaves 0 in the lanes of the case not computed, which no taken lane is. */
#define SEGMENT_LONG 1
#define SEGMENT_POINT 2
static inline int segment_cases(IV taken, IV point) {
  return (ANY(taken & NOT(point)) ? SEGMENT_LONG : 0) | (ANY(taken & point) ? SEGMENT_POINT : 0);
}
/* Declares `out`: a mean over the segments, `long_value` where the segment is longer than
 * a cell and `point_value` where it is a point (both expressions evaluated only for the
 * cases that `cases` holds); the select of both, bit for bit, in every lane of those. */
#define SEGMENT_MEAN(out, cases, point, long_value, point_value) \
  FV out = (FV)(0.0f);                                           \
  if ((cases) & SEGMENT_LONG) out = (long_value);                \
  if ((cases) & SEGMENT_POINT) out = select(out, (point_value), (point));

/* Whether a trilinear sample at continuous voxel coordinate u of one axis reads only
 * voxels the brick buffer holds. */
static inline IV axis_in_buffer(FV u, int n, int origin, int dims) {
  const IV i = CONVERT_IV(floor(u));
  return (clamp(i, 0, n - 1) >= origin) & (clamp(i + 1, 0, n - 1) <= origin + dims - 1);
}
/* For the lanes of `need`: the TF coordinate at the previous plane's point (x, y, z) of
 * the ray when the brick buffer can sample it there, else PREV_OUTSIDE or
 * PREV_UNREACHABLE; the other lanes keep `xf`. Only groups with such a lane (rays' first
 * samples in this brick) pay for the extra sample. */
static inline FV previous_sample(const FrameParams* P, __global const VOXEL_T* vol, IV need,
                                 FV xf, FV x, FV y, FV z) {
  if (!ANY(need)) return xf;
  const FV u = x * P->to_voxel_scale[0] + P->to_voxel_offset[0];
  const FV v = y * P->to_voxel_scale[1] + P->to_voxel_offset[1];
  const FV w = z * P->to_voxel_scale[2] + P->to_voxel_offset[2];
  const IV inside = need & in_volume(P, x, y, z);
  const IV ok = inside & axis_in_buffer(u, P->vol_dims[0], P->buf_origin[0], P->buf_dims[0]) &
                axis_in_buffer(v, P->vol_dims[1], P->buf_origin[1], P->buf_dims[1]) &
                axis_in_buffer(w, P->vol_dims[2], P->buf_origin[2], P->buf_dims[2]);
  const FV sx = select((FV)(0.0f), x, ok), sy = select((FV)(0.0f), y, ok), sz = select((FV)(0.0f), z, ok);
  const FV marker = select(xf, select((FV)(PREV_OUTSIDE), (FV)(PREV_UNREACHABLE), inside), need);
  return select(marker, tf_coordinate(P, sample_volume(P, vol, sx, sy, sz)), ok);
}
/* The sample's share of the segment behind it: half where the ray enters the volume
 * between the planes (see above), else all of it. */
static inline FV entry_share(FV xf) { return select((FV)(1.0f), (FV)(0.5f), xf == PREV_OUTSIDE); }
#endif

/* Where world points (x, y, z) fall on the light buffer: the four texels around each and
 * the bilinear weights, texel indices clamped to this brick's light rectangle, which
 * covers every texel its samples touch. One set of taps serves every plane of the light
 * buffer (translucency reads four at the same points). */
typedef struct {
  IV k00, k01, k10, k11; /* texels (i0, j0), (i1, j0), (i0, j1), (i1, j1) */
  FV au, av;
} LightTaps;

static inline LightTaps light_taps(const FrameParams* P, FV x, FV y, FV z) {
  const FV lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const FV lv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const FV fu = (lu - P->light_u0) / P->light_du - 0.5f - (float)P->lrect_x0;
  const FV fv = (lv - P->light_v0) / P->light_dv - 0.5f - (float)P->lrect_y0;
  AXIS(fu, 0, P->lrect_w, i0, i1, au)
  AXIS(fv, 0, P->lrect_h, j0, j1, av)
  LightTaps taps;
  taps.k00 = j0 * P->lrect_w + i0;
  taps.k01 = j0 * P->lrect_w + i1;
  taps.k10 = j1 * P->lrect_w + i0;
  taps.k11 = j1 * P->lrect_w + i1;
  taps.au = au;
  taps.av = av;
  return taps;
}

/* Bilinear value of one light-buffer plane at the taps. */
static inline FV light_at(const LightTaps* taps, __global const BUF_T* plane) {
  const FV t0 = mix(gather_buf(plane, taps->k00), gather_buf(plane, taps->k01), taps->au);
  const FV t1 = mix(gather_buf(plane, taps->k10), gather_buf(plane, taps->k11), taps->au);
  return mix(t0, t1, taps->av);
}

/* Bilinear transmittance from the light buffer at world points (x, y, z). */
static inline FV light_lookup(const FrameParams* P, __global const BUF_T* light, FV x, FV y, FV z) {
  const LightTaps taps = light_taps(P, x, y, z);
  return light_at(&taps, light);
}

#endif
