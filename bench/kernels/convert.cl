/* convert.cl — format conversions on device memory, for dtvr-micro (bench/; embedded in
 * the benchmark binaries, not in dtvr, which converts on the host). Core OpenCL 1.2
 * only: half values are stored and loaded with vstore_half / vload_half, which need no
 * cl_khr_fp16.
 *
 *   planes_to_rgba8: premultiplied float planes R, G, B, A (n each) to interleaved 8-bit
 *                    RGBA, each value clamped to [0, 1], scaled by 255 and rounded to
 *                    nearest, ties up (linear: no transfer curve).
 *   float_to_half:   out[i] = in[i] as IEEE half, rounded to nearest even.
 *   half_to_float:   out[i] = in[i] widened (exact).
 *   voxels_to_float: out[i] = (float)in[i] * scale + offset, VOXEL_T (uchar, ushort,
 *                    float) to float, e.g. raw values to the TF coordinate.
 * One element per work-item; the launch may be rounded up past n.
 */
#ifndef VOXEL_T
#define VOXEL_T uchar
#endif

/* Quantised channel: clamp to [0, 1], scale, round to nearest (ties up). */
inline uint to_byte(float v) { return (uint)(clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

__kernel void planes_to_rgba8(__global const float* r, __global const float* g,
                              __global const float* b, __global const float* a,
                              __global uint* rgba, int n) {
  const int i = get_global_id(0);
  if (i >= n) return;
  /* Scalar code and one 32-bit store per pixel (R in the lowest byte: bytes R, G, B, A in
   * memory on little-endian devices, which is every current OpenCL CPU and GPU). PoCL
   * vectorizes this across work-items; four byte stores (~40x slower) or float4 maths
   * with convert_uchar4_sat_rte (~11x) stayed scalar. */
  rgba[i] = to_byte(r[i]) | (to_byte(g[i]) << 8) | (to_byte(b[i]) << 16) | (to_byte(a[i]) << 24);
}

__kernel void float_to_half(__global const float* in, __global half* out, int n) {
  const int i = get_global_id(0);
  if (i < n) vstore_half_rte(in[i], i, out);
}

__kernel void half_to_float(__global const half* in, __global float* out, int n) {
  const int i = get_global_id(0);
  if (i < n) out[i] = vload_half(i, in);
}

__kernel void voxels_to_float(__global const VOXEL_T* in, __global float* out, float scale,
                              float offset, int n) {
  const int i = get_global_id(0);
  if (i < n) out[i] = (float)in[i] * scale + offset;
}
