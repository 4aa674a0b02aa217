/* spread_block.h — several explicit spread steps (scattering.h spread_value) in one
 * launch: temporal blocking. The per-step form (spread_step, one launch per step over the
 * whole light plane) reads and writes the three scattered planes once a step; here a
 * work-group takes a tile of the plane and carries it through up to DTVR_SPREAD_BLOCK
 * steps in local memory, so the planes are read and written once per launch.
 *
 * The steps are the same explicit steps, bit for bit: every texel's new value is
 * spread_value of the same five old values (a neighbour past the plane's edge is 0, the
 * extinction is 0 outside the swept texels), only kept in local memory between steps.
 *
 * How a group works: it owns DTVR_SPREAD_STRIP groups of VW texels of DTVR_SPREAD_ROWS
 * rows, and computes a halo of ceil(DTVR_SPREAD_BLOCK / VW) such groups on each side,
 * because after m steps a texel depends on texels m away. Rows go through a pipeline:
 * at iteration t, level 0 loads row `first + t` of the input into a ring of three rows,
 * and level m (step m) computes row `first + t - m` from level m - 1's three rows around
 * it, which the iterations t - 2 .. t produced; the last level writes the output row. So
 * each level holds three rows (the halo along the rows costs `steps` rows at each end,
 * not a tile of them), and a barrier separates the levels. A level's values at the
 * halo's outer texels read the ring's zero padding instead of their true neighbours;
 * the error moves inwards one texel per step and never reaches the group's own texels.
 *
 * What the launch writes: the texels of [wx0, wx1) x [wy0, wy1), the swept texels grown
 * by one (the host's choice): only the swept ones change, and a step reads nothing
 * farther from them than one texel, which is what the next launch (or the next slice)
 * must find in this launch's output planes.
 */
#ifndef DTVR_SPREAD_BLOCK_H
#define DTVR_SPREAD_BLOCK_H

#include "buffer_storage.h"
#include "dtvr_shared.h"
#include "lanes.h"
#include "scattering.h"

#define SPREAD_HALO DTVR_SPREAD_HALO(VW)
#define SPREAD_ROW (DTVR_SPREAD_GROUP(VW) * VW + 2) /* a ring row, one zero on each side */
#define SPREAD_RING_FLOATS (DTVR_SPREAD_BLOCK * 9 * SPREAD_ROW)
/* Channel ch's row in ring slot `slot` of level `level` (0 .. steps - 1). */
#define SPREAD_RING(ring, level, slot, ch) ((ring) + (((level) * 3 + (slot)) * 3 + (ch)) * SPREAD_ROW + 1)

#if VW == 1
#define VLOAD_LOCAL(p) (*(p))
#define VSTORE_LOCAL(v, p) (*(p) = (v))
#else
/* VW floats at any float's address in one load: PoCL builds vloadN from pairs of scalar
 * loads; a vector type aligned to its element gives one unaligned vector load. */
typedef FV spread_fv_unaligned __attribute__((aligned(4)));
#define VLOAD_LOCAL(p) (*(__local const spread_fv_unaligned*)(p))
#define VSTORE_LOCAL(v, p) (*(__local spread_fv_unaligned*)(p) = (v))
#endif

/* Where a work-item's VW texels are: columns gc .. gc + VW - 1 of the plane, lanes past
 * its edges (count 0 left of it, fewer than VW at its right end) read as 0. */
typedef struct {
  int c, gc, count;   /* first texel in the ring rows, in the plane, lanes inside it */
  IV swept_cols;      /* lanes inside [x0, x1) */
} SpreadLanes;

/* Row q of the plane at the work-item's lanes (0 outside the plane). */
static inline FV spread_input(const SpreadLanes* L, __global const BUF_T* plane, int w, int h, int q) {
  if (q < 0 || q >= h || L->count <= 0) return (FV)(0.0f);
  return load_row(plane + q * w + L->gc, L->count);
}

/* Row q's extinction at the lanes that spread: 0 outside the swept texels. */
static inline FV spread_sigma(const SpreadLanes* L, __global const float* sigma_plane, int w, int y0, int y1,
                              int q) {
  if (q < y0 || q >= y1 || L->count <= 0) return (FV)(0.0f);
  return select((FV)(0.0f), load_floats(sigma_plane + q * w + L->gc, L->count), L->swept_cols);
}

/* Whether any lane of a row of extinctions (>= 0) is above 0: whether any lane's bits are
 * set, OR-ed down in halves (PoCL's any() of a comparison goes lane by lane). */
static inline bool any_extinction(FV sigma) {
#if VW == 1
  return sigma > 0.0f;
#else
  const IV b = CAT(as_int, VW)(sigma);
#if VW == 16
  const int8 b8 = b.lo | b.hi;
#else
  const IV b8 = b;
#endif
#if VW >= 8
  const int4 b4 = b8.lo | b8.hi;
#else
  const int4 b4 = b8;
#endif
  const int2 b2 = b4.lo | b4.hi;
  return (b2.x | b2.y) != 0;
#endif
}

/* Level m's value at row (t - m), channel ring rows of level m - 1 `prev`, slots as in
 * the header: the row above came at iteration t - 2, the row itself at t - 1, the row
 * below at t. */
static inline FV spread_level(const FrameParams* P, __local const float* prev_above,
                              __local const float* prev_mid, __local const float* prev_below, int c, FV sigma, bool spreads) {
  const FV s = VLOAD_LOCAL(prev_mid + c);
  if (!spreads) return s; /* nothing spreads at these lanes: s + 0 * (...) is s */
  const FV sides = VLOAD_LOCAL(prev_mid + c - 1) + VLOAD_LOCAL(prev_mid + c + 1);
  return spread_value(P, s, sides, VLOAD_LOCAL(prev_above + c), VLOAD_LOCAL(prev_below + c), sigma);
}

#endif
