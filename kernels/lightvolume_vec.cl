/* lightvolume_vec.cl — lightvolume.cl's cast_rays with VW lanes per work-item (VW = 4, 8
 * or 16 pixels of one row, explicit OpenCL vectors): PoCL leaves the scalar kernel's
 * per-pixel loop scalar on CPUs (README "Two methods"), as it does the slicer's, so the
 * lanes are written out as in slice_vec.cl. The maths is lightvolume.cl's, lane by lane:
 * the eye ray clipped to the volume box, n = ceil(length / step) equal segments sampled
 * at their midpoints, the light volume looked up trilinearly, front-to-back compositing
 * with -expm1(-sigma h) and early termination above eye_termination. A group marches
 * until its last lane is done; lanes that are done (no hit, past their n segments,
 * terminated, past the row's end) composite with opacity 0, which leaves their colour
 * and transmittance bit-identical, and sample at finite points whose addresses are
 * clamped into the buffers.
 *
 * light_sweep likewise: VW texels of a row of the light grid march their light rays
 * together (every lane has the same nw depth nodes); lanes outside their ray's part of
 * the box or below light_termination keep their transmittance by select().
 *
 * Same arguments and buffer layouts as lightvolume.cl's kernels, except that the
 * FrameParams come in a __constant buffer (what sampling_vec.h reads); the launches' x
 * ranges count groups of VW pixels (texels). Defines: VOXEL_T, VW.
 */
#include "dtvr_shared.h"
#include "sampling_vec.h"

/* The slab test of sampling.h clip_slab for rays o + t * d with per-lane directions. */
static inline void clip_slab_lanes(FV o, FV d, float lo, float hi, FV* tmin, FV* tmax) {
  const IV parallel = fabs(d) < 1e-12f;
  const FV safe_d = select(d, (FV)(1.0f), parallel);
  const FV t1 = (lo - o) / safe_d, t2 = (hi - o) / safe_d;
  const FV miss = select(*tmin, (FV)(INFINITY), (o < lo) | (o > hi));
  *tmin = select(fmax(*tmin, fmin(t1, t2)), miss, parallel);
  *tmax = select(fmin(*tmax, fmax(t1, t2)), *tmax, parallel);
}

/* lightvolume.cl lv_lookup per lane: trilinear transmittance at world points (x, y, z),
 * indices clamped to the grid (the same values: a clamped coordinate's weight falls on
 * the edge node either way). */
static inline FV lv_lookup_v(__constant const FrameParams* P, float w0, float dw, int nw,
                             __global const float* lv, FV x, FV y, FV z) {
  const FV lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const FV lvv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const FV lw = x * P->light_dir[0] + y * P->light_dir[1] + z * P->light_dir[2];
  const FV fu = (lu - P->light_u0) / P->light_du - 0.5f;
  const FV fv = (lvv - P->light_v0) / P->light_dv - 0.5f;
  const FV fw = (lw - w0) / dw;
  const int ru = P->light_res_u, rv = P->light_res_v;
  AXIS_V(fu, 0, ru, i0, i1, au)
  AXIS_V(fv, 0, rv, j0, j1, av)
  AXIS_V(fw, 0, nw, k0, k1, aw)
  const int plane = ru * rv;
  const IV r00 = k0 * plane + j0 * ru, r10 = k0 * plane + j1 * ru;
  const IV r01 = k1 * plane + j0 * ru, r11 = k1 * plane + j1 * ru;
  const FV c00 = mix(gather_f(lv, r00 + i0), gather_f(lv, r00 + i1), au);
  const FV c10 = mix(gather_f(lv, r10 + i0), gather_f(lv, r10 + i1), au);
  const FV c01 = mix(gather_f(lv, r01 + i0), gather_f(lv, r01 + i1), au);
  const FV c11 = mix(gather_f(lv, r11 + i0), gather_f(lv, r11 + i1), au);
  return mix(mix(c00, c10, av), mix(c01, c11, av), aw);
}

/* Stores VW consecutive floats of a row that may end inside the group. */
#define STORE_LANE(c, n) if (n < count) p[n] = v.s##c;
static inline void store_lanes(__global float* p, int count, FV v) {
  if (count >= VW) {
    CAT(vstore, VW)(v, 0, p);
    return;
  }
  LANES(STORE_LANE)
}
#define STORE_INT_LANE(c, n) if (n < count) p[n] = v.s##c;
static inline void store_int_lanes(__global int* p, int count, IV v) { LANES(STORE_INT_LANE) }

__kernel void light_sweep(__constant const FrameParams* P, float w0, float dw, int nw,
                          __global const VOXEL_T* vol, __global const float* tf_sigma,
                          __global float* lv, __global int* counts) {
  const int i0 = get_global_id(0) * VW, j = get_global_id(1);
  if (i0 >= P->light_res_u || j >= P->light_res_v) return;
  const int count = min(VW, P->light_res_u - i0);
  /* The texels' light rays: q + w * light_dir, q on the light plane through the origin. */
  const FV a = P->light_u0 + (CONVERT_FV((IV)(i0)) + IOTA + 0.5f) * P->light_du;
  const float b = P->light_v0 + ((float)j + 0.5f) * P->light_dv;
  const FV qx = a * P->light_u[0] + b * P->light_v[0];
  const FV qy = a * P->light_u[1] + b * P->light_v[1];
  const FV qz = a * P->light_u[2] + b * P->light_v[2];
  FV wa = (FV)(-INFINITY), wb = (FV)(INFINITY);
  clip_slab_lanes(qx, (FV)(P->light_dir[0]), P->brick_lo[0], P->brick_hi[0], &wa, &wb);
  clip_slab_lanes(qy, (FV)(P->light_dir[1]), P->brick_lo[1], P->brick_hi[1], &wa, &wb);
  clip_slab_lanes(qz, (FV)(P->light_dir[2]), P->brick_lo[2], P->brick_hi[2], &wa, &wb);
  const int plane = P->light_res_u * P->light_res_v;
  int idx = j * P->light_res_u + i0;
  FV T = (FV)(1.0f);
  IV samples = (IV)(0);
  store_lanes(lv + idx, count, T);
  for (int k = 1; k < nw; ++k) {
    idx += plane;
    const FV lo = fmax((FV)(w0 + (float)(k - 1) * dw), wa);
    const FV hi = fmin((FV)(w0 + (float)k * dw), wb);
    const IV live = (hi > lo) & (T >= P->light_termination);
    if (any(live)) {
      /* Lanes that are not live sample at q: finite (lo and hi may be infinite there). */
      const FV w = select((FV)(0.0f), 0.5f * (lo + hi), live);
      TF_POSITION_V(P, sample_volume_v(P, vol, qx + w * P->light_dir[0], qy + w * P->light_dir[1],
                                       qz + w * P->light_dir[2]), ti, tw)
      const FV sigma = tf_lookup_v(tf_sigma, ti, tw);
      T = select(T, T * exp(-sigma * (hi - lo)), live);
      samples -= live;
    }
    store_lanes(lv + idx, count, T);
  }
  store_int_lanes(counts + j * P->light_res_u + i0, count, samples);
}

#define MAX_LANE(c, n) most = max(most, v.s##c);
static inline int max_lane(IV v) {
  int most = v.s0;
  LANES(MAX_LANE)
  return most;
}

__kernel void cast_rays(__constant const FrameParams* P, float step, float w0, float dw, int nw,
                        __global const VOXEL_T* vol, __global const float* tf_sigma,
                        __global const float* tf_r, __global const float* tf_g,
                        __global const float* tf_b, __global const float* lv,
                        __global float* image, __global int* counts) {
  const int x0 = get_global_id(0) * VW, y = get_global_id(1);
  if (x0 >= P->image_w || y >= P->image_h) return;
  const int count = min(VW, P->image_w - x0);
  /* The eye rays of SPEC §3 (unit directions: t is world distance). */
  const FV px = 2.0f * (CONVERT_FV((IV)(x0)) + IOTA + 0.5f) / (float)P->image_w - 1.0f;
  const float py = 1.0f - 2.0f * ((float)y + 0.5f) / (float)P->image_h;
  FV ox, oy, oz, dx, dy, dz;
  eye_rays_v(P, px, py, &ox, &oy, &oz, &dx, &dy, &dz);

  FV t0 = (FV)(-INFINITY), t1 = (FV)(INFINITY);
  clip_slab_lanes(ox, dx, P->brick_lo[0], P->brick_hi[0], &t0, &t1);
  clip_slab_lanes(oy, dy, P->brick_lo[1], P->brick_hi[1], &t0, &t1);
  clip_slab_lanes(oz, dz, P->brick_lo[2], P->brick_hi[2], &t0, &t1);
  t0 = fmax(t0, 0.0f); /* only t >= 0 counts (SPEC §3) */
  const IV hit = (t1 > t0) & (IOTA < (float)count);
  /* Lanes that miss march from the ray's origin with h = 0: finite, and never live. */
  const FV length = select((FV)(0.0f), t1 - t0, hit);
  const FV start = select((FV)(0.0f), t0, hit);
  const IV n = select((IV)(0), max((IV)(1), CAT(convert_int, VW)(ceil(length / step))), hit);
  const FV h = length / CONVERT_FV(max(n, (IV)(1)));

  FV cr = (FV)(0.0f), cg = (FV)(0.0f), cb = (FV)(0.0f), T = (FV)(1.0f);
  IV samples = (IV)(0);
  IV live = n > 0;
  const int n_max = max_lane(n);
  for (int s = 0; s < n_max && any(live); ++s) {
    live &= (IV)(s) < n;
    const FV t = start + ((float)s + 0.5f) * h;
    const FV x3 = ox + t * dx, y3 = oy + t * dy, z3 = oz + t * dz;
    TF_POSITION_V(P, sample_volume_v(P, vol, x3, y3, z3), ti, tw)
    const FV sigma = tf_lookup_v(tf_sigma, ti, tw);
    samples -= live;
    /* -expm1, not 1 - exp: see lightvolume.cl. */
    const FV alpha = select((FV)(0.0f), -expm1(-sigma * h), live);
    const FV through = lv_lookup_v(P, w0, dw, nw, lv, x3, y3, z3);
    const FV lit = P->ambient + (1.0f - P->ambient) * through;
    const FV w = T * alpha * lit;
    cr += w * tf_lookup_v(tf_r, ti, tw) * P->light_color[0];
    cg += w * tf_lookup_v(tf_g, ti, tw) * P->light_color[1];
    cb += w * tf_lookup_v(tf_b, ti, tw) * P->light_color[2];
    T *= 1.0f - alpha;
    live &= ~((1.0f - T) > P->eye_termination);
  }
  const int pixel = y * P->image_w + x0;
#define STORE_PIXEL(c, n)                                                            \
  if (n < count) {                                                                   \
    vstore4((float4)(cr.s##c, cg.s##c, cb.s##c, 1.0f - T.s##c), pixel + n, image);  \
    counts[pixel + n] = samples.s##c;                                                \
  }
  LANES(STORE_PIXEL)
}
