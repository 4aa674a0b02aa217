/* buffer_storage.h — how the eye and light buffers are stored: float (default), or IEEE
 * half with BUFFER_HALF=1, read and written through vload_half / vstore_half, which
 * OpenCL 1.2 has without cl_khr_fp16 (arithmetic stays float; stores round to nearest).
 * Half storage halves the buffers' memory and bandwidth; its 11 significant bits make
 * small per-slice changes vanish (a transmittance step below 2^-12 rounds back to 1),
 * which bench/README.md measures.
 *
 *   BUF_T                 the element type of a buffer pointer
 *   BUF_LOAD(p, i)        element i as float
 *   BUF_STORE(p, i, v)    element i = v
 */
#ifndef DTVR_BUFFER_STORAGE_H
#define DTVR_BUFFER_STORAGE_H

#ifndef BUFFER_HALF
#define BUFFER_HALF 0
#endif

#if BUFFER_HALF
#define BUF_T half
#define BUF_LOAD(p, i) vload_half((i), (p))
#define BUF_STORE(p, i, v) vstore_half((v), (i), (p))
#else
#define BUF_T float
#define BUF_LOAD(p, i) ((p)[i])
#define BUF_STORE(p, i, v) ((p)[i] = (v))
#endif

#endif
