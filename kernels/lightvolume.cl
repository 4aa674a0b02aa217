/* lightvolume.cl — the second method: ray casting with a precomputed 3D light volume.
 * Same optical model as the slicer and the reference integrator (SPEC §2), two kernels
 * per frame:
 *
 *   light_sweep: fills the light volume, a grid ALIGNED TO THE LIGHT: the slicer's 2D
 *                light grid (FrameParams light_u/light_v/light_u0/..., res_u x res_v
 *                texels over the volume box's projection along the light) times `nw`
 *                depth nodes w_k = w0 + k * dw along the propagation direction light_dir,
 *                from the box's nearest corner (w0) to its farthest. Each texel's light
 *                ray is marched once, writing T at every node: T(w_0) = 1,
 *                T(w_k) = T(w_{k-1}) * exp(-sigma * len), len the part of [w_{k-1}, w_k]
 *                inside the box and sigma sampled at that part's midpoint (the reference's
 *                midpoint rule, exact in a homogeneous box). Why light-aligned rather than
 *                the classic slice-by-slice propagation on the voxel grid (T(slice k) =
 *                bilinear T(slice k-1) * (1 - alpha)): the classic scheme re-interpolates
 *                the transmittance at every slice, which smears shadows (numerical
 *                diffusion, first order in the grid spacing for oblique lights); here
 *                each texel is one exact light ray and only the final lookup interpolates.
 *   cast_rays:   per pixel, the eye ray of SPEC §3 clipped to the box, cut into
 *                n = ceil(length / step) equal segments (as the reference does), each
 *                sampled at its midpoint (trilinear, SPEC §1; TF table as the slicer),
 *                lit by a trilinear lookup of the light volume at that point, composited
 *                front to back with the segment's exact opacity -expm1(-sigma h), and
 *                stopped once the opacity exceeds eye_termination.
 *
 * Light early termination as in the slicer: a light ray whose transmittance fell below
 * light_termination is attenuated no further.
 *
 * A work-item takes VW consecutive pixels (texels) of one row (lanes.h: VW = 1 on GPUs,
 * 16 or 8 on CPU devices, whose OpenCL leaves a scalar work-item's per-pixel loop
 * scalar); the launches' x ranges count groups of VW pixels (texels). A group marches
 * until its last lane is done: lanes that are done (no hit, past their n segments,
 * terminated, past the row's end) composite with opacity 0 and light lanes outside
 * their ray's part of the box or below light_termination keep their transmittance by
 * select(), which leaves their results bit-identical; they sample at finite points
 * whose addresses are clamped into the buffers. Every light lane has the same nw nodes.
 *
 * Light volume layout: node (i, j, k) at lv[(k * res_v + j) * res_u + i] (texels of one
 * depth contiguous, so neighbouring lanes and work-items write neighbouring floats); a
 * float buffer, as are the image (RGBA per pixel) and the TF tables.
 * FrameParams (by value, as in slice.cl): the whole volume is the one brick (buf_origin 0,
 * buf_dims = vol_dims), brick_lo/brick_hi hold the volume box.
 * Defines: VOXEL_T (uchar, ushort, float); VW (1, 4, 8, 16); SCATTERING (0/1):
 * translucency (scattering.h), with three more volumes of scattered light beside lv and,
 * instead of light_sweep, one light_plane launch per depth node followed by that
 * plane's spread_plane steps: the nodes of one depth lie on a plane perpendicular to
 * the light, so the sideways spread is taken at equal depth, as the model has it, at
 * every view.
 */
#include "dtvr_shared.h"
#include "lanes.h"
#include "sampling.h"
#include "scattering.h"

#if BUFFER_HALF
#error "lightvolume.cl stores floats (store_row of buffer_storage.h with BUFFER_HALF 0)"
#endif

/* The parametric intervals [*t0, *t1] of rays o + t * d inside the volume box (faces
 * inside); empty where *t0 > *t1. */
static inline void clip_to_box(const FrameParams* P, FV ox, FV oy, FV oz, FV dx, FV dy,
                               FV dz, FV* t0, FV* t1) {
  *t0 = (FV)(-INFINITY);
  *t1 = (FV)(INFINITY);
  clip_slab(ox, dx, P->brick_lo[0], P->brick_hi[0], t0, t1);
  clip_slab(oy, dy, P->brick_lo[1], P->brick_hi[1], t0, t1);
  clip_slab(oz, dz, P->brick_lo[2], P->brick_hi[2], t0, t1);
}

/* Extinction at world points inside the box. */
static inline FV lv_sigma(const FrameParams* P, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, FV x, FV y, FV z) {
  TF_POSITION(P, sample_volume(P, vol, x, y, z), ti, tw)
  return tf_lookup(tf_sigma, ti, tw);
}

/* The light rays of texels (i0 .. i0 + VW - 1, j): q + w * light_dir with q on the light
 * plane through the origin, and the part [*wa, *wb] of each inside the box. */
static inline void texel_rays(const FrameParams* P, int i0, int j, FV* qx, FV* qy, FV* qz, FV* wa, FV* wb) {
  const FV a = P->light_u0 + (CONVERT_FV((IV)(i0)) + IOTA + 0.5f) * P->light_du;
  const float b = P->light_v0 + ((float)j + 0.5f) * P->light_dv;
  *qx = a * P->light_u[0] + b * P->light_v[0];
  *qy = a * P->light_u[1] + b * P->light_v[1];
  *qz = a * P->light_u[2] + b * P->light_v[2];
  clip_to_box(P, *qx, *qy, *qz, (FV)(P->light_dir[0]), (FV)(P->light_dir[1]), (FV)(P->light_dir[2]), wa, wb);
}

__kernel void light_sweep(FrameParams params, float w0, float dw, int nw,
                          __global const VOXEL_T* vol, __global const float* tf_sigma,
                          __global float* lv, __global int* counts) {
  const FrameParams* P = &params;
  const int i0 = get_global_id(0) * VW, j = get_global_id(1);
  if (i0 >= P->light_res_u || j >= P->light_res_v) return;
  const int count = min(VW, P->light_res_u - i0);
  FV qx, qy, qz, wa, wb;
  texel_rays(P, i0, j, &qx, &qy, &qz, &wa, &wb);
  const int plane = P->light_res_u * P->light_res_v;
  int idx = j * P->light_res_u + i0;
  FV T = (FV)(1.0f);
  IV samples = (IV)(0);
  store_row(lv + idx, count, T);
  for (int k = 1; k < nw; ++k) {
    idx += plane;
    const FV lo = fmax((FV)(w0 + (float)(k - 1) * dw), wa);
    const FV hi = fmin((FV)(w0 + (float)k * dw), wb);
    const IV live = (hi > lo) & (T >= P->light_termination);
    if (ANY(live)) {
      /* Lanes that are not live sample at q: finite (lo and hi may be infinite there). */
      const FV w = select((FV)(0.0f), 0.5f * (lo + hi), live);
      const FV sigma = lv_sigma(P, vol, tf_sigma, qx + w * P->light_dir[0], qy + w * P->light_dir[1],
                                qz + w * P->light_dir[2]);
      T = select(T, T * exp(-sigma * (hi - lo)), live);
      samples += COUNT_OF(live);
    }
    store_row(lv + idx, count, T);
  }
  store_ints(counts + j * P->light_res_u + i0, count, samples);
}

#if SCATTERING
/* Depth node k of the light volume from node k - 1: each texel's light ray crosses the
 * part of [w_{k-1}, w_k] inside the box, with sigma at its midpoint (as light_sweep),
 * and react() (scattering.h) carries T and S over it exactly. The extinction goes to
 * `sigma_plane` for the spread steps that follow. */
__kernel void light_plane(FrameParams params, float w0, float dw, int k, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, __global float* lv, __global float* ls_r,
                          __global float* ls_g, __global float* ls_b, __global float* sigma_plane,
                          __global int* counts) {
  const FrameParams* P = &params;
  const int i0 = get_global_id(0) * VW, j = get_global_id(1);
  if (i0 >= P->light_res_u || j >= P->light_res_v) return;
  const int count = min(VW, P->light_res_u - i0);
  FV qx, qy, qz, wa, wb;
  texel_rays(P, i0, j, &qx, &qy, &qz, &wa, &wb);
  const int at = j * P->light_res_u + i0, plane = P->light_res_u * P->light_res_v;
  const int prev = (k - 1) * plane + at, cur = k * plane + at;
  const FV T = load_floats(lv + prev, count);
  const FV s_r = load_floats(ls_r + prev, count), s_g = load_floats(ls_g + prev, count);
  const FV s_b = load_floats(ls_b + prev, count);
  const FV lo = fmax((FV)(w0 + (float)(k - 1) * dw), wa);
  const FV hi = fmin((FV)(w0 + (float)k * dw), wb);
  const IV live = (hi > lo) & (T + s_r + s_g + s_b >= P->light_termination);
  FV depth = (FV)(0.0f);
  if (ANY(live)) {
    const FV w = select((FV)(0.0f), 0.5f * (lo + hi), live);
    const FV sigma = lv_sigma(P, vol, tf_sigma, qx + w * P->light_dir[0], qy + w * P->light_dir[1],
                              qz + w * P->light_dir[2]);
    depth = select((FV)(0.0f), sigma * (hi - lo), live);
    add_ints(counts + at, count, COUNT_OF(live));
  }
  const FV kept = exp(-depth);
  store_floats(lv + cur, count, T * kept);
  store_floats(ls_r + cur, count, react(P, T, s_r, depth, kept, 0));
  store_floats(ls_g + cur, count, react(P, T, s_g, depth, kept, 1));
  store_floats(ls_b + cur, count, react(P, T, s_b, depth, kept, 2));
  store_floats(sigma_plane + at, count, depth / dw);
}

/* One spread step (scattering.h spread_step) on depth node `offset / plane` of the
 * scattered volumes, from in_* to out_* (the node's planes and a scratch set, in turn). */
__kernel void spread_plane(FrameParams params, int in_offset, int out_offset,
                           __global const float* sigma_plane, __global float* in_r, __global float* in_g,
                           __global float* in_b, __global float* out_r, __global float* out_g,
                           __global float* out_b) {
  const FrameParams* P = &params;
  const int i0 = get_global_id(0) * VW, j = get_global_id(1);
  const int w = P->light_res_u, h = P->light_res_v;
  if (i0 >= w || j >= h) return;
  spread_step(P, w, h, i0, j, 0, 0, w, h, sigma_plane, in_r + in_offset, in_g + in_offset, in_b + in_offset,
              out_r + out_offset, out_g + out_offset, out_b + out_offset);
}
#endif

/* Trilinear transmittance from the light volume at world points (x, y, z), indices
 * clamped to the grid (points of the box lie inside it along w, and within half a texel
 * of its texel centres across; a clamped coordinate's weight falls on the edge node). */
static inline FV lv_lookup(const FrameParams* P, float w0, float dw, int nw,
                           __global const float* lv, FV x, FV y, FV z) {
  const FV lu = x * P->light_u[0] + y * P->light_u[1] + z * P->light_u[2];
  const FV lvv = x * P->light_v[0] + y * P->light_v[1] + z * P->light_v[2];
  const FV lw = x * P->light_dir[0] + y * P->light_dir[1] + z * P->light_dir[2];
  const FV fu = (lu - P->light_u0) / P->light_du - 0.5f;
  const FV fv = (lvv - P->light_v0) / P->light_dv - 0.5f;
  const FV fw = (lw - w0) / dw;
  const int ru = P->light_res_u, rv = P->light_res_v;
  AXIS(fu, 0, ru, i0, i1, au)
  AXIS(fv, 0, rv, j0, j1, av)
  AXIS(fw, 0, nw, k0, k1, aw)
  const int plane = ru * rv;
  const IV r00 = k0 * plane + j0 * ru, r10 = k0 * plane + j1 * ru;
  const IV r01 = k1 * plane + j0 * ru, r11 = k1 * plane + j1 * ru;
  return TRILINEAR(gather_float, lv, r00, r10, r01, r11, i0, i1, au, av, aw);
}

__kernel void cast_rays(FrameParams params, float step, float w0, float dw, int nw,
                        __global const VOXEL_T* vol, __global const float* tf_sigma,
                        __global const float* tf_r, __global const float* tf_g,
                        __global const float* tf_b, __global const float* lv,
#if SCATTERING
                        __global const float* ls_r, __global const float* ls_g, __global const float* ls_b,
#endif
                        __global float* image, __global int* counts) {
  const FrameParams* P = &params;
  const int x0 = get_global_id(0) * VW, y = get_global_id(1);
  if (x0 >= P->image_w || y >= P->image_h) return;
  const int count = min(VW, P->image_w - x0);
  /* The eye rays of SPEC §3 (unit directions: t is world distance). */
  const FV px = 2.0f * (CONVERT_FV((IV)(x0)) + IOTA + 0.5f) / (float)P->image_w - 1.0f;
  const float py = 1.0f - 2.0f * ((float)y + 0.5f) / (float)P->image_h;
  FV ox, oy, oz, dx, dy, dz;
  eye_rays(P, px, py, &ox, &oy, &oz, &dx, &dy, &dz);

  FV t0, t1;
  clip_to_box(P, ox, oy, oz, dx, dy, dz, &t0, &t1);
  t0 = fmax(t0, 0.0f); /* only t >= 0 counts (SPEC §3) */
  const IV hit = (t1 > t0) & (IOTA < (float)count);
  /* Lanes that miss march from the ray's origin with h = 0: finite, and never live. */
  const FV length = select((FV)(0.0f), t1 - t0, hit);
  const FV start = select((FV)(0.0f), t0, hit);
  const IV n = select((IV)(0), max((IV)(1), CONVERT_IV(ceil(length / step))), hit);
  const FV h = length / CONVERT_FV(max(n, (IV)(1)));

  FV cr = (FV)(0.0f), cg = (FV)(0.0f), cb = (FV)(0.0f), T = (FV)(1.0f);
  /* The opacity so far, 1 - T, kept on its own: summing what each sample adds (T alpha)
   * keeps its relative precision, where T *= 1 - alpha rounds 1 - alpha to within
   * 6e-8 of 1 at every sample, which for alpha ~ 1e-5 over thousands of steps grew the
   * error as steps got finer (tests/stability_cases_test.cpp, as in the slice kernels). */
  FV a = (FV)(0.0f);
  IV samples = (IV)(0);
  IV live = n > 0;
  const int n_max = max_lane(n);
  for (int s = 0; s < n_max && ANY(live); ++s) {
    live &= (IV)(s) < n;
    const FV t = start + ((float)s + 0.5f) * h;
    const FV x3 = ox + t * dx, y3 = oy + t * dy, z3 = oz + t * dz;
    TF_POSITION(P, sample_volume(P, vol, x3, y3, z3), ti, tw)
    const FV sigma = tf_lookup(tf_sigma, ti, tw);
    samples += COUNT_OF(live);
    /* Where no live lane has any extinction, the opacity is 0: lighting and compositing
     * would add 0 and keep T, so they are skipped (with VW = 1, a skip of every empty
     * sample, which made the one-lane ray cast 2x faster on PoCL than computing them). */
    if (!ANY(live & (sigma > 0.0f))) continue;
    /* -expm1, not 1 - exp: for sigma h near 1e-5 float exp lands within ulps of 1 (as
     * in the slice kernels). */
    const FV alpha = select((FV)(0.0f), -expm1(-sigma * h), live);
    const FV through = lv_lookup(P, w0, dw, nw, lv, x3, y3, z3);
#if SCATTERING
    const FV w_red = T * alpha * (P->ambient + (1.0f - P->ambient) * (through + lv_lookup(P, w0, dw, nw, ls_r, x3, y3, z3)));
    const FV w_green = T * alpha * (P->ambient + (1.0f - P->ambient) * (through + lv_lookup(P, w0, dw, nw, ls_g, x3, y3, z3)));
    const FV w_blue = T * alpha * (P->ambient + (1.0f - P->ambient) * (through + lv_lookup(P, w0, dw, nw, ls_b, x3, y3, z3)));
#else
    const FV lit = P->ambient + (1.0f - P->ambient) * through;
    const FV w = T * alpha * lit;
#define w_red w
#define w_green w
#define w_blue w
#endif
    cr += w_red * tf_lookup(tf_r, ti, tw) * P->light_color[0];
    cg += w_green * tf_lookup(tf_g, ti, tw) * P->light_color[1];
    cb += w_blue * tf_lookup(tf_b, ti, tw) * P->light_color[2];
    a += T * alpha;
    T = 1.0f - a;
    live &= NOT(a > P->eye_termination);
  }
  const int pixel = y * P->image_w + x0;
#define STORE_PIXEL(c, n)                                                                  \
  if (n < count) {                                                                         \
    vstore4((float4)(LANE(cr, c), LANE(cg, c), LANE(cb, c), LANE(a, c)), pixel + n, image);      \
    counts[pixel + n] = LANE(samples, c);                                                  \
  }
  LANES(STORE_PIXEL)
}
