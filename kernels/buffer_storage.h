/* buffer_storage.h — how the eye and light buffers are stored: float (default), or IEEE
 * half with BUFFER_HALF=1, read and written through vload_half / vstore_half, which
 * OpenCL 1.2 has without cl_khr_fp16 (arithmetic stays float; stores round to nearest).
 * Half storage halves the buffers' memory and bandwidth; its 11 significant bits make
 * small per-slice changes vanish (a transmittance step below 2^-12 rounds back to 1),
 * which docs/accuracy.md measures.
 *
 *   BUF_T                 the element type of a buffer pointer
 *   BUF_LOAD(p, i)        element i as float
 *   BUF_STORE(p, i, v)    element i = v
 *   load_row, store_row   the VW elements of a row from p on, a row that may end after
 *                         `count` of them (lanes.h); gather_buf: one element per lane
 */
#ifndef DTVR_BUFFER_STORAGE_H
#define DTVR_BUFFER_STORAGE_H
#include "lanes.h"

#ifndef BUFFER_HALF
#define BUFFER_HALF 0
#endif

#if BUFFER_HALF
#define BUF_T half
#define BUF_LOAD(p, i) vload_half((i), (p))
#define BUF_STORE(p, i, v) vstore_half((v), (i), (p))
#if VW == 1
#define VLOAD_BUF vload_half
#define VSTORE_BUF vstore_half
#else
#define VLOAD_BUF CAT(vload_half, VW)
#define VSTORE_BUF CAT(vstore_half, VW)
#endif
#else
#define BUF_T float
#define BUF_LOAD(p, i) ((p)[i])
#define BUF_STORE(p, i, v) ((p)[i] = (v))
#define VLOAD_BUF VLOAD
#define VSTORE_BUF VSTORE
#endif

#define GATHER_BUF_LANE(c, n) LANE(out, c) = BUF_LOAD(ptr, LANE(idx, c));
static inline FV gather_buf(__global const BUF_T* ptr, IV idx) {
  FV out;
  LANES(GATHER_BUF_LANE)
  return out;
}

#define LOAD_LANE(c, n) if (n < count) LANE(out, c) = BUF_LOAD(p, n);
static inline FV load_row(__global const BUF_T* p, int count) {
  if (count >= VW) return VLOAD_BUF(0, p);
  FV out = (FV)(0.0f);
  LANES(LOAD_LANE)
  return out;
}
#define STORE_LANE(c, n) if (n < count) BUF_STORE(p, n, LANE(v, c));
static inline void store_row(__global BUF_T* p, int count, FV v) {
  if (count >= VW) {
    VSTORE_BUF(v, 0, p);
    return;
  }
  LANES(STORE_LANE)
}

#endif
