/* dtvr_shared.h — plain-old-data structs shared by the host (C++) and the kernels
 * (OpenCL C 1.2). Only 32-bit int and float members and fixed arrays of them, so the
 * layout is the same on both sides; host/slice_params_test checks sizes and offsets.
 *
 * Coordinates (SPEC §1): world space, volume box centred on the origin. The continuous
 * voxel coordinate of a world point p is u = p * to_voxel_scale + to_voxel_offset, voxel
 * centres at integers, indices clamped to [0, vol_dims - 1]. A brick's buffer holds the
 * voxels [buf_origin, buf_origin + buf_dims) of the whole volume (its own voxels plus the
 * ghost layer trilinear sampling needs), x fastest.
 */
#ifndef DTVR_SHARED_H
#define DTVR_SHARED_H

#ifndef __OPENCL_VERSION__
#include <cstdint>
namespace dtvr {
typedef int32_t dtvr_int;
#else
typedef int dtvr_int;
#endif

/* The most receivers one pass-1 sweep makes maps for (FrameParams exclusions); a
 * brick with more sweeps once per group of them. */
#define DTVR_MAX_RECEIVERS 8

/* Translucency's fused spread steps (slice.cl spread_block): the most steps one launch
 * takes, and the tile one work-group writes: DTVR_SPREAD_STRIP groups of VW texels of a
 * row, DTVR_SPREAD_ROWS rows. The group also computes DTVR_SPREAD_BLOCK texels rounded up
 * to whole groups of VW on each side (its halo), so it runs
 * DTVR_SPREAD_STRIP + 2 ceil(DTVR_SPREAD_BLOCK / VW) work-items (DTVR_SPREAD_GROUP). */
#define DTVR_SPREAD_BLOCK 16
#define DTVR_SPREAD_STRIP 16
#define DTVR_SPREAD_ROWS 128
#define DTVR_SPREAD_HALO(vw) ((DTVR_SPREAD_BLOCK + (vw) - 1) / (vw))
#define DTVR_SPREAD_GROUP(vw) (DTVR_SPREAD_STRIP + 2 * DTVR_SPREAD_HALO(vw))

typedef struct {
  /* Camera (SPEC §3). Perspective: ray origin `eye`, direction normalize(fwd + px*tan_x*right
   * + py*tan_y*up). Orthographic: origin eye + px*tan_x*right + py*tan_y*up (tan_x, tan_y
   * are then the half width and half height of the view), direction fwd. */
  float eye[3];
  float fwd[3];
  float right[3];
  float up[3];
  float tan_x, tan_y;
  dtvr_int perspective;
  dtvr_int image_w, image_h;
  /* The framelet: the image rectangle this brick's eye buffer holds. */
  dtvr_int frame_x0, frame_y0, frame_w, frame_h;

  /* Half-angle slicing: planes dot(slice_normal, p) = position, `slice_spacing` apart. */
  float slice_normal[3];
  float slice_spacing;

  /* Light buffer: a grid over the light plane spanned by light_u, light_v (both orthogonal
   * to the propagation direction light_dir = -light.direction). Texel (i, j) of the global
   * grid is centred at light_u0 + (i + 0.5) * light_du along light_u (likewise v). This
   * brick's buffer holds the texels [lrect_x0, +lrect_w) x [lrect_y0, +lrect_h). */
  float light_dir[3];
  float light_u[3];
  float light_v[3];
  float light_u0, light_v0, light_du, light_dv;
  dtvr_int light_res_u, light_res_v;
  dtvr_int lrect_x0, lrect_y0, lrect_w, lrect_h;
  float light_color[3];
  float ambient;
  float light_step; /* distance along the light ray one slice stands for */
  float light_half_step; /* light_step / 2 with the midpoint light correction, else 0 */

  /* Brick: the world box whose samples belong to this brick. A face on the volume's max
   * side is inside (SPEC §1: faces count as inside); a face shared with a neighbour
   * belongs to the brick on its max side, so every sample has exactly one owner. */
  float brick_lo[3];
  float brick_hi[3];
  dtvr_int hi_inclusive[3];
  /* The region the light kernel sweeps: this brick's own samples (light_grown 0), or the
   * closed box light_lo..light_hi (pass 2: the brick grown by the light margin, so that
   * every texel an eye lookup touches holds the light at its own point on the plane).
   * With exclusions = K > 0 (pass 1's maps for K receivers, whose light boxes are
   * excl_lo[k]..excl_hi[k]), plane k of the light buffer is receiver k's map: a texel of
   * it is attenuated only by samples before its light ray enters box k: the receiver
   * sweeps the rest itself and never reads the texel later. One sweep serves all K
   * (pass 1 was launch-bound sweeping once per receiver, docs/distribution.md). */
  float light_lo[3];
  float light_hi[3];
  float excl_lo[DTVR_MAX_RECEIVERS][3];
  float excl_hi[DTVR_MAX_RECEIVERS][3];
  /* With exclusions > 1: receiver k's map covers the texels [x0, x1) x [y0, y1) of the
   * light buffer (excl_rect[k] = x0, y0, x1, y1); the sweep tests its box only there. */
  dtvr_int excl_rect[DTVR_MAX_RECEIVERS][4];
  dtvr_int light_grown, exclusions;
  float to_voxel_scale[3];
  float to_voxel_offset[3];
  dtvr_int vol_dims[3];
  dtvr_int buf_origin[3];
  dtvr_int buf_dims[3];

  /* Classification: x = clamp((value - value_lo) * value_scale, 0, 1) (SPEC §1), then the
   * TF tables of tf_size entries at x = i / (tf_size - 1), linearly interpolated. */
  float value_lo, value_scale;
  dtvr_int tf_size;

  /* Early termination (host/slicing/frame_setup.h: 0.999 and 0.001): eye pixels stop
   * above eye_termination opacity, light texels below light_termination transmittance.
   * Off: 2 and -1. */
  float eye_termination, light_termination;

  /* Translucency (SPEC §2b; kernels built with SCATTERING=1, scattering.h): the albedo,
   * each channel's indirect attenuation k_c, and the sideways weight of one spread step
   * per unit sigma along light_u and light_v (spread^2 light_step / (2 steps du^2)). */
  float albedo;
  float scatter_k[3];
  float spread_u, spread_v;
  dtvr_int pad_[1];
} FrameParams;

#ifndef __OPENCL_VERSION__
}  // namespace dtvr
#endif
#endif
