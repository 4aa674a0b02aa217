// The page's main: the WebSocket connection, the scene's working copy, frames onto the
// view canvas, the error line, downloads, and window.dtvr for tests and measurements.
'use strict';

// A block, not a function: its declarations stay out of the global scope.
{
  const api = DtvrView.api;
  const MAX_FRAMES = 200;
  // After the page's last patch, the server's scene messages still describe older states
  // for a moment; adopting them then would make sliders and points jump back.
  const SETTLE_MS = 250;

  const state = {
    scene: null,          // the server's scene plus the page's own patches since
    serverScene: null,    // the newest scene the server sent
    info: null,
    initialCamera: null,  // what "reset camera" goes back to
    interacting: false,
    lastSentAt: -Infinity,
    adoptTimer: null,
    frames: [],
    errors: {fatal: null, connection: null, error: null},  // most serious first
    lastError: null,
    connected: false,
    socket: null,
    pendingFrame: null,   // the frame message whose image is the next binary message
    imagesReceived: 0,    // counts in arrival order (a restarted server counts frames anew)
    lastDrawnImage: 0,
  };

  const element = (id) => document.getElementById(id);
  // Set in start(): the scripts may run before the parser has reached the body.
  let canvas, stats, controls, tfEditor, lightWidget;

  // ---- the error line ----
  function showError(text, kind) {
    state.errors[kind] = text;
    state.lastError = text;
    renderErrors();
  }

  function clearError(kind) {
    if (state.errors[kind] === null) return;
    state.errors[kind] = null;
    renderErrors();
  }

  function renderErrors() {
    const kind = Object.keys(state.errors).find((k) => state.errors[k] !== null);
    const line = element('error');
    line.hidden = !kind;
    line.className = kind || '';
    line.textContent = kind ? state.errors[kind] : '';
  }

  function setBadge(text, kind) {
    const badge = element('connection');
    badge.textContent = text;
    badge.className = 'badge ' + kind;
  }

  // ---- connection ----
  function connect() {
    const socket = new WebSocket(api.wsUrl());
    socket.binaryType = 'blob';
    socket.onopen = () => {
      state.connected = true;
      clearError('connection');
      setBadge('connected', 'ok');
    };
    socket.onmessage = (event) => {
      if (typeof event.data === 'string') onMessage(JSON.parse(event.data));
      else onImage(event.data);
    };
    socket.onclose = onClose;
    state.socket = socket;
  }

  function onClose() {
    state.connected = false;
    state.pendingFrame = null;
    if (state.errors.fatal) return;  // the view has ended; nothing to come back to
    showError('connection lost — reconnecting…', 'connection');
    setBadge('disconnected', 'bad');
    setTimeout(connect, 2000);
  }

  function onMessage(message) {
    if (message.type === 'scene') onScene(message.scene);
    else if (message.type === 'frame') state.pendingFrame = message;
    else if (message.type === 'error') onPatchError(message.message);
    else if (message.type === 'fatal') onFatal(message.message);
  }

  // The server kept its scene, so the working copy goes back to it once input pauses.
  function onPatchError(text) {
    showError(text, 'error');
    if (state.serverScene) scheduleAdopt();
  }

  function onFatal(text) {
    showError('render ranks failed: ' + text, 'fatal');
    setBadge('ended', 'bad');
  }

  // ---- the scene ----
  function onScene(scene) {
    state.serverScene = scene;
    clearError('error');
    if (!state.scene) {
      state.initialCamera = structuredClone(scene.camera);
      adopt();
    } else {
      scheduleAdopt();
    }
  }

  function scheduleAdopt() {
    clearTimeout(state.adoptTimer);
    state.adoptTimer = setTimeout(() => {
      const quiet = performance.now() - state.lastSentAt >= SETTLE_MS;
      if (state.interacting || !quiet) scheduleAdopt();
      else adopt();
    }, SETTLE_MS);
  }

  function adopt() {
    state.scene = structuredClone(state.serverScene);
    refreshPanel();
  }

  function refreshPanel() {
    if (!state.scene) return;
    controls.show(state.scene);
    tfEditor.setPoints(state.scene.transfer_function.points);
    lightWidget.draw();
  }

  // Applies the patch to the working copy at once (the next drag step builds on it) and
  // sends it; t lets the frame that includes it report input-to-display latency.
  function sendPatch(patch, interactive) {
    if (!state.scene) return false;
    state.scene = DtvrView.mergePatch(state.scene, patch);
    state.lastSentAt = performance.now();
    refreshPanel();
    if (!state.connected) {
      showError('not connected: the change was not sent', 'error');
      return false;
    }
    state.socket.send(JSON.stringify({type: 'patch', patch, interactive: !!interactive, t: state.lastSentAt}));
    return true;
  }

  function setInteracting(on) {
    state.interacting = on;
  }

  // ---- frames ----
  function onImage(blob) {
    const header = state.pendingFrame;
    state.pendingFrame = null;
    if (!header) return;
    const arrival = ++state.imagesReceived;
    createImageBitmap(blob)
      .then((bitmap) => draw(header, bitmap, arrival))
      .catch(() => showError('frame ' + header.frame + ': the image could not be decoded', 'error'));
  }

  // Decoding is asynchronous, so a slow older frame must not overwrite a newer one.
  function draw(header, bitmap, arrival) {
    if (arrival <= state.lastDrawnImage) return bitmap.close();
    state.lastDrawnImage = arrival;
    if (canvas.width !== header.full_width || canvas.height !== header.full_height) {
      canvas.width = header.full_width;
      canvas.height = header.full_height;
      fitView();
    }
    const ctx = canvas.getContext('2d');
    ctx.imageSmoothingEnabled = true;
    ctx.imageSmoothingQuality = 'high';
    ctx.drawImage(bitmap, 0, 0, canvas.width, canvas.height);  // interactive frames upscale
    bitmap.close();
    recordFrame(header, performance.now());
  }

  function recordFrame(header, drawnAt) {
    const latency = typeof header.t === 'number' ? drawnAt - header.t : null;
    state.frames.push({frame: header.frame, quality: header.quality, t: header.t, drawnAt, latency,
                       width: header.width, height: header.height});
    if (state.frames.length > MAX_FRAMES) state.frames.shift();
    stats.record(header, drawnAt, latency);
    clearError('error');
  }

  // The canvas keeps the scene's image size; CSS scales it to fit the view area.
  function fitView() {
    const area = element('view-area');
    const margin = 16;
    const scale = Math.min((area.clientWidth - margin) / canvas.width, (area.clientHeight - margin) / canvas.height);
    canvas.style.width = Math.max(1, Math.floor(canvas.width * scale)) + 'px';
    canvas.style.height = Math.max(1, Math.floor(canvas.height * scale)) + 'px';
  }

  // ---- session info ----
  function volumeExtent() {
    const volume = state.info && state.info.volume;
    if (!volume) return null;
    return Math.hypot(...volume.dims.map((n, i) => n * volume.spacing[i]));
  }

  function minSpacing() {
    const volume = state.info && state.info.volume;
    return volume ? Math.min(...volume.spacing) : 1;
  }

  // Zoom stops short of the target and before the volume is a speck.
  function zoomLimits() {
    const camera = state.scene.camera;
    const size = volumeExtent() ||
      DtvrView.vec3.length(DtvrView.vec3.sub(state.initialCamera.eye, state.initialCamera.target));
    return camera.projection === 'orthographic'
      ? {min: size * 1e-3, max: size * 20}
      : {min: size * 0.01, max: size * 50};
  }

  function onInfo(info) {
    state.info = info;
    stats.setInfo(info);
    const spread = element('spread');
    spread.max = (20 * minSpacing()).toPrecision(3);
    spread.step = (minSpacing() / 50).toPrecision(3);
    element('info').textContent = describeInfo(info);
    refreshPanel();
  }

  function describeInfo(info) {
    const v = info.volume || {};
    return 'method   ' + info.method + '\nranks    ' + info.ranks + '\nbricks   ' + (info.bricks || []).join(' × ') +
      '\nvolume   ' + (v.dims || []).join(' × ') + ' voxels, spacing ' + (v.spacing || []).join(' × ') +
      '\ntarget   ' + info.frame_rate_target + ' fps\ndevices  ' + (info.devices || []).join('\n         ');
  }

  // ---- files ----
  async function downloadScene() {
    try {
      const scene = await api.getJson('/api/scene');
      const blob = new Blob([JSON.stringify(scene, null, 2) + '\n'], {type: 'application/json'});
      const link = document.createElement('a');
      link.href = URL.createObjectURL(blob);
      link.download = 'scene.json';
      link.click();
      setTimeout(() => URL.revokeObjectURL(link.href), 1000);
    } catch (e) {
      showError(e.message, 'error');
    }
  }

  // A loaded file is merged into the current scene (keys it does not name stay).
  async function loadScene(file) {
    try {
      const scene = await api.postJson('/api/scene', JSON.parse(await file.text()));
      onScene(scene);
      adopt();
    } catch (e) {
      showError(file.name + ': ' + e.message, 'error');
    }
  }

  function bindFiles() {
    element('download-png').href = api.url('/api/frame.png');
    element('download-exr').href = api.url('/api/frame.exr');
    element('download-scene').addEventListener('click', downloadScene);
    const input = element('load-scene');
    input.addEventListener('change', () => {
      if (input.files[0]) loadScene(input.files[0]);
      input.value = '';
    });
  }

  // ---- wiring ----
  function makeWidgets() {
    stats = new DtvrView.Stats(element('stats'));
    controls = new DtvrView.Controls({scene: () => state.scene, minSpacing, send: sendPatch});
    const interaction = {send: sendPatch, setInteracting};
    new DtvrView.CameraController(canvas, {...interaction,
      camera: () => state.scene.camera, light: () => state.scene.light,
      lightFollows: () => element('light-follow').checked, zoomLimits});
    lightWidget = new DtvrView.LightWidget(element('light'), element('light-readout'), {...interaction,
      camera: () => state.scene.camera, direction: () => state.scene.light.direction});
    tfEditor = new DtvrView.TfEditor(element('tf'), {setInteracting, onSelect: showTfSelection,
      send: (points, interactive) => sendPatch({transfer_function: {points}}, interactive)});
  }

  function bindTfInputs() {
    const rgb = () => {
      const hex = element('tf-color').value;
      return [1, 3, 5].map((i) => +(parseInt(hex.substr(i, 2), 16) / 255).toFixed(4));
    };
    element('tf-color').addEventListener('input', () => tfEditor.editSelected({rgb: rgb()}, true));
    element('tf-color').addEventListener('change', () => tfEditor.editSelected({rgb: rgb()}, false));
    element('tf-x').addEventListener('change', (e) => tfEditor.editSelected({x: +e.target.value}, false));
    element('tf-a').addEventListener('change', (e) => tfEditor.editSelected({a: +e.target.value}, false));
    element('tf-remove').addEventListener('click', () => tfEditor.removeSelected());
    element('tf-scale').addEventListener('change', (e) => tfEditor.setOpacityScale(e.target.value));
  }

  function showTfSelection(point, hoverX, value) {
    const hex = (c) => Math.round(255 * Math.min(1, Math.max(0, c))).toString(16).padStart(2, '0');
    const fields = {'tf-x': point && point[0], 'tf-a': point && point[4]};
    for (const [id, x] of Object.entries(fields)) {
      if (document.activeElement !== element(id)) element(id).value = point ? x : '';
    }
    if (point && document.activeElement !== element('tf-color')) {
      element('tf-color').value = '#' + point.slice(1, 4).map(hex).join('');
    }
    const selected = point ? 'point x ' + point[0].toFixed(3) + ' (' + value(point[0]).toPrecision(4) +
      ') · opacity ' + point[4].toFixed(3) : 'no point selected';
    const cursor = hoverX === null ? '' : '\ncursor x ' + hoverX.toFixed(3) + ' (' + value(hoverX).toPrecision(4) + ')';
    element('tf-readout').textContent = selected + cursor;
  }

  // For Selenium tests and measurements:
  //   scene        the page's working copy (the server's scene plus the page's patches)
  //   serverScene  the newest scene the server sent;  info  /api/info
  //   frames       the last 200 drawn: {frame, quality, t, drawnAt, latency, width, height}
  //                (drawnAt and t are performance.now() ms; latency = drawnAt - t, or null)
  //   lastError    the newest error text ever shown; shownError  what the line shows now
  //   connected    the WebSocket is open;  sendPatch(patch, interactive)  as the widgets do
  function exposeForTests() {
    window.dtvr = {
      get scene() { return state.scene; },
      get serverScene() { return state.serverScene; },
      get info() { return state.info; },
      frames: state.frames,
      get lastError() { return state.lastError; },
      get shownError() { return element('error').hidden ? null : element('error').textContent; },
      get connected() { return state.connected; },
      sendPatch,
    };
  }

  function start() {
    canvas = element('view');
    makeWidgets();
    bindTfInputs();
    bindFiles();
    element('reset-camera').addEventListener('click', () => sendPatch({camera: state.initialCamera}, false));
    element('show-stats').addEventListener('change', (e) => { element('stats').hidden = !e.target.checked; });
    new ResizeObserver(fitView).observe(element('view-area'));
    exposeForTests();
    connect();
    api.getJson('/api/info').then(onInfo).catch((e) => showError(e.message, 'error'));
    api.getJson('/api/histogram').then((h) => tfEditor.setHistogram(h)).catch((e) => showError(e.message, 'error'));
  }

  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
}
