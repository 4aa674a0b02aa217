/* sampling_vec.h — the vector (VW lanes per work-item) counterparts of sampling.h's
 * eye rays, trilinear volume sample (SPEC §1) and TF lookup (SPEC §2), shared by the explicit-vector
 * kernels slice_vec.cl and lightvolume_vec.cl. PoCL does not vectorize scalar kernels
 * across work-items on CPUs (../shared/POCL.md), so these kernels write the lanes out:
 * VW = 4, 8 or 16 pixels of one row, 16 lanes mapping onto AVX-512, 8 onto AVX2.
 * Lane by lane the maths is sampling.h's; every lane's address is clamped into its buffer,
 * so lanes that take no sample may compute on any finite coordinates.
 *
 * Expects: VOXEL_T (uchar, ushort or float), VW (4, 8 or 16; default 16).
 */
#ifndef DTVR_SAMPLING_VEC_H
#define DTVR_SAMPLING_VEC_H
#include "dtvr_shared.h"

#ifndef VW
#define VW 16
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define FV CAT(float, VW)
#define IV CAT(int, VW)
#define CONVERT_FV CAT(convert_float, VW)

/* LANES(F) applies F(component suffix, lane index) to every lane. */
#if VW == 4
#define LANES(F) F(0, 0) F(1, 1) F(2, 2) F(3, 3)
#define IOTA ((FV)(0, 1, 2, 3))
#elif VW == 8
#define LANES(F) F(0, 0) F(1, 1) F(2, 2) F(3, 3) F(4, 4) F(5, 5) F(6, 6) F(7, 7)
#define IOTA ((FV)(0, 1, 2, 3, 4, 5, 6, 7))
#elif VW == 16
#define LANES(F)                                                                           \
  F(0, 0) F(1, 1) F(2, 2) F(3, 3) F(4, 4) F(5, 5) F(6, 6) F(7, 7) F(8, 8) F(9, 9) F(a, 10) \
  F(b, 11) F(c, 12) F(d, 13) F(e, 14) F(f, 15)
#define IOTA ((FV)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#else
#error "VW must be 4, 8 or 16"
#endif

/* Per-lane gather: out.sN = (float)ptr[idx.sN]. */
#define GATHER_LANE(c, n) out.s##c = (float)ptr[idx.s##c];
static inline FV gather_f(__global const float* ptr, IV idx) {
  FV out;
  LANES(GATHER_LANE)
  return out;
}
static inline FV gather_v(__global const VOXEL_T* ptr, IV idx) {
  FV out;
  LANES(GATHER_LANE)
  return out;
}

/* The eye rays of SPEC §3 through the pixel centres at normalized device coordinates
 * (px per lane, py): sampling.h eye_ray, lane by lane. */
static inline void eye_rays_v(__constant const FrameParams* P, FV px, float py, FV* o_x, FV* o_y,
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

/* One axis of a trilinear or bilinear lookup, clamped into the buffer [origin, origin + n). */
#define AXIS_V(coord, origin, n, i0, i1, frac)                                  \
  const FV coord##_c = clamp(coord, (float)(origin), (float)((origin) + (n)-1)); \
  const FV coord##_f = floor(coord##_c);                                        \
  const FV frac = coord##_c - coord##_f;                                        \
  const IV i0 = CAT(convert_int, VW)(coord##_f) - (origin);                     \
  const IV i1 = min(i0 + 1, (IV)((n)-1));

static inline FV sample_volume_v(__constant const FrameParams* P, __global const VOXEL_T* vol, FV x,
                                 FV y, FV z) {
  const FV u = x * P->to_voxel_scale[0] + P->to_voxel_offset[0];
  const FV v = y * P->to_voxel_scale[1] + P->to_voxel_offset[1];
  const FV w = z * P->to_voxel_scale[2] + P->to_voxel_offset[2];
  AXIS_V(u, P->buf_origin[0], P->buf_dims[0], u0, u1, au)
  AXIS_V(v, P->buf_origin[1], P->buf_dims[1], v0, v1, av)
  AXIS_V(w, P->buf_origin[2], P->buf_dims[2], w0, w1, aw)
  const int sx = P->buf_dims[0], sxy = P->buf_dims[0] * P->buf_dims[1];
  const IV r00 = v0 * sx + w0 * sxy, r10 = v1 * sx + w0 * sxy;
  const IV r01 = v0 * sx + w1 * sxy, r11 = v1 * sx + w1 * sxy;
  const FV c00 = mix(gather_v(vol, r00 + u0), gather_v(vol, r00 + u1), au);
  const FV c10 = mix(gather_v(vol, r10 + u0), gather_v(vol, r10 + u1), au);
  const FV c01 = mix(gather_v(vol, r01 + u0), gather_v(vol, r01 + u1), au);
  const FV c11 = mix(gather_v(vol, r11 + u0), gather_v(vol, r11 + u1), au);
  return mix(mix(c00, c10, av), mix(c01, c11, av), aw);
}

/* TF table position of raw values (SPEC §1): lower entry and weight. */
#define TF_POSITION_V(P, value, ti, tw)                                                   \
  const FV tx_ = clamp(((value) - (P)->value_lo) * (P)->value_scale, 0.0f, 1.0f) *         \
                 (float)((P)->tf_size - 1);                                              \
  const IV ti = min(CAT(convert_int, VW)(tx_), (IV)((P)->tf_size - 2));                  \
  const FV tw = tx_ - CONVERT_FV(ti);

static inline FV tf_lookup_v(__global const float* table, IV i, FV w) {
  return mix(gather_f(table, i), gather_f(table, i + 1), w);
}

#endif
