// The light-direction disc. It shows the whole sphere of directions as seen from the
// viewer (an azimuthal equidistant map): the centre is light from the viewer's side
// (-f), the dashed ring light from the side (perpendicular to f) and the rim light from
// straight behind the volume (+f), which translucency needs for back-lighting.
// A point (a, b) of the disc at radius rho = |(a, b)| means the polar angle rho * pi
// from -f, towards r * a + u * b (r and u as in SPEC §3).
'use strict';

DtvrView.LightWidget = class {
  // host: {camera(), direction(), send(patch, interactive), setInteracting(bool)}
  constructor(canvas, readout, host) {
    this.canvas = canvas;
    this.readout = readout;
    this.host = host;
    this.dragging = false;
    DtvrView.listenToPointer(canvas, this);
  }

  // Disc coordinates (a, b) in [-1, 1]² of a direction given in world space.
  static toDisc(direction, basis) {
    const v = DtvrView.vec3;
    const x = v.dot(direction, basis.r), y = v.dot(direction, basis.u);
    const z = -v.dot(direction, basis.f);
    const sideways = Math.hypot(x, y);
    const rho = Math.acos(Math.max(-1, Math.min(1, z))) / Math.PI;
    return sideways > 1e-9 ? [rho * x / sideways, rho * y / sideways] : [0, 0];
  }

  static fromDisc(a, b, basis) {
    const rho = Math.min(1, Math.hypot(a, b));
    const polar = rho * Math.PI;
    const s = rho > 1e-9 ? Math.sin(polar) / Math.hypot(a, b) : 0;
    const towardsViewer = DtvrView.vec3.scale(basis.f, -1);
    return DtvrView.vec3.normalize(
      DtvrView.vec3.combine(a * s, basis.r, b * s, basis.u, Math.cos(polar), towardsViewer));
  }

  radius() {
    return this.canvas.width / 2 - 4;
  }

  discAt(event) {
    const rect = this.canvas.getBoundingClientRect();
    const scale = this.canvas.width / rect.width;
    const c = this.canvas.width / 2, r = this.radius();
    return [((event.clientX - rect.left) * scale - c) / r, (c - (event.clientY - rect.top) * scale) / r];
  }

  onDown(event) {
    this.dragging = true;
    this.canvas.setPointerCapture(event.pointerId);
    this.host.setInteracting(true);
    this.onMove(event);
  }

  onMove(event) {
    if (!this.dragging) return;
    const [a, b] = this.discAt(event);
    const basis = DtvrView.camera.basis(this.host.camera());
    const direction = DtvrView.LightWidget.fromDisc(a, b, basis).map((x) => +x.toFixed(5));
    this.host.send({light: {direction}}, true);
  }

  onUp() {
    if (!this.dragging) return;
    this.dragging = false;
    this.host.setInteracting(false);
    this.host.send({}, false);
  }

  draw() {
    const ctx = this.canvas.getContext('2d');
    const c = this.canvas.width / 2, r = this.radius();
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    this.drawDisc(ctx, c, r);
    const direction = this.host.direction();
    const basis = DtvrView.camera.basis(this.host.camera());
    const [a, b] = DtvrView.LightWidget.toDisc(direction, basis);
    this.drawDot(ctx, c + a * r, c - b * r, Math.hypot(a, b) <= 0.5);
    this.showReadout(direction, a, b);
  }

  drawDisc(ctx, c, r) {
    const shade = ctx.createRadialGradient(c, c, 0, c, c, r);
    shade.addColorStop(0, '#3a4150');
    shade.addColorStop(0.5, '#262b35');
    shade.addColorStop(1, '#14171d');
    ctx.fillStyle = shade;
    ctx.beginPath();
    ctx.arc(c, c, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = '#5b6475';
    ctx.setLineDash([3, 3]);
    ctx.beginPath();
    ctx.arc(c, c, r / 2, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.beginPath();
    ctx.moveTo(c - 4, c); ctx.lineTo(c + 4, c); ctx.moveTo(c, c - 4); ctx.lineTo(c, c + 4);
    ctx.stroke();
  }

  // A filled dot for light from the viewer's half, a ring for light from behind.
  drawDot(ctx, x, y, front) {
    ctx.beginPath();
    ctx.arc(x, y, 6, 0, 2 * Math.PI);
    ctx.lineWidth = 2;
    ctx.strokeStyle = '#ffd75e';
    ctx.fillStyle = front ? '#ffd75e' : 'rgba(0,0,0,0)';
    ctx.fill();
    ctx.stroke();
    ctx.lineWidth = 1;
  }

  showReadout(direction, a, b) {
    const polar = Math.hypot(a, b) * 180;
    const around = Math.atan2(b, a) * 180 / Math.PI;
    this.readout.textContent = 'world [' + direction.map((x) => x.toFixed(3)).join(', ') + ']\n' +
      polar.toFixed(0) + '° from view axis, ' + around.toFixed(0) + '° around';
  }
};
