// The stats overlay: what the newest frame cost and how fresh it is, plus the session's
// layout from /api/info. fps counts frames drawn in the last second, so it reads 0 when
// the view is idle at full quality (nothing new to draw), not a stale rate.
'use strict';

DtvrView.Stats = class {
  constructor(element) {
    this.element = element;
    this.last = null;
    this.info = null;
    this.drawTimes = [];
    setInterval(() => this.render(), 500);  // keeps fps honest while no frames arrive
  }

  setInfo(info) {
    this.info = info;
    this.render();
  }

  // frame: the server's frame message; latency: ms from input to display, or null.
  record(frame, drawnAt, latency) {
    this.last = {frame, latency};
    this.drawTimes.push(drawnAt);
    this.render();
  }

  fps() {
    const since = performance.now() - 1000;
    this.drawTimes = this.drawTimes.filter((t) => t >= since);
    return this.drawTimes.length;
  }

  render() {
    const lines = this.last ? this.frameLines(this.last.frame, this.last.latency) : ['waiting for a frame…'];
    if (this.info) lines.push(DtvrView.Stats.layoutLine(this.info));
    this.element.innerHTML = lines.join('<br>');
  }

  frameLines(f, latency) {
    const ms = (x) => (typeof x === 'number' ? x.toFixed(1) : '–') + ' ms';
    const st = f.stats || {}, level = f.level || {};
    const quality = f.quality === 'full'
      ? '<span class="full">full</span>'
      : '<span class="interactive">interactive</span>';
    return [
      'frame ' + f.frame + ' · ' + quality + ' · scale ' + (level.scale ?? '–') +
        ' · spacing ×' + (level.spacing_factor ?? '–'),
      f.width + '×' + f.height + ' of ' + f.full_width + '×' + f.full_height,
      'shadow ' + ms(st.shadow_ms) + ' · render ' + ms(st.render_ms) + ' · composite ' + ms(st.composite_ms),
      'total ' + ms(st.frame_ms) + ' · slices ' + (st.slices ?? '–') + ' · samples ' + DtvrView.Stats.count(st.samples),
      this.fps() + ' fps · latency ' + (latency === null ? '–' : latency.toFixed(0) + ' ms'),
    ];
  }

  static layoutLine(info) {
    const bricks = (info.bricks || []).join('×');
    const devices = (info.devices || []).length;
    return info.ranks + (info.ranks === 1 ? ' rank' : ' ranks') + ' · bricks ' + bricks + ' · ' +
      devices + (devices === 1 ? ' device' : ' devices') + ' · ' + DtvrView.Stats.escape(info.method || '');
  }

  static escape(text) {
    const span = document.createElement('span');
    span.textContent = String(text);
    return span.innerHTML;
  }

  static count(n) {
    if (typeof n !== 'number') return '–';
    if (n >= 1e9) return (n / 1e9).toFixed(2) + ' G';
    if (n >= 1e6) return (n / 1e6).toFixed(2) + ' M';
    if (n >= 1e3) return (n / 1e3).toFixed(1) + ' k';
    return String(n);
  }
};
