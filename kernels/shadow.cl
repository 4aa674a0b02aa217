/* shadow.cl — pass 2's light-buffer initialisation (the paper's §4): a brick multiplies
 * each transparency map it received into its light buffer, on device memory.
 *
 *   multiply_rect: light[(y0 + j) * light_w + x0 + i] *= map[j * w + i] for the w x h
 *                  sub-rectangle at (x0, y0) of the brick's light rectangle.
 */
#include "buffer_storage.h"

/* The light buffer is stored as BUF_T (BUFFER_HALF, see buffer_storage.h); maps arrive
 * as float. */
__kernel void multiply_rect(__global BUF_T* light, int light_w, __global const float* map,
                            int x0, int y0, int w, int h) {
  const int i = get_global_id(0), j = get_global_id(1);
  if (i >= w || j >= h) return;
  const int t = (y0 + j) * light_w + x0 + i;
  BUF_STORE(light, t, BUF_LOAD(light, t) * map[j * w + i]);
}
