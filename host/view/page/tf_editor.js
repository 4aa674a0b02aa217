// The transfer-function editor: the volume's histogram (log counts) behind the opacity
// curve of transfer_function.points [[x, r, g, b, a], ...], with the colours as a strip
// below. Drag a point (x and opacity), click empty space to add one (its colour
// interpolated), double- or right-click a point to remove it (two always stay).
// x stays non-decreasing: a dragged point is clamped between its neighbours.
'use strict';

DtvrView.TfEditor = class {
  static PAD = 7;           // CSS px around the plot, so the end points can be grabbed
  static STRIP = 12;        // height of the colour strip
  static HIT = 8;           // pick radius
  static MIN_POINTS = 2;

  // host: {send(points, interactive), setInteracting(bool), onSelect(point|null, value(x))}
  constructor(canvas, host) {
    this.canvas = canvas;
    this.host = host;
    this.points = [];
    this.bins = null;
    this.range = [0, 1];
    this.selected = -1;
    this.drag = null;
    this.opacityScale = 'linear';
    this.hoverX = null;
    this.listen();
    new ResizeObserver(() => this.resize()).observe(canvas);
  }

  listen() {
    const c = this.canvas;
    DtvrView.listenToPointer(c, this);
    c.addEventListener('pointerleave', () => { this.hoverX = null; this.notifySelection(); });
    c.addEventListener('dblclick', (e) => this.removeAt(e));
    c.addEventListener('contextmenu', (e) => { e.preventDefault(); this.removeAt(e); });
  }

  // ---- data in ----
  setPoints(points) {
    if (this.drag) return;  // the user's drag owns the points until it ends
    this.points = structuredClone(points);
    if (this.selected >= this.points.length) this.selected = this.points.length - 1;
    this.draw();
    this.notifySelection();
  }

  setHistogram(histogram) {
    this.bins = histogram.bins;
    this.range = histogram.range;
    this.draw();
  }

  setOpacityScale(scale) {
    this.opacityScale = scale;
    this.draw();
  }

  // ---- geometry: data (x, a) <-> CSS pixels ----
  plot() {
    const {PAD, STRIP} = DtvrView.TfEditor;
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    return {left: PAD, top: PAD, width: w - 2 * PAD, height: h - 2 * PAD - STRIP - 4, strip: h - PAD - STRIP};
  }

  toPixel(x, a) {
    const p = this.plot();
    const y = this.opacityScale === 'sqrt' ? Math.sqrt(a) : a;
    return [p.left + x * p.width, p.top + (1 - y) * p.height];
  }

  fromPixel(px, py) {
    const p = this.plot();
    const clamp01 = (t) => Math.min(1, Math.max(0, t));
    const y = clamp01(1 - (py - p.top) / p.height);
    return [clamp01((px - p.left) / p.width), this.opacityScale === 'sqrt' ? y * y : y];
  }

  eventPixel(event) {
    const rect = this.canvas.getBoundingClientRect();
    return [event.clientX - rect.left, event.clientY - rect.top];
  }

  pointNear(px, py) {
    let best = -1, bestDistance = DtvrView.TfEditor.HIT;
    this.points.forEach((point, i) => {
      const [x, y] = this.toPixel(point[0], point[4]);
      const d = Math.hypot(x - px, y - py);
      if (d <= bestDistance) { best = i; bestDistance = d; }
    });
    return best;
  }

  // Colour and opacity at x, linear between points and held beyond the ends (SPEC §2);
  // of two points at the same x (a step) the later one holds at that x.
  sample(x) {
    const pts = this.points;
    const next = pts.findIndex((p) => p[0] > x);
    if (next === 0) return pts[0].slice(1);
    if (next < 0) return pts[pts.length - 1].slice(1);
    const [p, q] = [pts[next - 1], pts[next]];
    const t = (x - p[0]) / (q[0] - p[0]);
    return q.slice(1).map((c, k) => p[k + 1] * (1 - t) + c * t);
  }

  // Data value of TF coordinate x, from the histogram's range.
  value(x) {
    return this.range[0] + x * (this.range[1] - this.range[0]);
  }

  // ---- editing ----
  onDown(event) {
    if (event.button !== 0) return;
    const [px, py] = this.eventPixel(event);
    let index = this.pointNear(px, py);
    if (index < 0) index = this.insert(...this.fromPixel(px, py));
    this.select(index);
    this.drag = {id: event.pointerId};
    this.canvas.setPointerCapture(event.pointerId);
    this.host.setInteracting(true);
    this.host.send(this.points, true);
  }

  insert(unroundedX, a) {
    const x = DtvrView.TfEditor.round(unroundedX);  // rounded first, so the order holds
    const at = this.points.findIndex((p) => p[0] > x);
    const index = at < 0 ? this.points.length : at;
    const [r, g, b] = this.sample(x);
    this.points.splice(index, 0, [x, r, g, b, a].map(DtvrView.TfEditor.round));
    return index;
  }

  onMove(event) {
    const [px, py] = this.eventPixel(event);
    this.hoverX = this.fromPixel(px, py)[0];
    if (!this.drag || event.pointerId !== this.drag.id) return this.hover(px, py);
    this.moveSelected(...this.fromPixel(px, py));
    this.host.send(this.points, true);
  }

  // The cursor tells a grab (on a point) from an add (on empty space) before the click.
  hover(px, py) {
    this.canvas.style.cursor = this.pointNear(px, py) >= 0 ? 'move' : 'crosshair';
    this.notifySelection();
  }

  moveSelected(x, a) {
    const i = this.selected;
    const low = i > 0 ? this.points[i - 1][0] : 0;
    const high = i < this.points.length - 1 ? this.points[i + 1][0] : 1;
    // Rounded before the clamp: a neighbour's x from the scene may have more decimals.
    this.points[i][0] = Math.min(high, Math.max(low, DtvrView.TfEditor.round(x)));
    this.points[i][4] = DtvrView.TfEditor.round(Math.min(1, Math.max(0, a)));
    this.draw();
    this.notifySelection();
  }

  onUp(event) {
    if (!this.drag || event.pointerId !== this.drag.id) return;
    this.drag = null;
    this.host.setInteracting(false);
    this.host.send(this.points, false);
  }

  removeAt(event) {
    const index = this.pointNear(...this.eventPixel(event));
    if (index < 0 || this.points.length <= DtvrView.TfEditor.MIN_POINTS) return;
    this.points.splice(index, 1);
    this.select(Math.min(index, this.points.length - 1));
    this.host.send(this.points, false);
  }

  removeSelected() {
    if (this.selected < 0 || this.points.length <= DtvrView.TfEditor.MIN_POINTS) return;
    this.points.splice(this.selected, 1);
    this.select(Math.min(this.selected, this.points.length - 1));
    this.host.send(this.points, false);
  }

  // Edits of the selected point from the colour and number inputs.
  editSelected(fields, interactive) {
    const point = this.points[this.selected];
    if (!point) return;
    if (fields.rgb) point.splice(1, 3, ...fields.rgb);
    const x = fields.x !== undefined ? fields.x : point[0];
    const a = fields.a !== undefined ? fields.a : point[4];
    this.moveSelected(x, a);
    this.host.send(this.points, interactive);
  }

  select(index) {
    this.selected = index;
    this.draw();
    this.notifySelection();
  }

  notifySelection() {
    const point = this.points[this.selected] || null;
    this.host.onSelect(point, this.hoverX, (x) => this.value(x));
  }

  // ---- drawing ----
  resize() {
    const dpr = window.devicePixelRatio || 1;
    this.canvas.width = Math.round(this.canvas.clientWidth * dpr);
    this.canvas.height = Math.round(this.canvas.clientHeight * dpr);
    this.draw();
  }

  draw() {
    const ctx = this.canvas.getContext('2d');
    const dpr = this.canvas.width / (this.canvas.clientWidth || 1);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, this.canvas.clientWidth, this.canvas.clientHeight);
    const p = this.plot();
    ctx.fillStyle = '#101318';
    ctx.fillRect(p.left, p.top, p.width, p.height);
    this.drawHistogram(ctx, p);
    if (this.points.length === 0) return;
    this.drawStrip(ctx, p);
    this.drawCurve(ctx);
    this.drawPoints(ctx);
  }

  // Log counts: a volume's background bin is often 1000x the interesting ones.
  drawHistogram(ctx, p) {
    if (!this.bins || this.bins.length === 0) return;
    const top = Math.log1p(Math.max(...this.bins)) || 1;
    const w = p.width / this.bins.length;
    ctx.fillStyle = '#3b4352';
    this.bins.forEach((count, i) => {
      const h = Math.log1p(count) / top * p.height;
      ctx.fillRect(p.left + i * w, p.top + p.height - h, Math.max(w, 1), h);
    });
  }

  drawStrip(ctx, p) {
    const gradient = ctx.createLinearGradient(p.left, 0, p.left + p.width, 0);
    const css = (rgb) => 'rgb(' + rgb.map((c) => Math.round(255 * Math.min(1, Math.max(0, c)))).join(',') + ')';
    gradient.addColorStop(0, css(this.sample(0).slice(0, 3)));
    this.points.forEach((pt) => gradient.addColorStop(pt[0], css(pt.slice(1, 4))));
    gradient.addColorStop(1, css(this.sample(1).slice(0, 3)));
    ctx.fillStyle = gradient;
    ctx.fillRect(p.left, p.strip, p.width, DtvrView.TfEditor.STRIP);
  }

  // Through the points themselves, so a step (two points at one x) shows as a vertical
  // edge. The curve is linear in a, so on the sqrt axis each segment is subdivided.
  drawCurve(ctx) {
    const pts = this.points;
    const pieces = this.opacityScale === 'sqrt' ? 24 : 1;
    const vertices = [[0, pts[0][4]]];
    pts.forEach((q, i) => {
      const p = pts[i - 1];
      for (let k = 1; p && k < pieces; k++) {
        const t = k / pieces;
        vertices.push([p[0] + (q[0] - p[0]) * t, p[4] + (q[4] - p[4]) * t]);
      }
      vertices.push([q[0], q[4]]);
    });
    vertices.push([1, pts[pts.length - 1][4]]);
    ctx.strokeStyle = '#e8ecf2';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    vertices.forEach(([x, a], i) => {
      const [px, py] = this.toPixel(x, a);
      if (i === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
    });
    ctx.stroke();
    ctx.lineWidth = 1;
  }

  drawPoints(ctx) {
    this.points.forEach((pt, i) => {
      const [x, y] = this.toPixel(pt[0], pt[4]);
      ctx.beginPath();
      ctx.arc(x, y, i === this.selected ? 6 : 4.5, 0, 2 * Math.PI);
      ctx.fillStyle = 'rgb(' + pt.slice(1, 4).map((c) => Math.round(255 * Math.min(1, c))).join(',') + ')';
      ctx.fill();
      ctx.strokeStyle = i === this.selected ? '#ffd75e' : '#0b0d10';
      ctx.lineWidth = 2;
      ctx.stroke();
      ctx.lineWidth = 1;
    });
  }

  // Four decimals are far below what the eye or the renderer resolves, and keep patches short.
  static round(x) {
    return Math.round(x * 1e4) / 1e4;
  }
};
