/* scattering.h — translucency on the slicer's light buffer (kernels built with
 * SCATTERING=1; the model of SPEC §2b, host/core/scene.h). Besides the direct
 * transmittance T, the light buffer carries the forward-scattered light S_c of each
 * channel, which along the light obeys
 *
 *   dT/dq = -sigma T,   dS_c/dq = albedo sigma T - k_c sigma S_c + (s^2 sigma / 2) Lap S_c.
 *
 * Each slice's slab is crossed in two steps (operator splitting):
 *  - react(): source and absorption over the slab's optical depth y, exact for sigma held
 *    at the slice's sample: T' = T e^{-y}, S_c' = S_c e^{-k_c y} + albedo T f(y, k_c) with
 *    f(y, k) = (e^{-k y} - e^{-y}) / (1 - k) (light_slice, and half a slab in eye_slice
 *    for the midpoint rule);
 *  - spread_step / spread_block: the sideways term by explicit five-point steps on the light grid, as
 *    many a slice as keep every weight sum 2 (mu_u + mu_v) sigma <= 1 (the host counts
 *    them from the TF's largest sigma): each new value is then a convex combination of
 *    old ones, a discrete maximum principle, so the steps are stable and cannot
 *    overshoot; being consistent with the Laplacian they converge as the slice spacing
 *    and the texel size go to 0. Alternating react and spread slice after slice is Strang
 *    splitting but for its first and last half steps, so the splitting error stays
 *    second order.
 */
#ifndef DTVR_SCATTERING_H
#define DTVR_SCATTERING_H

#ifndef SCATTERING
#define SCATTERING 0
#endif

#include "buffer_storage.h"
#include "dtvr_shared.h"
#include "lanes.h"

/* phi(z) = (1 - e^{-z}) / z for z >= 0 (1 at z = 0), given e^{-z}: below z = 1/2 its
 * Taylor series to z^8 (the next term is under 1e-9 of phi there), above it the quotient,
 * whose numerator cannot cancel there (1 - e^{-z} >= 0.39). */
static inline FV phi_of(FV z, FV e_z) {
  FV series = 1.0f / 362880.0f;
  series = series * -z + 1.0f / 40320.0f;
  series = series * -z + 1.0f / 5040.0f;
  series = series * -z + 1.0f / 720.0f;
  series = series * -z + 1.0f / 120.0f;
  series = series * -z + 1.0f / 24.0f;
  series = series * -z + 1.0f / 6.0f;
  series = series * -z + 0.5f;
  series = series * -z + 1.0f;
  return select((1.0f - e_z) / z, series, z < 0.5f);
}

/* Channel c's scattered light after optical depth y, from T and S on entry, given
 * e_y = e^{-y} (what the direct light keeps, which the caller needs as well):
 * S e^{-k y} + albedo T f(y, k) with f(y, k) = (e^{-k y} - e^{-y}) / (1 - k), written
 * e^{-k y} y phi((1 - k) y), which keeps it exact as k goes to 1 (f = y e^{-y}). The one
 * more exponential per channel is e^{-k y}; e^{-(1 - k) y} is e_y / e^{-k y} (0 where
 * e^{-k y} has underflowed: f is then 0 whatever phi is). */
static inline FV react(const FrameParams* P, FV t, FV s, FV y, FV e_y, int c) {
  const float k = P->scatter_k[c];
  const FV decay = exp(-k * y);
  const FV z = (1.0f - k) * y;
  const FV e_z = select((FV)(0.0f), e_y / decay, decay > 0.0f);
  return s * decay + P->albedo * t * (decay * y * phi_of(z, e_z));
}

/* Rows of float planes that may end after `count` lanes (the extinction plane). */
#define STORE_FLOAT_LANE(c, n) if (n < count) p[n] = LANE(v, c);
static inline void store_floats(__global float* p, int count, FV v) {
  if (count >= VW) {
    VSTORE(v, 0, p);
    return;
  }
  LANES(STORE_FLOAT_LANE)
}
#define LOAD_FLOAT_LANE(c, n) if (n < count) LANE(out, c) = p[n];
static inline FV load_floats(__global const float* p, int count) {
  if (count >= VW) return VLOAD(0, p);
  FV out = (FV)(0.0f);
  LANES(LOAD_FLOAT_LANE)
  return out;
}

/* The five-point update of one texel from its value s, the sum of its neighbours along u
 * (`sides`) and those along v: the one expression every spread step evaluates (spread_step
 * below, and the fused steps of slice.cl spread_block), so that both give the same bits. */
static inline FV spread_value(const FrameParams* P, FV s, FV sides, FV above, FV below, FV sigma) {
  const FV lap_u = sides - 2.0f * s;
  const FV lap_v = above + below - 2.0f * s;
  return s + sigma * (P->spread_u * lap_u + P->spread_v * lap_v);
}

/* One explicit five-point step of the sideways spread on a w x h plane of scattered
 * light, for the VW texels from (i0, j): out = in + sigma (spread_u Lap_u + spread_v Lap_v)
 * in [x0, x1) x [y0, y1), where `sigma` holds the extinction; a copy elsewhere and where
 * sigma is 0 (nothing spreads there). A neighbour past the plane's edge holds 0: the
 * plane covers the volume box's shadow, and beyond it the light never entered the box
 * (SPEC §2b: S is 0 there), so the scattered light leaks out across the box's sides, as
 * the model's Laplacian has it. Rows clear of both edges read their neighbours as
 * shifted rows; the others gather each lane's neighbour and zero those past the edge. */
#define SPREAD_CHANNEL(in, out)                                                            \
  {                                                                                        \
    const FV s = load_row(in + idx, count);                                                \
    const FV sides = interior ? load_row(in + idx - 1, VW) + load_row(in + idx + 1, VW)    \
                              : select((FV)(0.0f), gather_buf(in, row + left), has_left) +   \
                                    select((FV)(0.0f), gather_buf(in, row + right), has_right); \
    const FV above = j > 0 ? load_row(in + up, count) : (FV)(0.0f);                        \
    const FV below = j + 1 < h ? load_row(in + down, count) : (FV)(0.0f);                  \
    store_row(out + idx, count, spread_value(P, s, sides, above, below, sigma));           \
  }
static inline void spread_step(const FrameParams* P, int w, int h, int i0, int j, int x0, int y0, int x1,
                               int y1, __global const float* sigma_plane, __global const BUF_T* in_r,
                               __global const BUF_T* in_g, __global const BUF_T* in_b, __global BUF_T* out_r,
                               __global BUF_T* out_g, __global BUF_T* out_b) {
  const int count = min(VW, w - i0);
  const int row = j * w, idx = row + i0;
  const IV col = CONVERT_IV(IOTA) + i0;
  const IV swept = (col >= x0) & (col < x1) & MASK_OF(j >= y0 && j < y1);
  const FV sigma = select((FV)(0.0f), load_floats(sigma_plane + idx, count), swept);
  const IV left = max(col - 1, 0), right = min(col + 1, w - 1);
  const IV has_left = col > 0, has_right = col + 1 < w;
  const bool interior = i0 > 0 && i0 + VW < w;
  const int up = idx - w, down = idx + w;  /* read only where j > 0 and j + 1 < h */
  SPREAD_CHANNEL(in_r, out_r)
  SPREAD_CHANNEL(in_g, out_g)
  SPREAD_CHANNEL(in_b, out_b)
}

#endif
