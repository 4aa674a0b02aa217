/* peak.cl — probes of what the device can do at best, for dtvr-micro (bench/; embedded in
 * the benchmark binaries only): memory bandwidth (copy and STREAM triad) and arithmetic
 * throughput (chains of fused multiply-adds, as clpeak measures it), plus an empty
 * kernel for launch overhead.
 *
 * Defines: T (float, float4, float16: the type each work-item moves or computes with);
 * FMA_ITERATIONS (loop trips of the FMA kernel, default 64).
 *
 *   copy:      b[i] = a[i]                          (2 * sizeof(T) bytes per work-item)
 *   triad:     c[i] = a[i] + s * b[i]               (3 * sizeof(T) bytes per work-item)
 *   fma_chain: 8 independent chains x = x * m + c, FMA_ITERATIONS times each; the sum is
 *              written so nothing is optimized away (16 * FMA_ITERATIONS * lanes flops).
 *              Eight chains per work-item hide the FMA latency on CPUs, where a
 *              work-group runs as a loop over its work-items; GPUs hide it with threads.
 *   empty:     does nothing.
 */
#ifndef T
#define T float
#endif
#ifndef FMA_ITERATIONS
#define FMA_ITERATIONS 64
#endif

__kernel void copy(__global const T* a, __global T* b) {
  const size_t i = get_global_id(0);
  b[i] = a[i];
}

__kernel void triad(__global const T* a, __global const T* b, __global T* c, float s) {
  const size_t i = get_global_id(0);
  c[i] = a[i] + s * b[i];
}

__kernel void fma_chain(__global T* out, float m, float c) {
  const size_t i = get_global_id(0);
  T x0 = (T)((float)i), x1 = x0 + 1.0f, x2 = x0 + 2.0f, x3 = x0 + 3.0f;
  T x4 = x0 + 4.0f, x5 = x0 + 5.0f, x6 = x0 + 6.0f, x7 = x0 + 7.0f;
  const T vm = (T)(m), vc = (T)(c);
  for (int k = 0; k < FMA_ITERATIONS; ++k) {
    x0 = fma(x0, vm, vc);
    x1 = fma(x1, vm, vc);
    x2 = fma(x2, vm, vc);
    x3 = fma(x3, vm, vc);
    x4 = fma(x4, vm, vc);
    x5 = fma(x5, vm, vc);
    x6 = fma(x6, vm, vc);
    x7 = fma(x7, vm, vc);
  }
  out[i] = ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + (x6 + x7));
}

__kernel void empty(__global float* unused) {}
