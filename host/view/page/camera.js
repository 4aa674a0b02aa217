// Camera navigation on the view canvas: orbit about camera.target, pan in the view plane,
// zoom along the view direction. The math follows SPEC §3:
// f = normalize(target - eye), r = normalize(cross(f, up)), u = cross(r, f).
'use strict';

DtvrView.camera = (function () {
  const v = DtvrView.vec3;
  const ORBIT_RADIANS_PER_PIXEL = 0.008;
  const WHEEL_ZOOM_PER_PIXEL = 0.0015;

  function basis(camera) {
    const f = v.normalize(v.sub(camera.target, camera.eye));
    const r = v.normalize(v.cross(f, camera.up));
    return {f, r, u: v.cross(r, f)};
  }

  // A rotation of the whole rig about the target: azimuth about camera.up, then elevation
  // about the right vector. `up` turns with the eye (trackball-like), so passing over a
  // pole never flips the view. Returned as a function so the light can follow it.
  function orbitRotation(camera, dx, dy) {
    const azimuth = -dx * ORBIT_RADIANS_PER_PIXEL;
    const elevation = -dy * ORBIT_RADIANS_PER_PIXEL;
    const upAxis = v.normalize(camera.up);
    const turned = (w) => v.rotate(w, upAxis, azimuth);
    const offset = turned(v.sub(camera.eye, camera.target));
    const right = v.normalize(v.cross(v.scale(offset, -1), turned(camera.up)));
    return (w) => v.rotate(turned(w), right, elevation);
  }

  function orbit(camera, dx, dy) {
    const rotate = orbitRotation(camera, dx, dy);
    const eye = v.add(camera.target, rotate(v.sub(camera.eye, camera.target)));
    // Re-orthogonalise: the new up is exactly the new u, so rounding never accumulates.
    const turned = {eye, target: camera.target, up: rotate(camera.up)};
    return {camera: {eye, up: basis(turned).u}, rotate};
  }

  // World distance per CSS pixel at the target's depth, so the point under the cursor
  // stays under it while panning.
  function worldPerPixel(camera, viewHeightPx) {
    if (camera.projection === 'orthographic') return camera.height / viewHeightPx;
    const distance = v.length(v.sub(camera.eye, camera.target));
    const halfFov = camera.fov_y_deg * Math.PI / 360;
    return distance * Math.tan(halfFov) * 2 / viewHeightPx;
  }

  function pan(camera, dx, dy, viewHeightPx) {
    const {r, u} = basis(camera);
    const step = worldPerPixel(camera, viewHeightPx);
    const shift = v.combine(-dx * step, r, dy * step, u, 0, u);
    return {camera: {eye: v.add(camera.eye, shift), target: v.add(camera.target, shift)}};
  }

  // limits: {min, max} distance (perspective) or view height (orthographic).
  function zoom(camera, wheelPixels, limits) {
    const factor = Math.exp(wheelPixels * WHEEL_ZOOM_PER_PIXEL);
    const clamp = (x) => Math.min(limits.max, Math.max(limits.min, x));
    if (camera.projection === 'orthographic') return {camera: {height: clamp(camera.height * factor)}};
    const offset = v.sub(camera.eye, camera.target);
    const distance = v.length(offset);
    const eye = v.add(camera.target, v.scale(offset, clamp(distance * factor) / distance));
    return {camera: {eye}};
  }

  // Wheel deltas come in pixels, lines or pages depending on the device.
  function wheelPixels(event) {
    const unit = [1, 16, 400][event.deltaMode] || 1;
    return event.deltaY * unit;
  }

  return {basis, orbit, pan, zoom, wheelPixels, worldPerPixel};
})();

// Turns pointer and wheel input on the view canvas into camera patches.
// host: {camera(), zoomLimits(), lightFollows(), light(), send(patch, interactive),
//        setInteracting(bool)}.
DtvrView.CameraController = class {
  constructor(canvas, host) {
    this.canvas = canvas;
    this.host = host;
    this.drag = null;
    this.wheelTimer = null;
    DtvrView.listenToPointer(canvas, this);
    canvas.addEventListener('wheel', (e) => this.onWheel(e), {passive: false});
    canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  }

  onDown(event) {
    if (this.drag) return;
    const panning = event.button === 2 || event.button === 1 || event.shiftKey;
    if (event.button !== 0 && !panning) return;
    this.drag = {mode: panning ? 'pan' : 'orbit', x: event.clientX, y: event.clientY, id: event.pointerId};
    this.canvas.setPointerCapture(event.pointerId);
    this.host.setInteracting(true);
    event.preventDefault();
  }

  onMove(event) {
    if (!this.drag || event.pointerId !== this.drag.id) return;
    const dx = event.clientX - this.drag.x, dy = event.clientY - this.drag.y;
    if (dx === 0 && dy === 0) return;
    this.drag.x = event.clientX;
    this.drag.y = event.clientY;
    const patch = this.drag.mode === 'pan' ? this.panPatch(dx, dy) : this.orbitPatch(dx, dy);
    this.host.send(patch, true);
  }

  panPatch(dx, dy) {
    const height = this.canvas.getBoundingClientRect().height || 1;
    return DtvrView.camera.pan(this.host.camera(), dx, dy, height);
  }

  orbitPatch(dx, dy) {
    const {camera, rotate} = DtvrView.camera.orbit(this.host.camera(), dx, dy);
    const patch = {camera};
    if (this.host.lightFollows()) {
      patch.light = {direction: DtvrView.vec3.normalize(rotate(this.host.light().direction))};
    }
    return patch;
  }

  onUp(event) {
    if (!this.drag || event.pointerId !== this.drag.id) return;
    this.drag = null;
    this.host.setInteracting(false);
    this.host.send({}, false);  // the state is already there; this asks for full quality
  }

  // The wheel has no "up" event: the zoom ends when it has been quiet for a moment.
  onWheel(event) {
    event.preventDefault();
    const patch = DtvrView.camera.zoom(this.host.camera(), DtvrView.camera.wheelPixels(event),
                                       this.host.zoomLimits());
    this.host.setInteracting(true);
    this.host.send(patch, true);
    clearTimeout(this.wheelTimer);
    this.wheelTimer = setTimeout(() => {
      this.host.setInteracting(false);
      this.host.send({}, false);
    }, 200);
  }
};
