// Small 3-vector helpers on plain arrays [x, y, z], the form the scene file uses.
'use strict';
window.DtvrView = window.DtvrView || {};

DtvrView.vec3 = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  scale: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  length: (a) => Math.hypot(a[0], a[1], a[2]),

  normalize(a) {
    const n = DtvrView.vec3.length(a);
    return n > 0 ? DtvrView.vec3.scale(a, 1 / n) : [0, 0, 0];
  },

  // a*x + b*y + c*z: a vector given by its components in the basis (x, y, z).
  combine(a, x, b, y, c, z) {
    const v = DtvrView.vec3;
    return v.add(v.add(v.scale(x, a), v.scale(y, b)), v.scale(z, c));
  },

  // Rodrigues' rotation of v about the unit axis k by angle radians.
  rotate(v, k, angle) {
    const m = DtvrView.vec3;
    const c = Math.cos(angle), s = Math.sin(angle);
    return m.add(m.add(m.scale(v, c), m.scale(m.cross(k, v), s)), m.scale(k, m.dot(k, v) * (1 - c)));
  },
};
