// The server's HTTP/WebSocket API (view_protocol.md): every URL carries the page's token,
// and 400 answers are turned into the server's one-line message.
'use strict';

DtvrView.api = (function () {
  const token = new URLSearchParams(location.search).get('token') || '';

  function url(path) {
    return path + '?token=' + encodeURIComponent(token);
  }

  function wsUrl() {
    const scheme = location.protocol === 'https:' ? 'wss:' : 'ws:';
    return scheme + '//' + location.host + url('/api/ws');
  }

  // The server's {"error": "..."} body where it sent one, else the status line.
  async function failure(response) {
    const text = await response.text();
    try {
      return JSON.parse(text).error || text;
    } catch (e) {
      return text || response.status + ' ' + response.statusText;
    }
  }

  async function getJson(path) {
    const response = await fetch(url(path));
    if (!response.ok) throw new Error(path + ': ' + await failure(response));
    return response.json();
  }

  async function postJson(path, body) {
    const response = await fetch(url(path), {
      method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
    if (!response.ok) throw new Error(await failure(response));
    return response.json();
  }

  return {url, wsUrl, getJson, postJson};
})();

// RFC 7386 JSON merge patch, so the page's working copy of the scene follows its own
// patches at once instead of waiting for the server's echo (drags build on it).
DtvrView.mergePatch = function mergePatch(target, patch) {
  if (patch === null || typeof patch !== 'object' || Array.isArray(patch)) return structuredClone(patch);
  const out = (target && typeof target === 'object' && !Array.isArray(target)) ? {...target} : {};
  for (const [key, value] of Object.entries(patch)) {
    if (value === null) delete out[key];
    else out[key] = mergePatch(out[key], value);
  }
  return out;
};
