/* slice.cl — the two per-slice kernels of half-angle slicing (Kniss et al. 2002; the
 * paper's §3 and Listings 2 and 4), run once per slice, in slice order, on one brick:
 *
 *   eye_slice:   composites the slice into the eye buffer (the framelet), each sample lit
 *                by the light buffer's transmittance read bilinearly at its light-space
 *                position (the buffer holds the attenuation of all earlier slices);
 *   light_slice: attenuates the light buffer by the slice, in place (each texel reads and
 *                writes only itself, and runs after eye_slice of the same slice).
 *
 * Buffers (structure of arrays, see ../shared/POCL.md): the eye buffer is four float
 * planes R, G, B, A of frame_w x frame_h (premultiplied); the light buffer is one float
 * plane of lrect_w x lrect_h transmittance values; the TF is four float tables sigma, r,
 * g, b. Slices are processed in increasing dot(slice_normal, p): an eye ray whose
 * direction has a positive component along the normal meets its samples front to back
 * and composites "under", one with a negative component meets them back to front and
 * composites "over". Both orders are exact for premultiplied colour, so every ray of a
 * perspective view is consistent even where rays cross the planes in opposite directions.
 *
 * Defines: VOXEL_T (uchar, ushort, float); COUNT_SAMPLES (0/1) adds one to a per-pixel
 * (per-texel) counter for every sample taken, for --stats; BUFFER_HALF (0/1) stores the
 * eye and light buffers as half (buffer_storage.h); PREINTEGRATED (0/1) classifies each
 * sample's ray segment from the previous plane by pre-integration (sampling.h), with one
 * more plane per buffer for the previous sample's TF coordinate and the running-integral
 * tables as extra arguments after `counts`.
 */
#include "sampling.h"

#ifndef COUNT_SAMPLES
#define COUNT_SAMPLES 0
#endif

__kernel void eye_slice(FrameParams P, float position, __global const VOXEL_T* vol,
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
  const int lx = get_global_id(0), ly = get_global_id(1);
  if (lx >= P.frame_w || ly >= P.frame_h) return;
  float ox, oy, oz, dx, dy, dz; /* the eye ray of SPEC §3 */
  eye_ray(&P, lx + P.frame_x0, ly + P.frame_y0, &ox, &oy, &oz, &dx, &dy, &dz);

  /* Where the ray meets this slice's plane. */
  const float dn = dx * P.slice_normal[0] + dy * P.slice_normal[1] + dz * P.slice_normal[2];
  const float on = ox * P.slice_normal[0] + oy * P.slice_normal[1] + oz * P.slice_normal[2];
  if (fabs(dn) < 1e-7f) return;
  const float t = (position - on) / dn;
  if (t < 0.0f) return; /* behind the eye (SPEC §3) */
  const float x = ox + t * dx, y = oy + t * dy, z = oz + t * dz;
  if (!brick_owns(&P, x, y, z)) return;

  const int idx = ly * P.frame_w + lx;
  const int front_to_back = dn > 0.0f;
  const float acc_a = BUF_LOAD(eye_a, idx);
  if (front_to_back && acc_a > P.eye_termination) return;

#if PREINTEGRATED
  /* The segment from the previous plane's sample on this ray to this one. */
  const float xb = tf_coordinate(&P, sample_volume(&P, vol, x, y, z));
  float xf = BUF_LOAD(eye_prev, idx);
  BUF_STORE(eye_prev, idx, xb);
  const float t_prev = t - P.slice_spacing / dn; /* on the previous plane */
  if (xf < 0.0f && t_prev >= 0.0f)
    xf = previous_sample(&P, vol, ox + t_prev * dx, oy + t_prev * dy, oz + t_prev * dz);
  const float sigma = segment_sigma(&P, tf_sigma, cum_sigma, xf, xb);
#else
  int ti;
  float tw;
  tf_position(&P, sample_volume(&P, vol, x, y, z), &ti, &tw);
  const float sigma = tf_lookup(tf_sigma, ti, tw);
#endif
  /* The sample stands for the ray length between neighbouring planes (SPEC §2's
   * opacity correction, written with the extinction coefficient). */
#if PREINTEGRATED
  /* Halves where the ray enters or leaves the volume between planes (sampling.h). */
  const float t_next = t + P.slice_spacing / dn;
  const float share = entry_share(xf) +
                      (in_volume(&P, ox + t_next * dx, oy + t_next * dy, oz + t_next * dz) ? 0.0f : 0.5f);
  const float alpha = -expm1(-sigma * share * P.slice_spacing / fabs(dn));
#else
  const float alpha = -expm1(-sigma * P.slice_spacing / fabs(dn));  /* not 1 - exp: see slice_vec.cl */
#endif
#if COUNT_SAMPLES
  counts[idx] += 1;
#endif
  if (alpha <= 0.0f) return;
  /* The light buffer holds the transmittance up to the near face of this slice's slab;
   * the sample sits at the slab's middle, so the light also crosses half of the slab's
   * own medium (the midpoint rule; without it the light lags half a slice). */
#if PREINTEGRATED
  /* A pre-integrated segment's middle lies half a segment back along the ray, on the
   * plane halfway to the previous one; the light buffer (swept by segments too) holds
   * the transmittance up to the previous plane, so the half step brings it to the
   * middle. A sample without a segment behind it is lit where it stands, and so is one
   * whose middle lies outside the region this brick's light buffer is right for (a first
   * sample whose previous one came from the ghost voxels). */
  const float tm = 0.5f * (t + t_prev);
  float mx = ox + tm * dx, my = oy + tm * dy, mz = oz + tm * dz;
  if (xf < 0.0f || !in_closed_box(P.light_lo, P.light_hi, mx, my, mz)) mx = x, my = y, mz = z;
  const float through = light_lookup(&P, light, mx, my, mz) * exp(-sigma * P.light_half_step);
  const float lit = P.ambient + (1.0f - P.ambient) * through;
  const float cr = alpha * segment_colour(&P, tf_r, cum_sigma, cum_r, xf, xb) * P.light_color[0] * lit;
  const float cg = alpha * segment_colour(&P, tf_g, cum_sigma, cum_g, xf, xb) * P.light_color[1] * lit;
  const float cb = alpha * segment_colour(&P, tf_b, cum_sigma, cum_b, xf, xb) * P.light_color[2] * lit;
#else
  const float through = light_lookup(&P, light, x, y, z) * exp(-sigma * P.light_half_step);
  const float lit = P.ambient + (1.0f - P.ambient) * through;
  const float cr = alpha * tf_lookup(tf_r, ti, tw) * P.light_color[0] * lit;
  const float cg = alpha * tf_lookup(tf_g, ti, tw) * P.light_color[1] * lit;
  const float cb = alpha * tf_lookup(tf_b, ti, tw) * P.light_color[2] * lit;
#endif
  const float acc_r = BUF_LOAD(eye_r, idx), acc_g = BUF_LOAD(eye_g, idx), acc_b = BUF_LOAD(eye_b, idx);
  if (front_to_back) {
    const float rest = 1.0f - acc_a;
    BUF_STORE(eye_r, idx, acc_r + rest * cr);
    BUF_STORE(eye_g, idx, acc_g + rest * cg);
    BUF_STORE(eye_b, idx, acc_b + rest * cb);
    BUF_STORE(eye_a, idx, acc_a + rest * alpha);
  } else {
    const float keep = 1.0f - alpha;
    BUF_STORE(eye_r, idx, cr + keep * acc_r);
    BUF_STORE(eye_g, idx, cg + keep * acc_g);
    BUF_STORE(eye_b, idx, cb + keep * acc_b);
    BUF_STORE(eye_a, idx, alpha + keep * acc_a);
  }
}

__kernel void light_slice(FrameParams P, float position, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, __global BUF_T* light,
                          __global int* counts
#if PREINTEGRATED
                          , __global BUF_T* light_prev, __global const float* cum_sigma
#endif
                          ) {
  const int li = get_global_id(0), lj = get_global_id(1);
  if (li >= P.lrect_w || lj >= P.lrect_h) return;
  const int idx = lj * P.lrect_w + li;
  const float trans = BUF_LOAD(light, idx);
  if (trans < P.light_termination) return;

  /* The light ray through this texel's centre, and where it meets the slice's plane. */
  const float a = P.light_u0 + ((float)(li + P.lrect_x0) + 0.5f) * P.light_du;
  const float b = P.light_v0 + ((float)(lj + P.lrect_y0) + 0.5f) * P.light_dv;
  const float qx = a * P.light_u[0] + b * P.light_v[0];
  const float qy = a * P.light_u[1] + b * P.light_v[1];
  const float qz = a * P.light_u[2] + b * P.light_v[2];
  const float qn = qx * P.slice_normal[0] + qy * P.slice_normal[1] + qz * P.slice_normal[2];
  const float ln = P.light_dir[0] * P.slice_normal[0] + P.light_dir[1] * P.slice_normal[1] +
                   P.light_dir[2] * P.slice_normal[2];
  const float lambda = (position - qn) / ln;
  const float x = qx + lambda * P.light_dir[0];
  const float y = qy + lambda * P.light_dir[1];
  const float z = qz + lambda * P.light_dir[2];
  if (!light_sweeps(&P, x, y, z)) return;
  if (P.has_exclusion && !before_receiver(&P, qx, qy, qz, qn, ln, position)) return;

#if PREINTEGRATED
  const float xb = tf_coordinate(&P, sample_volume(&P, vol, x, y, z));
  float xf = BUF_LOAD(light_prev, idx);
  BUF_STORE(light_prev, idx, xb);
  if (xf < 0.0f) { /* on the previous plane, from the ghost voxels (sampling.h) */
    const float lp = (position - P.slice_spacing - qn) / ln;
    xf = previous_sample(&P, vol, qx + lp * P.light_dir[0], qy + lp * P.light_dir[1], qz + lp * P.light_dir[2]);
  }
  const float sigma = segment_sigma(&P, tf_sigma, cum_sigma, xf, xb);
#else
  int ti;
  float tw;
  tf_position(&P, sample_volume(&P, vol, x, y, z), &ti, &tw);
  const float sigma = tf_lookup(tf_sigma, ti, tw);
#endif
#if COUNT_SAMPLES
  counts[idx] += 1;
#endif
#if PREINTEGRATED
  BUF_STORE(light, idx, trans * exp(-sigma * entry_share(xf) * P.light_step));
#else
  BUF_STORE(light, idx, trans * exp(-sigma * P.light_step));
#endif
}
