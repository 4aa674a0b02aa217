/* composite.cl — sort-last compositing on device memory (the paper's §5: in each step of
 * the parallel pipeline a framelet received from the previous node is composed with the
 * node's own, here by a kernel on the buffer that holds the node's layer).
 *
 * Buffers (no defines expected):
 *   layer:    this rank's full-size layer, interleaved premultiplied RGBA (float4 per pixel);
 *   incoming: n received pixels, same layout, for layer pixels [offset, offset + n).
 *
 *   compose_into: for i < n, with A OVER B = A + (1 - A.a) * B,
 *     incoming_in_front != 0:  layer[offset + i] = incoming[i] OVER layer[offset + i]
 *     incoming_in_front == 0:  layer[offset + i] = layer[offset + i] OVER incoming[i]
 *   The host twin is compose_pixels() in comm/compose_backend.cpp.
 */
__kernel void compose_into(__global float4* layer, int offset, __global const float4* incoming,
                           int n, int incoming_in_front) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float4 l = layer[offset + i];
  const float4 in = incoming[i];
  layer[offset + i] = incoming_in_front ? in + (1.0f - in.w) * l : l + (1.0f - l.w) * in;
}

/* compose_rect: the same for the pixels of a rectangle of a layer `width` pixels wide,
 * columns [x0, x0 + w), `n` / w rows from row y0; incoming holds them row after row. */
__kernel void compose_rect(__global float4* layer, int width, int x0, int y0, int w, int n,
                           __global const float4* incoming, int incoming_in_front) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const int at = (y0 + i / w) * width + x0 + i % w;
  const float4 l = layer[at];
  const float4 in = incoming[i];
  layer[at] = incoming_in_front ? in + (1.0f - in.w) * l : l + (1.0f - l.w) * in;
}
