// The panel's inputs, each bound to one scene key: shown from the page's working copy of
// the scene, and turned into merge patches. Sliders send interactive patches on `input`
// and a final non-interactive one on `change`; checkboxes, selects and number fields
// send one non-interactive patch on `change`.
'use strict';

// A block, not a function: its declarations stay out of the global scope.
{
DtvrView.Controls = class {
  static SCATTERING_DEFAULTS = {albedo: 0.8, indirect_attenuation: [0.3, 0.5, 0.8]};
  static IMAGE_SIZES = ['256', '512', '768', '1024'];

  // host: {scene(), minSpacing(), send(patch, interactive)}
  constructor(host) {
    this.host = host;
    this.views = [];            // functions scene -> void that show a key in its input
    this.lastScattering = null; // what "translucency on" restores
    this.bindCamera();
    this.bindLight();
    this.bindScattering();
    this.bindQuality();
    this.bindImage();
  }

  show(scene) {
    if (scene.light && scene.light.scattering) this.lastScattering = structuredClone(scene.light.scattering);
    this.views.forEach((view) => view(scene));
  }

  // ---- generic bindings ----
  slider(id, {get, patch, digits = 2, enabled = () => true}) {
    const el = document.getElementById(id);
    const out = document.getElementById(id + '-value');
    const format = (x) => { if (out) out.textContent = (+x).toFixed(digits); };
    el.addEventListener('input', () => { format(el.value); this.host.send(patch(+el.value), true); });
    el.addEventListener('change', () => this.host.send(patch(+el.value), false));
    this.views.push((scene) => {
      el.disabled = !enabled(scene);
      if (!el.matches(':active')) el.value = get(scene);
      format(el.value);
    });
  }

  checkbox(id, {get, patch}) {
    const el = document.getElementById(id);
    el.addEventListener('change', () => this.host.send(patch(el.checked), false));
    this.views.push((scene) => { el.checked = get(scene); });
  }

  // A number field or select; `patch` turns its text into a patch, or null when invalid.
  field(id, {get, patch, enabled = () => true}) {
    const el = document.getElementById(id);
    el.addEventListener('change', () => {
      const p = patch(el.value);
      if (p) this.host.send(p, false);
    });
    this.views.push((scene) => {
      el.disabled = !enabled(scene);
      if (document.activeElement !== el) el.value = get(scene);
    });
  }

  // ---- the scene's keys ----
  bindCamera() {
    this.slider('fov', {
      get: (s) => s.camera.fov_y_deg || 30, digits: 1,
      patch: (x) => ({camera: {fov_y_deg: x}}),
      enabled: (s) => s.camera.projection !== 'orthographic'});
  }

  bindLight() {
    this.slider('ambient', {get: (s) => s.light.ambient || 0, patch: (x) => ({light: {ambient: x}})});
  }

  scattering(scene) {
    const defaults = {...DtvrView.Controls.SCATTERING_DEFAULTS, spread: 2 * this.host.minSpacing()};
    return {...defaults, ...(this.lastScattering || {}), ...(scene.light.scattering || {})};
  }

  bindScattering() {
    const on = (s) => !!s.light.scattering;
    this.checkbox('translucency', {
      get: on,
      patch: (checked) => ({light: {scattering: checked ? this.scattering(this.host.scene()) : null}})});
    this.slider('albedo', {
      get: (s) => this.scattering(s).albedo, enabled: on,
      patch: (x) => ({light: {scattering: {albedo: x}}})});
    this.slider('spread', {
      get: (s) => this.scattering(s).spread, enabled: on,
      patch: (x) => ({light: {scattering: {spread: x}}})});
    ['r', 'g', 'b'].forEach((channel, k) => this.bindAttenuation(channel, k, on));
  }

  // indirect_attenuation is an array, which a merge patch replaces whole.
  bindAttenuation(channel, k, on) {
    this.slider('attenuation-' + channel, {
      get: (s) => this.scattering(s).indirect_attenuation[k], enabled: on,
      patch: (x) => {
        const rgb = [...this.scattering(this.host.scene()).indirect_attenuation];
        rgb[k] = x;
        return {light: {scattering: {indirect_attenuation: rgb}}};
      }});
    const out = document.getElementById('attenuation-value');
    this.views.push((s) => {
      out.textContent = this.scattering(s).indirect_attenuation.map((x) => x.toFixed(2)).join(' ');
    });
  }

  bindQuality() {
    const q = (s) => s.quality || {};
    const autoSpacing = (s) => q(s).slice_spacing === undefined || q(s).slice_spacing === 'auto';
    this.checkbox('slice-spacing-auto', {
      get: autoSpacing,
      patch: (auto) => ({quality: {slice_spacing: auto ? 'auto' : this.spacingGuess()}})});
    this.field('slice-spacing', {
      get: (s) => autoSpacing(s) ? '' : q(s).slice_spacing, enabled: (s) => !autoSpacing(s),
      patch: (text) => positive(text) ? {quality: {slice_spacing: +text}} : null});
    const hasTarget = (s) => typeof q(s).error_target === 'number';
    this.checkbox('error-target-on', {
      get: hasTarget,
      patch: (on) => ({quality: {error_target: on ? (+document.getElementById('error-target').value || 0.01) : null}})});
    this.field('error-target', {
      get: (s) => hasTarget(s) ? q(s).error_target : '', enabled: hasTarget,
      patch: (text) => (+text > 0 && +text < 1) ? {quality: {error_target: +text}} : null});
    this.bindLightResolution(q);
    this.checkbox('early-termination', {
      get: (s) => q(s).early_termination !== false,
      patch: (on) => ({quality: {early_termination: on}})});
  }

  spacingGuess() {
    const typed = document.getElementById('slice-spacing').value;
    return positive(typed) ? +typed : this.host.minSpacing() / 2;
  }

  bindLightResolution(q) {
    const select = document.getElementById('light-resolution');
    this.field('light-resolution', {
      get: (s) => {
        const n = String(q(s).light_resolution || 512);
        addOption(select, n, n);  // a scene's own resolution stays selectable
        return n;
      },
      patch: (text) => ({quality: {light_resolution: parseInt(text, 10)}})});
  }

  bindImage() {
    const size = (s) => ({w: s.image.width, h: s.image.height});
    const square = (s) => size(s).w === size(s).h && DtvrView.Controls.IMAGE_SIZES.includes(String(size(s).w));
    this.field('image-size', {
      get: (s) => square(s) ? String(size(s).w) : 'custom',
      patch: (text) => text === 'custom' ? null : {image: {width: +text, height: +text}}});
    const dimension = (key) => ({
      get: (s) => s.image[key],
      patch: (text) => wholeSize(text) ? {image: {[key]: +text}} : null});
    this.field('image-width', dimension('width'));
    this.field('image-height', dimension('height'));
  }
};

function positive(text) {
  return text !== '' && isFinite(+text) && +text > 0;
}

function wholeSize(text) {
  return Number.isInteger(+text) && +text >= 1 && +text <= 16384;
}

function addOption(select, value, label) {
  if ([...select.options].some((o) => o.value === value)) return;
  const option = document.createElement('option');
  option.value = value;
  option.textContent = label;
  select.appendChild(option);
}
}
