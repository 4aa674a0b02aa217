/* slice.cl — the two per-slice kernels of half-angle slicing (Kniss et al. 2002; the
 * paper's §3 and Listings 2 and 4), run once per slice, in slice order, on one brick:
 *
 *   eye_slice:   composites the slice into the eye buffer (the framelet), each sample lit
 *                by the light buffer's transmittance read bilinearly at its light-space
 *                position (the buffer holds the attenuation of all earlier slices);
 *   light_slice: attenuates the light buffer by the slice, in place (each texel reads and
 *                writes only itself, and runs after eye_slice of the same slice).
 *
 * A work-item takes VW consecutive pixels (texels) of one row (lanes.h: VW = 1 on GPUs,
 * 16 or 8 on CPU devices, whose OpenCL vectorizes only explicit lanes); the launch's x
 * range counts groups of VW pixels (texels) from the buffer's start. Lanes that take no
 * sample (outside the brick, behind the eye, terminated, past the row's end) compute
 * with opacity 0 (eye) or extinction 0 (light), which leaves their accumulators
 * bit-identical, and every lane's addresses are clamped into its buffers.
 *
 * Buffers (structure of arrays: interleaved neighbouring loads get packed into pairs
 * early, which blocks PoCL's vectorizer, ../shared/POCL.md): the eye buffer is four
 * planes R, G, B, A of frame_w x frame_h (premultiplied); the light buffer is one plane
 * of lrect_w x lrect_h transmittance values (pass 1 for several receivers: one such
 * plane per receiver, one after another); the TF is four float tables sigma, r, g, b.
 * The FrameParams come by value (lanes.h says why). Slices are processed in increasing
 * dot(slice_normal, p): an eye ray whose direction has a positive component along the
 * normal meets its samples front to back and composites "under", one with a negative
 * component meets them back to front and composites "over". Both orders are exact for
 * premultiplied colour, so every ray of a perspective view is consistent even where rays
 * cross the planes in opposite directions.
 *
 * Defines: VOXEL_T (uchar, ushort, float); VW (1, 4, 8, 16); COUNT_SAMPLES (0/1) adds
 * one to a per-pixel (per-texel) counter for every sample taken, for --stats;
 * BUFFER_HALF (0/1) stores the eye and light buffers as half (buffer_storage.h);
 * PREINTEGRATED (0/1) classifies each sample's ray segment from the previous plane by
 * pre-integration (sampling.h), with one more plane per buffer for the previous sample's
 * TF coordinate and the running-integral tables as extra arguments after `counts`;
 * SCATTERING (0/1) adds translucency (scattering.h): three planes of scattered light
 * beside the light buffer's transmittance, the light kernel's extinction plane, and
 * spread_block, which spreads the scattered light sideways after each light slice;
 * SUB_SAMPLES (1 to 16, with PREINTEGRATED and without SCATTERING) integrates opaque
 * segments by that many point samples (sub_sampled_segment; 1: off).
 */
#include "buffer_storage.h"
#include "dtvr_shared.h"
#include "lanes.h"
#include "sampling.h"
#include "scattering.h"
#include "spread_block.h"

#ifndef COUNT_SAMPLES
#define COUNT_SAMPLES 0
#endif

/* The extinction at (x, y, z) by point classification; 0 outside the volume. */
static inline FV point_extinction(const FrameParams* P, __global const VOXEL_T* vol,
                                  __global const float* tf_sigma, FV x, FV y, FV z) {
  TF_POSITION(P, sample_volume(P, vol, x, y, z), ti, tw)
  return select((FV)(0.0f), tf_lookup(tf_sigma, ti, tw), in_volume(P, x, y, z));
}

/* The extinction over the half slab that the midpoint rule carries the light through,
 * from the light buffer's plane to the lookup point: sampled halfway along that path,
 * back towards the light. The sample's own extinction stands for it only where the
 * medium is the same along the light; at a sharp surface (CT bone) it is not, and using
 * it drew rings where the planes cut the surface (the light buffer's plane on one side of
 * it, the sample on the other): on a CT head at 0.5 voxel, 5.3e-3 RMS against 2.6e-3
 * (docs/accuracy.md, "The light's last half slab"). Only lanes whose sample is opaque
 * enough for its light to show (`need`) pay for the extra sample; outside the volume the
 * light crosses nothing. */
#ifndef CARRY_ALPHA
#define CARRY_ALPHA 0.05f /* the opacity above which a sample's light takes the extra sample */
#endif
static inline FV carried_extinction(const FrameParams* P, __global const VOXEL_T* vol,
                                    __global const float* tf_sigma, FV sigma, IV need, FV x, FV y, FV z) {
  if (!(P->light_half_step > 0.0f) || !ANY(need)) return sigma;
  /* Half of the half slab, along the light (the host's light_carry_reach, for the ghost). */
  const float back = 0.25f * P->light_step;
  const FV carried = point_extinction(P, vol, tf_sigma, x - back * P->light_dir[0], y - back * P->light_dir[1],
                                      z - back * P->light_dir[2]);
  return select(sigma, carried, need);
}

#ifndef SUB_SAMPLES
#define SUB_SAMPLES 1
#endif
#if PREINTEGRATED && !SCATTERING && SUB_SAMPLES > 1
/* Opaque segments, integrated by sub-samples (quality.sub_samples). Where a pre-integrated segment is opaque
 * (alpha above SUB_ALPHA: bone, or a sharp surface crossing it), the light falls off
 * within it, and where in the segment the medium sits decides how much light its
 * emission gets; one segment-wide colour lit at the middle was the largest error left on
 * CT bone (docs/accuracy.md, "Opaque segments"). SUB_SAMPLES point samples along the
 * segment, each lit through its own stretch of light path, are composited in ray order;
 * the light kernel likewise takes LIGHT_SUB_SAMPLES along an opaque light segment.
 * Segments below the threshold keep the pre-integrated tables, so a scene without opaque
 * segments renders as before, bit for bit. */
#ifndef LIGHT_SUB_SAMPLES
#define LIGHT_SUB_SAMPLES 2
#endif
#ifndef SUB_ALPHA
#define SUB_ALPHA 0.01f
#endif

/* The segment's opacity and lit colour (per unit light colour) from SUB_SAMPLES point
 * samples, at the lanes `need`; t_start is where the ray enters the segment, `length` its
 * length along the ray (world units per unit t) and `forward` whether the ray runs from
 * the light-side plane (whose light the buffer holds) to the other. */
static inline void sub_sampled_segment(const FrameParams* P, __global const VOXEL_T* vol,
                                       __global const float* tf_sigma, __global const float* tf_r,
                                       __global const float* tf_g, __global const float* tf_b,
                                       __global const BUF_T* light, IV need, FV ox, FV oy, FV oz, FV dx,
                                       FV dy, FV dz, FV t_start, FV t_span, FV length, IV forward, FV* alpha,
                                       FV* cr, FV* cg, FV* cb) {
  FV trans = 1.0f, sr = 0.0f, sg = 0.0f, sb = 0.0f;
  for (int j = 0; j < SUB_SAMPLES; ++j) {
    const float u = (j + 0.5f) / SUB_SAMPLES; /* along the ray, from where it enters */
    const FV from_light_plane = select(1.0f - (FV)(u), (FV)(u), forward);
    const FV t = t_start + u * t_span;
    const FV x = ox + t * dx, y = oy + t * dy, z = oz + t * dz;
    TF_POSITION(P, sample_volume(P, vol, x, y, z), ti, tw)
    const FV sigma = select((FV)(0.0f), tf_lookup(tf_sigma, ti, tw), in_volume(P, x, y, z));
    const FV a = -expm1(-sigma * (length / SUB_SAMPLES));
    /* From the light buffer's plane to the sub-sample, through the medium at its middle. */
    const FV path = from_light_plane * P->light_step, back = 0.5f * path;
    const FV crossed = point_extinction(P, vol, tf_sigma, x - back * P->light_dir[0], y - back * P->light_dir[1],
                                        z - back * P->light_dir[2]);
    const FV lit = P->ambient + (1.0f - P->ambient) * light_lookup(P, light, x, y, z) * exp(-crossed * path);
    const FV w = trans * a * lit;
    sr += w * tf_lookup(tf_r, ti, tw);
    sg += w * tf_lookup(tf_g, ti, tw);
    sb += w * tf_lookup(tf_b, ti, tw);
    trans *= 1.0f - a;
  }
  *alpha = select(*alpha, 1.0f - trans, need);
  *cr = select(*cr, sr * P->light_color[0], need);
  *cg = select(*cg, sg * P->light_color[1], need);
  *cb = select(*cb, sb * P->light_color[2], need);
}
#endif

__kernel void eye_slice(FrameParams params, float position, __global const VOXEL_T* vol,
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
#if SCATTERING
                        , __global const BUF_T* scat_r, __global const BUF_T* scat_g,
                        __global const BUF_T* scat_b
#endif
                        ) {
  const FrameParams* P = &params;
  const int lx0 = get_global_id(0) * VW, ly = get_global_id(1);
  if (lx0 >= P->frame_w || ly >= P->frame_h) return;
  const int count = min(VW, P->frame_w - lx0);
  const FV px = 2.0f * (CONVERT_FV((IV)(lx0 + P->frame_x0)) + IOTA + 0.5f) / (float)P->image_w - 1.0f;
  const float py = 1.0f - 2.0f * ((float)(ly + P->frame_y0) + 0.5f) / (float)P->image_h;

  /* The eye rays of SPEC §3, and where they meet this slice's plane. */
  FV ox, oy, oz, dx, dy, dz;
  eye_rays(P, px, py, &ox, &oy, &oz, &dx, &dy, &dz);
  const FV dn = dx * P->slice_normal[0] + dy * P->slice_normal[1] + dz * P->slice_normal[2];
  const FV on = ox * P->slice_normal[0] + oy * P->slice_normal[1] + oz * P->slice_normal[2];
  const FV adn = fmax(fabs(dn), 1e-7f);
  const FV t = (position - on) / select(adn, -adn, dn < 0.0f);
  /* Rays parallel to the plane and samples behind the eye (SPEC §3) take none. */
  IV active = (fabs(dn) >= 1e-7f) & (t >= 0.0f) & (IOTA < (float)count);
  /* Lanes without a sample are moved to the origin so that every value stays finite. */
  const FV x = select((FV)(0.0f), ox + t * dx, active);
  const FV y = select((FV)(0.0f), oy + t * dy, active);
  const FV z = select((FV)(0.0f), oz + t * dz, active);
  active &= brick_owns(P, x, y, z);

  const int idx = ly * P->frame_w + lx0;
  const FV acc_r = load_row(eye_r + idx, count), acc_g = load_row(eye_g + idx, count);
  const FV acc_b = load_row(eye_b + idx, count), acc_a = load_row(eye_a + idx, count);
  const IV front_to_back = dn > 0.0f;
  active &= NOT(front_to_back & (acc_a > P->eye_termination));
  /* A group none of whose lanes takes a sample would only store back what it loaded:
   * it stops here (with VW = 1, the scalar kernel's early return; at every width
   * faster, bench/results/kernel_unification.json). */
  if (!ANY(active)) return;

#if PREINTEGRATED
  /* The segment from the previous plane's sample on this ray to this one. */
  const FV xb = tf_coordinate(P, sample_volume(P, vol, x, y, z));
  const FV stored = load_row(eye_prev + idx, count);
  store_row(eye_prev + idx, count, select(stored, xb, active));
  const FV t_prev = t - P->slice_spacing / select(adn, -adn, dn < 0.0f); /* on the previous plane */
  const FV xf = previous_sample(P, vol, active & (stored < 0.0f) & (t_prev >= 0.0f), stored,
                                ox + t_prev * dx, oy + t_prev * dy, oz + t_prev * dz);
  SEGMENT(P, xf, xb)
  const int cases = segment_cases(active, point);
  FV ds = (FV)(0.0f);
  if (cases & SEGMENT_LONG) ds = cumulative_diff(cum_sigma, pb, wb, pf, wf);
  /* Mean extinction over the segment: optical depth / length. */
  SEGMENT_MEAN(sigma, cases, point, fmax(ds / run, 0.0f), tf_lookup(tf_sigma, pm, wm))
  const FV inv_ds = select(1.0f / ds, (FV)(0.0f), ds == 0.0f); /* no extinction: no colour weight */
/* A channel's sigma-weighted mean over the segment (colour weighted by the extinction,
 * not also by the attenuation inside the segment: see docs/preintegration.md). */
#define SAMPLE_COLOUR(name, tf_c, cum_c) \
  SEGMENT_MEAN(name, cases, point, fmax(cumulative_diff(cum_c, pb, wb, pf, wf) * inv_ds, 0.0f), tf_lookup(tf_c, pm, wm))
#else
  TF_POSITION(P, sample_volume(P, vol, x, y, z), ti, tw)
  const FV sigma = tf_lookup(tf_sigma, ti, tw);
#define SAMPLE_COLOUR(name, tf_c, cum_c) const FV name = tf_lookup(tf_c, ti, tw);
#endif
#if COUNT_SAMPLES
  add_ints(counts + idx, count, COUNT_OF(active));
#endif
  /* A sample without extinction adds nothing: its opacity is 0 and its colour 0, and every
   * store below would write back what was loaded, bit for bit. A group none of whose
   * samples has any stops here, before the opacity, light and colour work (empty space
   * skipped per group of lanes, not only per brick). */
  if (!ANY(active & (sigma > 0.0f))) return;
  /* The sample stands for the ray length between neighbouring planes (SPEC §2's opacity
   * correction, written with the extinction coefficient). -expm1, not 1 - exp: for
   * sigma h near 1e-5 float exp lands within ulps of 1 and fine slicing of a thin medium
   * then loses its opacity (tests/stability_cases_test.cpp). */
#if PREINTEGRATED
  /* Halves where the ray enters or leaves the volume between planes (sampling.h). */
  const FV t_next = t + P->slice_spacing / select(adn, -adn, dn < 0.0f);
  const FV share = entry_share(xf) + select((FV)(0.5f), (FV)(0.0f),
                                            in_volume(P, ox + t_next * dx, oy + t_next * dy, oz + t_next * dz));
  FV alpha = select((FV)(0.0f), -expm1(-sigma * share * P->slice_spacing / adn), active);
#else
  const FV alpha = select((FV)(0.0f), -expm1(-sigma * P->slice_spacing / adn), active);
#endif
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
  const FV tm = 0.5f * (t + t_prev);
  const IV mid = active & (xf >= 0.0f) & in_closed_box(P->light_lo, P->light_hi, ox + tm * dx, oy + tm * dy, oz + tm * dz);
  const FV mx = select(x, ox + tm * dx, mid);
  const FV my = select(y, oy + tm * dy, mid);
  const FV mz = select(z, oz + tm * dz, mid);
#define LIGHT_POINT mx, my, mz
#else
#define LIGHT_POINT x, y, z
#endif
  const FV carry_sigma = carried_extinction(P, vol, tf_sigma, sigma, active & (alpha > CARRY_ALPHA), LIGHT_POINT);
#if SCATTERING
  /* T and each channel's scattered light at the slab's middle: half a slab of react(). */
  const LightTaps taps = light_taps(P, LIGHT_POINT); /* the four planes at the same points */
  const FV entering = light_at(&taps, light);
  const FV half_depth = carry_sigma * P->light_half_step;
  const FV kept = exp(-half_depth);
  const FV through = entering * kept;
  const FV lit_r = P->ambient + (1.0f - P->ambient) * (through + react(P, entering, light_at(&taps, scat_r), half_depth, kept, 0));
  const FV lit_g = P->ambient + (1.0f - P->ambient) * (through + react(P, entering, light_at(&taps, scat_g), half_depth, kept, 1));
  const FV lit_b = P->ambient + (1.0f - P->ambient) * (through + react(P, entering, light_at(&taps, scat_b), half_depth, kept, 2));
#else
  const FV through = light_lookup(P, light, LIGHT_POINT) * exp(-carry_sigma * P->light_half_step);
  const FV lit = P->ambient + (1.0f - P->ambient) * through;
#define lit_r lit
#define lit_g lit
#define lit_b lit
#endif
  SAMPLE_COLOUR(colour_r, tf_r, cum_r)
  SAMPLE_COLOUR(colour_g, tf_g, cum_g)
  SAMPLE_COLOUR(colour_b, tf_b, cum_b)
  FV cr = alpha * colour_r * P->light_color[0] * lit_r;
  FV cg = alpha * colour_g * P->light_color[1] * lit_g;
  FV cb = alpha * colour_b * P->light_color[2] * lit_b;
#if PREINTEGRATED && !SCATTERING && SUB_SAMPLES > 1
  /* A whole segment (not one the ray enters or leaves the volume in) whose two ends lie
   * where this brick's light buffer is right. */
  const IV opaque = mid & (alpha > SUB_ALPHA) & (share == 1.0f) &
                    in_closed_box(P->light_lo, P->light_hi, ox + t_prev * dx, oy + t_prev * dy, oz + t_prev * dz);
  if (P->light_half_step > 0.0f && ANY(opaque))
    sub_sampled_segment(P, vol, tf_sigma, tf_r, tf_g, tf_b, light, opaque, ox, oy, oz, dx, dy, dz, fmin(t, t_prev),
                        fabs(t - t_prev), P->slice_spacing / adn, front_to_back, &alpha, &cr, &cg, &cb);
#endif
  const FV rest = 1.0f - acc_a, keep = 1.0f - alpha;
  store_row(eye_r + idx, count, select(cr + keep * acc_r, acc_r + rest * cr, front_to_back));
  store_row(eye_g + idx, count, select(cg + keep * acc_g, acc_g + rest * cg, front_to_back));
  store_row(eye_b + idx, count, select(cb + keep * acc_b, acc_b + rest * cb, front_to_back));
  store_row(eye_a + idx, count, select(alpha + keep * acc_a, acc_a + rest * alpha, front_to_back));
}

/* Whether each lane's sample lies before its light ray enters receiver k's light box
 * (FrameParams exclusions): pass 1's map for that receiver counts only those. Rays that
 * miss the box are never read by the receiver; they are left alone. */
static inline IV before_receiver(const FrameParams* P, int k, float position, FV qx, FV qy, FV qz, FV qn,
                                 float ln) {
  FV tmin = (FV)(-INFINITY), tmax = (FV)(INFINITY);
  clip_slab(qx, (FV)(P->light_dir[0]), P->excl_lo[k][0], P->excl_hi[k][0], &tmin, &tmax);
  clip_slab(qy, (FV)(P->light_dir[1]), P->excl_lo[k][1], P->excl_hi[k][1], &tmin, &tmax);
  clip_slab(qz, (FV)(P->light_dir[2]), P->excl_lo[k][2], P->excl_hi[k][2], &tmin, &tmax);
  return (tmin <= tmax) & (position < qn + tmin * ln);
}

#if PREINTEGRATED
#define LIGHT_PREV_PARAMS , __global BUF_T* light_prev, __global const float* cum_sigma
#define LIGHT_PREV_ARGS , light_prev, cum_sigma
#else
#define LIGHT_PREV_PARAMS
#define LIGHT_PREV_ARGS
#endif

/* The slab's optical depth along the light at the lanes `active` (0 elsewhere): one
 * sample (with pre-integration, the segment from the previous plane's) per lane. */
static inline FV light_depth(const FrameParams* P, float position, __global const VOXEL_T* vol,
                             __global const float* tf_sigma, __global int* counts LIGHT_PREV_PARAMS, int idx,
                             int count, IV active, FV qx, FV qy, FV qz, FV qn, float ln, FV x, FV y, FV z) {
#if PREINTEGRATED
  const FV xb = tf_coordinate(P, sample_volume(P, vol, x, y, z));
  const FV stored = load_row(light_prev + idx, count);
  store_row(light_prev + idx, count, select(stored, xb, active));
  const FV lp = (position - P->slice_spacing - qn) / ln; /* on the previous plane */
  const FV xf = previous_sample(P, vol, active & (stored < 0.0f), stored, qx + lp * P->light_dir[0],
                                qy + lp * P->light_dir[1], qz + lp * P->light_dir[2]);
  SEGMENT(P, xf, xb)
  const int cases = segment_cases(active, point);
  SEGMENT_MEAN(mean, cases, point, fmax(cumulative_diff(cum_sigma, pb, wb, pf, wf) / run, 0.0f),
               tf_lookup(tf_sigma, pm, wm))
  FV sigma = select((FV)(0.0f), mean, active);
#if !SCATTERING && SUB_SAMPLES > 1
  /* A whole segment of optical depth above SUB_ALPHA: LIGHT_SUB_SAMPLES point samples
   * along it (see sub_sampled_segment). */
  const IV opaque = active & (xf >= 0.0f) & (sigma * P->light_step > SUB_ALPHA);
  if (ANY(opaque)) {
    FV sum = 0.0f;
    for (int j = 0; j < LIGHT_SUB_SAMPLES; ++j) {
      const float back = ((j + 0.5f) / LIGHT_SUB_SAMPLES) * P->light_step;
      sum += point_extinction(P, vol, tf_sigma, x - back * P->light_dir[0], y - back * P->light_dir[1],
                              z - back * P->light_dir[2]);
    }
    sigma = select(sigma, sum * (1.0f / LIGHT_SUB_SAMPLES), opaque);
  }
#endif
#else
  TF_POSITION(P, sample_volume(P, vol, x, y, z), ti, tw)
  const FV sigma = select((FV)(0.0f), tf_lookup(tf_sigma, ti, tw), active);
#endif
#if COUNT_SAMPLES
  add_ints(counts + idx, count, COUNT_OF(active));
#endif
#if PREINTEGRATED
  return sigma * entry_share(xf) * P->light_step;
#else
  return sigma * P->light_step;
#endif
}

#if !SCATTERING
/* Pass 1's maps for P->exclusions receivers in one sweep: plane k of `light` (lrect_w x
 * lrect_h each) is receiver k's. The volume is sampled once per texel for all of them
 * (at the lanes any receiver still takes), and each plane takes the attenuation where its
 * own receiver's test (termination on its own value, before_receiver) admits it: the
 * values of one sweep per receiver, bit for bit. A receiver's texels start taking samples
 * at the same slice as the others' (the brick's box, the launches), so the previous
 * sample that pre-integration keeps per texel is theirs too. */
/* Whether receiver k's map holds any texel of the work-item's row piece (FrameParams
 * excl_rect): the plane's other texels are cut away on the host, so only these need its
 * tests (which, for every texel of the union of the maps, would cost more than sweeping
 * once per receiver). */
static inline bool in_receiver_rect(const FrameParams* P, int k, int li0, int lj) {
  return lj >= P->excl_rect[k][1] && lj < P->excl_rect[k][3] && li0 + VW > P->excl_rect[k][0] &&
         li0 < P->excl_rect[k][2];
}

static void light_slice_maps(const FrameParams* P, float position, __global const VOXEL_T* vol,
                             __global const float* tf_sigma, __global BUF_T* light, __global int* counts
                             LIGHT_PREV_PARAMS, int li0, int lj, int idx, int count, IV inside, FV qx, FV qy,
                             FV qz, FV qn, float ln, FV x, FV y, FV z) {
  if (!ANY(inside)) return;
  const int n = P->lrect_w * P->lrect_h;
  FV trans[DTVR_MAX_RECEIVERS];
  IV admitted[DTVR_MAX_RECEIVERS];
  IV taken = (IV)(0); /* the lanes some receiver still takes */
  for (int k = 0; k < P->exclusions; ++k) {
    admitted[k] = (IV)(0);
    if (!in_receiver_rect(P, k, li0, lj)) continue;
    trans[k] = load_row(light + k * n + idx, count);
    admitted[k] = inside & (trans[k] >= P->light_termination) & before_receiver(P, k, position, qx, qy, qz, qn, ln);
    taken |= admitted[k];
  }
  if (!ANY(taken)) return; /* nothing to attenuate: see eye_slice */
  const FV through = exp(-light_depth(P, position, vol, tf_sigma, counts LIGHT_PREV_ARGS, idx, count, taken, qx,
                                      qy, qz, qn, ln, x, y, z));
  for (int k = 0; k < P->exclusions; ++k)
    if (ANY(admitted[k])) store_row(light + k * n + idx, count, select(trans[k], trans[k] * through, admitted[k]));
}
#endif

__kernel void light_slice(FrameParams params, float position, __global const VOXEL_T* vol,
                          __global const float* tf_sigma, __global BUF_T* light,
                          __global int* counts
#if PREINTEGRATED
                          , __global BUF_T* light_prev, __global const float* cum_sigma
#endif
#if SCATTERING
                          , __global BUF_T* scat_r, __global BUF_T* scat_g, __global BUF_T* scat_b,
                          __global float* light_sigma
#endif
                          ) {
  const FrameParams* P = &params;
  const int li0 = get_global_id(0) * VW, lj = get_global_id(1);
  if (li0 >= P->lrect_w || lj >= P->lrect_h) return;
  const int count = min(VW, P->lrect_w - li0);
  const int idx = lj * P->lrect_w + li0;

  /* The light rays through the texels' centres, and where they meet the slice's plane. */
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
  /* The samples this sweep attenuates by (FrameParams light_grown). */
  const IV inside = (IOTA < (float)count) &
                    (P->light_grown ? in_closed_box(P->light_lo, P->light_hi, x, y, z) : brick_owns(P, x, y, z));
#if !SCATTERING
  if (P->exclusions > 1) {
    light_slice_maps(P, position, vol, tf_sigma, light, counts LIGHT_PREV_ARGS, li0, lj, idx, count, inside, qx,
                     qy, qz, qn, ln, x, y, z);
    return;
  }
#endif
  /* ... at the texels that still carry light. */
  const FV trans = load_row(light + idx, count);
#if SCATTERING
  /* Early termination once direct and scattered light are both spent. */
  const FV s_r = load_row(scat_r + idx, count), s_g = load_row(scat_g + idx, count);
  const FV s_b = load_row(scat_b + idx, count);
  IV active = inside & (trans + s_r + s_g + s_b >= P->light_termination);
#else
  IV active = inside & (trans >= P->light_termination);
#endif
  if (P->exclusions) active &= before_receiver(P, 0, position, qx, qy, qz, qn, ln);
#if SCATTERING
  if (!ANY(active)) { /* nothing to attenuate, and nothing for spread_block to spread */
    store_floats(light_sigma + idx, count, (FV)(0.0f));
    return;
  }
#else
  if (!ANY(active)) return; /* nothing to attenuate: see eye_slice */
#endif
  const FV depth = light_depth(P, position, vol, tf_sigma, counts LIGHT_PREV_ARGS, idx, count, active, qx, qy,
                               qz, qn, ln, x, y, z);
#if !SCATTERING
  /* No extinction at any lane: the light passes unchanged (trans * exp(-0) is trans). */
  if (!ANY(depth > 0.0f)) return;
  store_row(light + idx, count, trans * exp(-depth));
#else
  /* No extinction at any lane: T and S pass unchanged (react over y = 0 gives S back, bit
   * for bit), and nothing spreads (the spread steps read the extinction 0). */
  if (!ANY(depth > 0.0f)) {
    store_floats(light_sigma + idx, count, (FV)(0.0f));
    return;
  }
  const FV kept = exp(-depth);
  store_row(scat_r + idx, count, react(P, trans, s_r, depth, kept, 0));
  store_row(scat_g + idx, count, react(P, trans, s_g, depth, kept, 1));
  store_row(scat_b + idx, count, react(P, trans, s_b, depth, kept, 2));
  /* The slab's mean extinction, the spread's coefficient (0 where nothing was sampled). */
  store_floats(light_sigma + idx, count, depth / P->light_step);
  store_row(light + idx, count, trans * kept);
#endif
}

#if SCATTERING
/* `steps` explicit steps of the sideways spread (spread_block.h) of the light buffer's
 * scattered planes, from in_* to out_*, over the texels [x0, x1) x [y0, y1) that this
 * slice's light_slice swept; writes [wx0, wx1) x [wy0, wy1) (the swept texels grown by
 * one, wx0 a multiple of VW), where the next launch reads. A 2D launch of work-groups of
 * DTVR_SPREAD_GROUP(VW) x 1 work-items, group (gx, gy) owning the texels from
 * (wx0 + gx DTVR_SPREAD_STRIP VW, wy0 + gy DTVR_SPREAD_ROWS). */
__kernel void spread_block(FrameParams params, int x0, int y0, int x1, int y1, int wx0, int wy0, int wx1,
                           int wy1, int steps, __global const float* light_sigma, __global const BUF_T* in_r,
                           __global const BUF_T* in_g, __global const BUF_T* in_b, __global BUF_T* out_r,
                           __global BUF_T* out_g, __global BUF_T* out_b) {
  __local float ring[SPREAD_RING_FLOATS];
  const FrameParams* P = &params;
  const int w = P->lrect_w, h = P->lrect_h, lid = get_local_id(0);
  SpreadLanes L;
  L.c = lid * VW;
  L.gc = wx0 + ((int)get_group_id(0) * DTVR_SPREAD_STRIP - SPREAD_HALO) * VW + L.c;
  L.count = L.gc < 0 ? 0 : min(VW, w - L.gc);
  const IV col = CONVERT_IV(IOTA) + L.gc;
  L.swept_cols = (col >= x0) & (col < x1);
  /* This work-item writes its lanes inside the group's own strip and [wx0, wx1). */
  const bool owner = lid >= SPREAD_HALO && lid < SPREAD_HALO + DTVR_SPREAD_STRIP;
  const int write_count = owner ? clamp(min(wx1, w) - L.gc, 0, VW) : 0;
  const int r0 = wy0 + (int)get_group_id(1) * DTVR_SPREAD_ROWS, r1 = min(wy1, r0 + DTVR_SPREAD_ROWS);
  __global const BUF_T* in[3] = {in_r, in_g, in_b};
  __global BUF_T* out[3] = {out_r, out_g, out_b};
  if (lid == 0) /* the zero padding at both ends of every ring row */
    for (int r = 0; r < DTVR_SPREAD_BLOCK * 9; ++r) ring[r * SPREAD_ROW] = ring[r * SPREAD_ROW + SPREAD_ROW - 1] = 0.0f;
  const int first = r0 - steps, iterations = r1 > r0 ? r1 - r0 + 2 * steps : 0;
  for (int t = 0; t < iterations; ++t) {
    for (int ch = 0; ch < 3; ++ch)
      VSTORE_LOCAL(spread_input(&L, in[ch], w, h, first + t), SPREAD_RING(ring, 0, t % 3, ch) + L.c);
    barrier(CLK_LOCAL_MEM_FENCE);
    for (int m = 1; m <= steps; ++m) {
      const int q = first + t - m;
      if (t >= 2 * m && (m < steps || write_count > 0)) {
        const FV sigma = spread_sigma(&L, light_sigma, w, y0, y1, q);
        const bool spreads = any_extinction(sigma);
        for (int ch = 0; ch < 3; ++ch) {
          const FV v = spread_level(P, SPREAD_RING(ring, m - 1, (t + 1) % 3, ch),
                                    SPREAD_RING(ring, m - 1, (t + 2) % 3, ch), SPREAD_RING(ring, m - 1, t % 3, ch),
                                    L.c, sigma, spreads);
          if (m < steps) VSTORE_LOCAL(v, SPREAD_RING(ring, m, t % 3, ch) + L.c);
          else store_row(out[ch] + q * w + L.gc, write_count, v);
        }
      }
      barrier(CLK_LOCAL_MEM_FENCE);
    }
  }
}
#endif
