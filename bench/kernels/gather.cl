/* gather.cl — the gather probe of dtvr-micro (bench/): the throughput of table lookups at
 * positions that differ per lane, the operation that bounds the slice kernels (per eye
 * sample 4 voxel words, 8 TF entries and 4 light texels; per light sample 4 + 2). Each
 * work-item takes VW lanes (kernels/lanes.h) and gathers LOOKUPS entries per lane from a
 * table of mask + 1 floats (a power of two) at pseudo-random positions, lane by lane as
 * the kernels gather (lanes.h DEFINE_GATHER), and writes their sum so that nothing is optimized away. The positions come from a linear
 * congruential step per lookup, a few integer operations beside each gather.
 *
 * Defines: VW (lanes.h), LOOKUPS (default 256).
 */
#include "lanes.h"
#ifndef LOOKUPS
#define LOOKUPS 256
#endif

DEFINE_GATHER(probe_gather, float)

__kernel void gather(__global const float* table, int mask, __global float* out) {
  const int g = get_global_id(0);
  IV state = (CONVERT_IV(IOTA) + g * VW) * 40503 + 12345;
  FV sum = (FV)(0.0f);
  for (int k = 0; k < LOOKUPS; ++k) {
    state = state * 1664525 + 1013904223;
    sum += probe_gather(table, (state >> 8) & mask);
  }
  VSTORE(sum, g, out);
}
