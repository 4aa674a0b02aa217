/* lanes.h — the vector width VW of every per-pixel kernel (slice.cl, lightvolume.cl):
 * a work-item takes VW consecutive pixels (texels) of one row as the lanes of explicit
 * OpenCL vectors, with VW = 1 (a scalar work-item), 4, 8 or 16. One kernel source serves
 * every width, as CLBlast's realV / VW defines do: the types and lane operations below
 * become scalars at VW = 1.
 *
 * Why explicit lanes at all: PoCL (the CPU device) does not vectorize a scalar work-item
 * of these kernels across work-items. Its SLP pass first packs pairs of neighbouring
 * scalar operations into 2-wide vectors, and its work-item-loop vectorizer then refuses
 * the loop holding them (measured, ../shared/POCL.md: scalar kernels ~80-180 M samples/s,
 * float16 lanes 244-264 M). So CPUs run VW = 16 (AVX-512) or 8 (AVX2); GPUs run VW = 1,
 * one pixel per work-item, their threads being the lanes.
 *
 * The kernels take their FrameParams by value, a private copy, not from a __constant
 * buffer: measured on PoCL, the one-lane light_slice ran 1.06-1.12x slower with the
 * buffer and within 1% of the old scalar kernel by value, the other widths alike either
 * way (bench/results/kernel_unification.json). A likely reason: the compiler must read
 * a buffer's fields again after every store to a __global buffer that might alias it,
 * once per work-item, while a private copy cannot alias anything.
 *
 * Lane masks are what comparisons return: -1 / 0 per lane for vectors, but 1 / 0 for
 * scalars. Masks combine with & and | in both forms; select() reads the sign bit of a
 * vector mask and a scalar's truth, so it takes either. Everything else that reads a mask
 * goes through ANY, NOT and COUNT_OF, the operations whose two forms differ.
 *
 *   FV, IV             float and int with VW lanes (float / int at VW = 1)
 *   CONVERT_FV/IV      convert_floatN / convert_intN
 *   IOTA               the lane indices 0 .. VW - 1 as floats
 *   LANES(F)           F(component suffix, lane index) for every lane, e.g. F(a, 10)
 *   LANE(v, c)         lane c of v (v itself at VW = 1), with c a suffix LANES gives
 *   VLOAD/VSTORE       VW consecutive floats at p (vloadN / vstoreN)
 *   ANY(m)             whether any lane of mask m is set
 *   NOT(m)             the lanes m does not set, as a mask
 *   COUNT_OF(m)        1 for each lane m sets, 0 elsewhere (to add to counters)
 *   MASK_OF(flag)      every lane set when the scalar flag is nonzero
 */
#ifndef DTVR_LANES_H
#define DTVR_LANES_H

#ifndef VW
#define VW 1
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)

#if VW == 1
#define FV float
#define IV int
#define CONVERT_FV convert_float
#define CONVERT_IV convert_int
#define LANES(F) F(0, 0)
#define LANE(v, c) (v)
#define IOTA 0.0f
#define VLOAD(i, p) ((p)[i])
#define VSTORE(v, i, p) ((p)[i] = (v))
#define ANY(m) ((m) != 0)
#define NOT(m) (!(m))
#define COUNT_OF(m) ((m) != 0)
#define MASK_OF(flag) ((flag) != 0)
#else
#define FV CAT(float, VW)
#define IV CAT(int, VW)
#define CONVERT_FV CAT(convert_float, VW)
#define CONVERT_IV CAT(convert_int, VW)
#define LANE(v, c) (v).s##c
#define VLOAD CAT(vload, VW)
#define VSTORE CAT(vstore, VW)
#define ANY(m) any(m)
#define NOT(m) (~(m))
#define COUNT_OF(m) (-(m))
#define MASK_OF(flag) ((IV)((flag) ? -1 : 0))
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
#error "VW must be 1, 4, 8 or 16"
#endif
#endif

/* Per-lane gathers: lane c of the result is ptr[lane c of idx] as float. */
#define GATHER_LANE(c, n) LANE(out, c) = (float)ptr[LANE(idx, c)];
#define DEFINE_GATHER(name, T)                       \
  static inline FV name(__global const T* ptr, IV idx) { \
    FV out;                                          \
    LANES(GATHER_LANE)                               \
    return out;                                      \
  }

/* WORDS(base, idx, scale): per lane the 4 bytes at byte address base + scale * idx, at any
 * alignment (one vload4 of bytes), as an int; what lets one load fetch two neighbouring
 * narrow voxels (sampling.h; the host pads voxel buffers by kVoxelPadding bytes for the
 * last voxel's word). Vector widths only: VW = 1 (GPUs) keeps its loads of single voxels.
 * (Tried: AVX2's gather instruction through __builtin_ia32_gatherd_d256 where PoCL defines
 * __AVX2__; on this session's Zen 2 it was no faster than lane by lane, docs/performance.md.) */
#if VW > 1
#define WORD_LANE(c, n) LANE(w, c) = as_int(vload4(0, (__global const uchar*)base + scale * LANE(idx, c)));
static inline IV words_by_lane(__global const void* base, IV idx, int scale) {
  IV w;
  LANES(WORD_LANE)
  return w;
}
#define WORDS(base, idx, scale) words_by_lane(base, idx, scale)
#endif

/* Counters of a row that may end after `count` lanes: p[n] = (+=) lane n of v, n < count. */
#define STORE_INT_LANE(c, n) if (n < count) p[n] = LANE(v, c);
static inline void store_ints(__global int* p, int count, IV v) { LANES(STORE_INT_LANE) }
#define ADD_INT_LANE(c, n) if (n < count) p[n] += LANE(v, c);
static inline void add_ints(__global int* p, int count, IV v) { LANES(ADD_INT_LANE) }

/* The largest lane of v. */
#define MAX_LANE(c, n) most = max(most, LANE(v, c));
static inline int max_lane(IV v) {
  int most = LANE(v, 0);
  LANES(MAX_LANE)
  return most;
}

#endif
