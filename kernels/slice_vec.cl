/* slice_vec.cl — the per-slice kernels of slice.cl with VW lanes per work-item (explicit
 * OpenCL vectors of VW = 4, 8 or 16 pixels or texels of one row). PoCL does not
 * vectorize slice.cl's scalar work-items (its SLP pass packs pairs of scalar operations
 * first, after which the work-item loop is refused; see README "Speed"), so on CPU
 * devices the lanes are written out: 16 lanes map onto AVX-512, 8 onto AVX2. The maths
 * is slice.cl's, lane by lane; lanes that take no sample (outside the brick, behind the
 * eye, terminated, past the row's end) compute with opacity 0, which leaves their
 * accumulators bit-identical, and every lane's addresses are clamped into its buffers.
 *
 * Same arguments and buffer layouts as slice.cl; the launch's x range counts groups of
 * VW pixels (texels). Defines: VOXEL_T, COUNT_SAMPLES, VW, BUFFER_HALF, PREINTEGRATED (the
 * pre-integrated classification of slice.cl and sampling.h, same extra arguments; both
 * its cases are computed and selected per lane).
 */
#include "buffer_storage.h"
#include "dtvr_shared.h"
#include "sampling_vec.h" /* lanes, gathers, trilinear sample, TF lookup */

#ifndef COUNT_SAMPLES
#define COUNT_SAMPLES 0
#endif
#ifndef PREINTEGRATED
#define PREINTEGRATED 0
#endif

#define VLOAD CAT(vload, VW)
#define VSTORE CAT(vstore, VW)
#if BUFFER_HALF
#define VLOAD_BUF CAT(vload_half, VW)
#define VSTORE_BUF CAT(vstore_half, VW)
#else
#define VLOAD_BUF VLOAD
#define VSTORE_BUF VSTORE
#endif

#define GATHER_BUF_LANE(c, n) out.s##c = BUF_LOAD(ptr, idx.s##c);
static inline FV gather_b(__global const BUF_T* ptr, IV idx) {
  FV out;
  LANES(GATHER_BUF_LANE)
  return out;
}

/* Vector masks are 0 or -1 per lane; scalar flags become full masks. */
static inline IV mask_of(int flag) { return (IV)(flag ? -1 : 0); }

static inline IV brick_owns_v(__constant const FrameParams* P, FV x, FV y, FV z) {
  return (x >= P->brick_lo[0]) & (y >= P->brick_lo[1]) & (z >= P->brick_lo[2]) &
         ((x < P->brick_hi[0]) | ((x <= P->brick_hi[0]) & mask_of(P->hi_inclusive[0]))) &
         ((y < P->brick_hi[1]) | ((y <= P->brick_hi[1]) & mask_of(P->hi_inclusive[1]))) &
         ((z < P->brick_hi[2]) | ((z <= P->brick_hi[2]) & mask_of(P->hi_inclusive[2])));
}

static inline IV in_closed_box_v(__constant const float* lo, __constant const float* hi, FV x, FV y, FV z) {
  return (x >= lo[0]) & (y >= lo[1]) & (z >= lo[2]) & (x <= hi[0]) & (y <= hi[1]) & (z <= hi[2]);
}

#if PREINTEGRATED
/* Pre-integrated classification, lane by lane as in sampling.h: the segment from the
 * previous sample's TF coordinate xf (negative: none) to xb. */
static inline FV tf_coordinate_v(__constant const FrameParams* P, FV value) {
  return clamp((value - P->value_lo) * P->value_scale, 0.0f, 1.0f);
}
/* Table position of TF coordinates x: lower entry ti, weight tw. */
#define TF_CELL_V(P, x, ti, tw)                                                       \
  const FV ti##_t = (x) * (float)((P)->tf_size - 1);                                  \
  const IV ti = min(CAT(convert_int, VW)(ti##_t), (IV)((P)->tf_size - 2));            \
  const FV tw = ti##_t - CONVERT_FV(ti);
/* The lanes whose segment the plain table classifies at its middle value (no previous
 * sample, or both ends within one table cell; see sampling.h segment_is_point). */
static inline IV segment_is_point_v(__constant const FrameParams* P, FV xf, FV xb) {
  return (xf < 0.0f) | (fabs(xb - xf) * (float)(P->tf_size - 1) < 1.0f);
}
/* Declares, for segments xf..xb: `point` (segment_is_point_v), the table positions of the
 * middle (pm, wm), of xb (pb, wb) and of xf (pf, wf), and `run`, the segment's extent in x
 * (1 where the point case holds, so that every lane's division stays finite). */
#define SEGMENT_V(P, xf, xb)                                                          \
  const IV point = segment_is_point_v(P, xf, xb);                                     \
  TF_CELL_V(P, select(0.5f * ((xf) + (xb)), (xb), (xf) < 0.0f), pm, wm)               \
  TF_CELL_V(P, (xb), pb, wb)                                                          \
  TF_CELL_V(P, fmax((xf), 0.0f), pf, wf)                                              \
  const FV run = select((xb) - (xf), (FV)(1.0f), point);
static inline FV cumulative_diff_v(__global const float* integral, IV pb, FV wb, IV pf, FV wf) {
  return tf_lookup_v(integral, pb, wb) - tf_lookup_v(integral, pf, wf);
}
/* sampling.h's markers and volume / buffer tests, per lane. */
#define PREV_OUTSIDE (-1.0f)
#define PREV_UNREACHABLE (-2.0f)
static inline IV axis_in_volume_v(FV u, int n) { return (u >= -0.5f) & (u <= (float)n - 0.5f); }
static inline IV axis_in_buffer_v(FV u, int n, int origin, int dims) {
  const IV i = CAT(convert_int, VW)(floor(u));
  return (clamp(i, 0, n - 1) >= origin) & (clamp(i + 1, 0, n - 1) <= origin + dims - 1);
}
static inline IV in_volume_v(__constant const FrameParams* P, FV x, FV y, FV z) {
  return axis_in_volume_v(x * P->to_voxel_scale[0] + P->to_voxel_offset[0], P->vol_dims[0]) &
         axis_in_volume_v(y * P->to_voxel_scale[1] + P->to_voxel_offset[1], P->vol_dims[1]) &
         axis_in_volume_v(z * P->to_voxel_scale[2] + P->to_voxel_offset[2], P->vol_dims[2]);
}
/* sampling.h previous_sample for the lanes of `need`; the others keep `xf`. Only groups
 * with such a lane (rays' first samples in this brick) pay for the extra sample. */
static inline FV previous_sample_v(__constant const FrameParams* P, __global const VOXEL_T* vol, IV need,
                                   FV xf, FV x, FV y, FV z) {
  if (!any(need)) return xf;
  const FV u = x * P->to_voxel_scale[0] + P->to_voxel_offset[0];
  const FV v = y * P->to_voxel_scale[1] + P->to_voxel_offset[1];
  const FV w = z * P->to_voxel_scale[2] + P->to_voxel_offset[2];
  const IV inside = need & in_volume_v(P, x, y, z);
  const IV ok = inside & axis_in_buffer_v(u, P->vol_dims[0], P->buf_origin[0], P->buf_dims[0]) &
                axis_in_buffer_v(v, P->vol_dims[1], P->buf_origin[1], P->buf_dims[1]) &
                axis_in_buffer_v(w, P->vol_dims[2], P->buf_origin[2], P->buf_dims[2]);
  const FV sx = select((FV)(0.0f), x, ok), sy = select((FV)(0.0f), y, ok), sz = select((FV)(0.0f), z, ok);
  const FV marker = select(xf, select((FV)(PREV_OUTSIDE), (FV)(PREV_UNREACHABLE), inside), need);
  return select(marker, tf_coordinate_v(P, sample_volume_v(P, vol, sx, sy, sz)), ok);
}
/* sampling.h entry_share. */
static inline FV entry_share_v(FV xf) { return select((FV)(1.0f), (FV)(0.5f), xf == PREV_OUTSIDE); }
#endif

static inline FV light_lookup_v(__constant const FrameParams* P, __global const BUF_T* light, FV x, FV y,
                                FV z) {
  const FV lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const FV lv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const FV fu = (lu - P->light_u0) / P->light_du - 0.5f - (float)P->lrect_x0;
  const FV fv = (lv - P->light_v0) / P->light_dv - 0.5f - (float)P->lrect_y0;
  AXIS_V(fu, 0, P->lrect_w, i0, i1, au)
  AXIS_V(fv, 0, P->lrect_h, j0, j1, av)
  const FV t0 = mix(gather_b(light, j0 * P->lrect_w + i0), gather_b(light, j0 * P->lrect_w + i1), au);
  const FV t1 = mix(gather_b(light, j1 * P->lrect_w + i0), gather_b(light, j1 * P->lrect_w + i1), au);
  return mix(t0, t1, av);
}

/* Loads and stores of VW consecutive buffer values of a row that may end inside the group. */
#define LOAD_LANE(c, n) if (n < count) out.s##c = BUF_LOAD(p, n);
static inline FV load_row(__global const BUF_T* p, int count) {
  if (count >= VW) return VLOAD_BUF(0, p);
  FV out = (FV)(0.0f);
  LANES(LOAD_LANE)
  return out;
}
#define STORE_LANE(c, n) if (n < count) BUF_STORE(p, n, v.s##c);
static inline void store_row(__global BUF_T* p, int count, FV v) {
  if (count >= VW) {
    VSTORE_BUF(v, 0, p);
    return;
  }
  LANES(STORE_LANE)
}
#define ADD_LANE(c, n) if (n < count) p[n] += add.s##c;
static inline void add_row(__global int* p, int count, IV add) { LANES(ADD_LANE) }

__kernel void eye_slice(__constant const FrameParams* P, float position, __global const VOXEL_T* vol,
                        __global const float* tf_sigma, __global const float* tf_r,
                        __global const float* tf_g, __global const float* tf_b,
                        __global const BUF_T* light, __global BUF_T* eye_r,
                        __global BUF_T* eye_g, __global BUF_T* eye_b, __global BUF_T* eye_a,
                        __global int* counts
#if PREINTEGRATED
                        , __global BUF_T* eye_prev, __global const float* cum_sigma,
                        __global const float* cum_r, __global const float* cum_g,
                        __global const float* cum_b
#endif
                        ) {
  const int lx0 = get_global_id(0) * VW, ly = get_global_id(1);
  if (lx0 >= P->frame_w || ly >= P->frame_h) return;
  const int count = min(VW, P->frame_w - lx0);
  const FV px = 2.0f * (CONVERT_FV((IV)(lx0 + P->frame_x0)) + IOTA + 0.5f) / (float)P->image_w - 1.0f;
  const float py = 1.0f - 2.0f * ((float)(ly + P->frame_y0) + 0.5f) / (float)P->image_h;

  /* The eye rays of SPEC §3. */
  FV ox, oy, oz, dx, dy, dz;
  eye_rays_v(P, px, py, &ox, &oy, &oz, &dx, &dy, &dz);
  const FV dn = dx * P->slice_normal[0] + dy * P->slice_normal[1] + dz * P->slice_normal[2];
  const FV on = ox * P->slice_normal[0] + oy * P->slice_normal[1] + oz * P->slice_normal[2];
  const FV adn = fmax(fabs(dn), 1e-7f);
  const FV t = (position - on) / select(adn, -adn, dn < 0.0f);
  IV active = (fabs(dn) >= 1e-7f) & (t >= 0.0f) & (IOTA < (float)count);
  /* Lanes without a sample are moved to the origin so that every value stays finite. */
  const FV x = select((FV)(0.0f), ox + t * dx, active);
  const FV y = select((FV)(0.0f), oy + t * dy, active);
  const FV z = select((FV)(0.0f), oz + t * dz, active);
  active &= brick_owns_v(P, x, y, z);

  const int idx = ly * P->frame_w + lx0;
  const FV acc_r = load_row(eye_r + idx, count), acc_g = load_row(eye_g + idx, count);
  const FV acc_b = load_row(eye_b + idx, count), acc_a = load_row(eye_a + idx, count);
  const IV front_to_back = dn > 0.0f;
  active &= ~(front_to_back & (acc_a > P->eye_termination));

#if PREINTEGRATED
  const FV xb = tf_coordinate_v(P, sample_volume_v(P, vol, x, y, z));
  const FV stored = load_row(eye_prev + idx, count);
  store_row(eye_prev + idx, count, select(stored, xb, active));
  const FV t_prev = t - P->slice_spacing / select(adn, -adn, dn < 0.0f); /* on the previous plane */
  const FV xf = previous_sample_v(P, vol, active & (stored < 0.0f) & (t_prev >= 0.0f), stored,
                                  ox + t_prev * dx, oy + t_prev * dy, oz + t_prev * dz);
  SEGMENT_V(P, xf, xb)
  const FV ds = cumulative_diff_v(cum_sigma, pb, wb, pf, wf);
  const FV sigma = select(fmax(ds / run, 0.0f), tf_lookup_v(tf_sigma, pm, wm), point);
  const FV inv_ds = select(1.0f / ds, (FV)(0.0f), ds == 0.0f);
/* A channel's sigma-weighted mean over the segment (sampling.h segment_colour). */
#define SAMPLE_COLOUR_V(tf_c, cum_c)                                                       \
  select(fmax(cumulative_diff_v(cum_c, pb, wb, pf, wf) * inv_ds, 0.0f), tf_lookup_v(tf_c, pm, wm), point)
#else
  TF_POSITION_V(P, sample_volume_v(P, vol, x, y, z), ti, tw)
  const FV sigma = tf_lookup_v(tf_sigma, ti, tw);
#define SAMPLE_COLOUR_V(tf_c, cum_c) tf_lookup_v(tf_c, ti, tw)
#endif
  /* -expm1, not 1 - exp: for sigma h near 1e-5 float exp lands within ulps of 1 and fine
   * slicing of a thin medium then loses its opacity (tests/stability_cases_test.cpp). */
#if PREINTEGRATED
  /* Halves where the ray enters or leaves the volume between planes (sampling.h). */
  const FV t_next = t + P->slice_spacing / select(adn, -adn, dn < 0.0f);
  const FV share = entry_share_v(xf) + select((FV)(0.5f), (FV)(0.0f),
                                               in_volume_v(P, ox + t_next * dx, oy + t_next * dy, oz + t_next * dz));
  const FV alpha = select((FV)(0.0f), -expm1(-sigma * share * P->slice_spacing / adn), active);
#else
  const FV alpha = select((FV)(0.0f), -expm1(-sigma * P->slice_spacing / adn), active);
#endif
#if COUNT_SAMPLES
  add_row(counts + idx, count, -active);
#endif
  /* Light through half of the sample's own slab (the midpoint rule, see slice.cl). */
#if PREINTEGRATED
  /* At the segment's middle, half a segment back along the ray, where the light buffer
   * is right for it (see slice.cl). */
  const FV tm = 0.5f * (t + t_prev);
  const IV mid = active & (xf >= 0.0f) & in_closed_box_v(P->light_lo, P->light_hi, ox + tm * dx, oy + tm * dy, oz + tm * dz);
  const FV mx = select(x, ox + tm * dx, mid);
  const FV my = select(y, oy + tm * dy, mid);
  const FV mz = select(z, oz + tm * dz, mid);
  const FV through = light_lookup_v(P, light, mx, my, mz) * exp(-sigma * P->light_half_step);
#else
  const FV through = light_lookup_v(P, light, x, y, z) * exp(-sigma * P->light_half_step);
#endif
  const FV lit = P->ambient + (1.0f - P->ambient) * through;
  const FV cr = alpha * SAMPLE_COLOUR_V(tf_r, cum_r) * P->light_color[0] * lit;
  const FV cg = alpha * SAMPLE_COLOUR_V(tf_g, cum_g) * P->light_color[1] * lit;
  const FV cb = alpha * SAMPLE_COLOUR_V(tf_b, cum_b) * P->light_color[2] * lit;
  const FV rest = 1.0f - acc_a, keep = 1.0f - alpha;
  store_row(eye_r + idx, count, select(cr + keep * acc_r, acc_r + rest * cr, front_to_back));
  store_row(eye_g + idx, count, select(cg + keep * acc_g, acc_g + rest * cg, front_to_back));
  store_row(eye_b + idx, count, select(cb + keep * acc_b, acc_b + rest * cb, front_to_back));
  store_row(eye_a + idx, count, select(alpha + keep * acc_a, acc_a + rest * alpha, front_to_back));
}

/* Slab test of light rays against one axis of the receiver's box (see sampling.h). */
static inline void clip_slab_v(FV o, float d, float lo, float hi, FV* tmin, FV* tmax) {
  if (fabs(d) < 1e-12f) {
    *tmin = select(*tmin, (FV)(INFINITY), (o < lo) | (o > hi));
    return;
  }
  const FV t1 = (lo - o) / d, t2 = (hi - o) / d;
  *tmin = fmax(*tmin, fmin(t1, t2));
  *tmax = fmin(*tmax, fmax(t1, t2));
}

__kernel void light_slice(__constant const FrameParams* P, float position, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, __global BUF_T* light,
                          __global int* counts
#if PREINTEGRATED
                          , __global BUF_T* light_prev, __global const float* cum_sigma
#endif
                          ) {
  const int li0 = get_global_id(0) * VW, lj = get_global_id(1);
  if (li0 >= P->lrect_w || lj >= P->lrect_h) return;
  const int count = min(VW, P->lrect_w - li0);
  const int idx = lj * P->lrect_w + li0;
  const FV trans = load_row(light + idx, count);

  const FV a = P->light_u0 + (CONVERT_FV((IV)(li0 + P->lrect_x0)) + IOTA + 0.5f) * P->light_du;
  const float b = P->light_v0 + ((float)(lj + P->lrect_y0) + 0.5f) * P->light_dv;
  const FV qx = a * P->light_u[0] + b * P->light_v[0];
  const FV qy = a * P->light_u[1] + b * P->light_v[1];
  const FV qz = a * P->light_u[2] + b * P->light_v[2];
  const FV qn = qx * P->slice_normal[0] + qy * P->slice_normal[1] + qz * P->slice_normal[2];
  const float ln = P->light_dir[0] * P->slice_normal[0] + P->light_dir[1] * P->slice_normal[1] +
                   P->light_dir[2] * P->slice_normal[2];
  const FV lambda = (position - qn) / ln;
  const FV x = qx + lambda * P->light_dir[0];
  const FV y = qy + lambda * P->light_dir[1];
  const FV z = qz + lambda * P->light_dir[2];
  IV active = (IOTA < (float)count) & (trans >= P->light_termination);
  active &= P->light_grown ? in_closed_box_v(P->light_lo, P->light_hi, x, y, z) : brick_owns_v(P, x, y, z);
  if (P->has_exclusion) {
    FV tmin = (FV)(-INFINITY), tmax = (FV)(INFINITY);
    clip_slab_v(qx, P->light_dir[0], P->excl_lo[0], P->excl_hi[0], &tmin, &tmax);
    clip_slab_v(qy, P->light_dir[1], P->excl_lo[1], P->excl_hi[1], &tmin, &tmax);
    clip_slab_v(qz, P->light_dir[2], P->excl_lo[2], P->excl_hi[2], &tmin, &tmax);
    active &= (tmin <= tmax) & (position < qn + tmin * ln);
  }
#if PREINTEGRATED
  const FV xb = tf_coordinate_v(P, sample_volume_v(P, vol, x, y, z));
  const FV stored = load_row(light_prev + idx, count);
  store_row(light_prev + idx, count, select(stored, xb, active));
  const FV lp = (position - P->slice_spacing - qn) / ln; /* on the previous plane */
  const FV xf = previous_sample_v(P, vol, active & (stored < 0.0f), stored, qx + lp * P->light_dir[0],
                                  qy + lp * P->light_dir[1], qz + lp * P->light_dir[2]);
  SEGMENT_V(P, xf, xb)
  const FV mean = select(fmax(cumulative_diff_v(cum_sigma, pb, wb, pf, wf) / run, 0.0f),
                         tf_lookup_v(tf_sigma, pm, wm), point);
  const FV sigma = select((FV)(0.0f), mean, active);
#else
  TF_POSITION_V(P, sample_volume_v(P, vol, x, y, z), ti, tw)
  const FV sigma = select((FV)(0.0f), tf_lookup_v(tf_sigma, ti, tw), active);
#endif
#if COUNT_SAMPLES
  add_row(counts + idx, count, -active);
#endif
#if PREINTEGRATED
  store_row(light + idx, count, trans * exp(-sigma * entry_share_v(xf) * P->light_step));
#else
  store_row(light + idx, count, trans * exp(-sigma * P->light_step));
#endif
}
