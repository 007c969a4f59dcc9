// The demo page: a control panel around one <blast-view> element (blast-view.js). The element
// loads models, decodes their textures, runs the frame loop and handles the pointer; this file
// only turns the panel's inputs and the URL into the element's attributes and method calls,
// and shows what the element reports (its events, `stats`, `speedProfile()`).
import { message } from './util.js';
import { showStats, drawProfile } from './stats.js';
import { defaultOf } from './blast-view/attributes.js';

const $ = (id) => document.getElementById(id);
const el = $('view');
const url = new URL(location.href);
const q = url.searchParams;

// For the tests and the benchmark: the live view and what the page saw.
window.blastfield = { errors: [], panics: [], ready: false, frames: 0, get view() { return el.view; } };

let panelReady = false; // the parameter form is built once the element has started
let inlineError = false; // a parameter's own message shows the error: not the alert as well
function showError(text) {
  $('error').textContent = text;
  $('error').hidden = false;
  window.blastfield.errors.push(text);
}
function clearError() { $('error').hidden = true; $('error').textContent = ''; }
function status(text) { $('status').textContent = text; }
const nextFrame = () => new Promise((r) => requestAnimationFrame(() => r()));
// Lets a status line paint before a long synchronous cut or bake.
const paint = async (text) => { status(text); await nextFrame(); await nextFrame(); };

function statusLine() {
  const s = el.stats;
  if (s) status(`${s.backend.toUpperCase()} · ${s.adapter || 'adapter name not disclosed by the browser'}`);
}

function syncBlastInputs() {
  const p = el.blastPoint;
  if (!p) return;
  $('bx').value = p[0].toFixed(3); $('by').value = p[1].toFixed(3); $('bz').value = p[2].toFixed(3);
}

function showModelInfo(info) {
  const warn = info.warnings.length ? ` — ${info.warnings.length} warning(s): ${info.warnings.join('; ')}` : '';
  $('model-info').textContent = `${info.name}: ${info.triangles.toLocaleString()} triangles, ${info.fragments} fragments` +
    (info.islands ? ` (${info.islands} islands)` : '') + warn;
}

// ---- Loading models (the element does the reading, fetching and texture decoding) ---------

async function loadModel(source, label) {
  clearError();
  await paint(`Loading ${label}…`);
  el.removeAttribute('blast'); // a new model starts from its own default blast point
  try { await el.load(source); } catch { /* shown through the error event */ }
  statusLine();
  syncUrl();
}

// ---- Parameters -----------------------------------------------------------------------

function buildParams() {
  const form = $('params');
  for (const p of el.parameterTable) {
    const row = document.createElement('div');
    row.className = 'param';
    row.title = p.doc;
    const label = document.createElement('label');
    label.htmlFor = `p-${p.name}`;
    label.innerHTML = `${p.name} <span class="unit">${p.unit}</span>`;
    const input = document.createElement('input');
    input.type = 'number';
    input.id = `p-${p.name}`;
    input.name = p.name;
    input.step = 'any';
    const eff = document.createElement('span');
    eff.className = 'effective';
    eff.id = `e-${p.name}`;
    const msg = document.createElement('div');
    msg.className = 'msg';
    input.addEventListener('change', () => {
      setParam(p.name, input.value, row, msg);
      syncUrl();
      // A value that re-cuts (the shell thickness) is in once the worker's cut is: then again.
      const asked = Number(input.value);
      if (Number.isFinite(asked) && Math.abs(el.params[p.name] - asked) > 1e-6 * Math.max(1, Math.abs(asked))) el.addEventListener('load', syncUrl, { once: true });
    });
    row.append(label, input, eff, msg);
    form.append(row);
  }
}

// The inputs show the values as set; beside each, in relative mode, the value this model
// actually uses (SI), when it differs.
function refreshParams() {
  const s = el.stats;
  if (!s || !panelReady) return;
  const relative = s.mode === 'relative';
  const values = el.params, effective = el.effectiveParams;
  for (const p of el.parameterTable) {
    const input = $(`p-${p.name}`);
    if (document.activeElement !== input && !input.closest('.param').classList.contains('invalid')) input.value = +values[p.name].toPrecision(6);
    const shown = relative && p.exponent !== 0 && p.name !== 'extent';
    $(`e-${p.name}`).textContent = shown || (relative && p.name === 'ground') ? `→ ${+effective[p.name].toPrecision(4)} ${p.unit}` : '';
  }
  $('mode').value = s.mode;
  $('units').value = s.units;
  // The teapot's size, the reference the relative values are for: the time scale is √(L / L_ref).
  const reference = s.diagonal / s.modelTimeScale ** 2;
  $('mode-hint').textContent = relative
    ? `Values are for the teapot (${reference.toPrecision(2)} m); this model is ${s.diagonal.toPrecision(3)} m across, so each scales with its unit (→ the value used here).`
    : `SI values used as they are for this ${s.diagonal.toPrecision(3)} m model.`;
}

function setParam(name, text, row, msg) {
  const value = text.trim() === '' ? NaN : Number(text);
  inlineError = true;
  try {
    el.params = { [name]: value };
    row.classList.remove('invalid');
    msg.textContent = '';
    refreshParams();
  } catch (e) {
    row.classList.add('invalid');
    msg.textContent = message(e);
  } finally {
    inlineError = false;
  }
}

// ---- Playback -------------------------------------------------------------------------

// The element plays at the model's own time scale (so any model's blast unfolds like the
// teapot's) or at real time, × the speed slider.
function applyPlayback() {
  el.timeScale = $('real-time').checked ? 'real' : 'model';
  el.speed = Number($('time-scale').value);
  showPlayback();
}

function showPlayback() {
  const s = el.stats;
  if (!s) return;
  const rate = s.timeScale;
  const word = Math.abs(rate - 1) < 1e-3 ? 'real time' : rate < 1 ? `slow motion × ${(1 / rate).toPrecision(3)}` : `fast forward × ${rate.toPrecision(3)}`;
  $('time-scale-out').textContent = $('real-time').checked || Math.abs(s.modelTimeScale - 1) < 1e-3 ? word
    : `${word}: this ${s.diagonal.toPrecision(3)} m model's blast at the teapot's pace`;
  window.blastfield.playback = { rate, word };
}

// ---- The URL: the element's attributes at start, the panel's state after each change ------

function applyUrl() {
  if (q.has('backend')) el.backend = q.get('backend');
  if (q.has('solver')) { $('solver').value = q.get('solver'); el.solver = q.get('solver'); }
  if (q.has('pieces')) { $('pieces').value = q.get('pieces'); el.pieces = q.get('pieces'); }
  if (q.has('seed')) { $('seed').value = q.get('seed'); el.seed = q.get('seed'); }
  if (q.get('parts') === '1') { $('use-parts').checked = true; el.parts = true; }
  if (q.get('realtime') === '1') { $('real-time').checked = true; el.timeScale = 'real'; }
  if (q.has('units')) el.units = q.get('units');
  if (q.has('mode')) el.mode = q.get('mode');
  const params = [...q.keys()].filter((k) => k.startsWith('p.')).map((k) => `${k.slice(2)}=${q.get(k)}`);
  if (params.length) el.params = params.join('; ');
  if (q.has('model')) el.src = q.get('model');
  if (q.has('blast')) el.blast = q.get('blast');
  if (q.get('autoplay') === '1') el.autoplay = true;
}

function syncUrl() {
  const s = el.stats;
  if (!s) return;
  const u = new URL(location.href);
  for (const key of [...u.searchParams.keys()]) if (key.startsWith('p.')) u.searchParams.delete(key);
  const values = el.params;
  for (const p of el.parameterTable) {
    const v = values[p.name];
    if (v !== undefined && Math.abs(v - p.default) > 1e-9 * Math.max(1, Math.abs(p.default))) u.searchParams.set(`p.${p.name}`, String(+v.toPrecision(6)));
  }
  // The URL lists what differs from the widget's defaults.
  if (s.mode !== defaultOf('mode')) u.searchParams.set('mode', s.mode); else u.searchParams.delete('mode');
  if (s.units !== defaultOf('units')) u.searchParams.set('units', s.units); else u.searchParams.delete('units');
  if ($('real-time').checked) u.searchParams.set('realtime', '1'); else u.searchParams.delete('realtime');
  if ($('solver').value !== defaultOf('solver')) u.searchParams.set('solver', $('solver').value); else u.searchParams.delete('solver');
  if (el.src) u.searchParams.set('model', el.src); else u.searchParams.delete('model');
  u.searchParams.set('pieces', $('pieces').value);
  u.searchParams.set('seed', $('seed').value);
  if ($('use-parts').checked) u.searchParams.set('parts', '1'); else u.searchParams.delete('parts');
  const [x, y, z] = el.blastPoint;
  u.searchParams.set('blast', [x, y, z].map((c) => c.toFixed(4)).join(','));
  history.replaceState(null, '', u);
}

// ---- The element's events ---------------------------------------------------------------

function wireElement() {
  el.addEventListener('error', (e) => {
    e.preventDefault(); // the page's own alert shows it
    if (e.detail.panic) showCrash(e.detail.message);
    else if (!inlineError) showError(e.detail.message);
  });
  el.addEventListener('load', (e) => {
    window.blastfield.model = e.detail;
    showModelInfo(e.detail);
    refreshParams();
    showPlayback();
  });
  el.addEventListener('blast-change', (e) => {
    syncBlastInputs();
    if (e.detail.reason === 'pick') syncUrl();
  });
  const pauseLabel = () => { $('pause').textContent = el.paused ? 'Resume' : 'Pause'; };
  el.addEventListener('pause', pauseLabel);
  el.addEventListener('play', pauseLabel);
  el.addEventListener('frame', () => { window.blastfield.frames += 1; });
}

// ---- A panic: the element rebuilds itself on a fresh module; Restart does it again -------

function showCrash(text) {
  $('crash-text').textContent = `${text}. The view was rebuilt from the panel's settings; Restart starts the module afresh again.`;
  $('crash').hidden = false;
  window.blastfield.panics.push(text);
}

function wireCrash() {
  $('restart').onclick = async () => {
    const El = customElements.get('blast-view');
    $('restart').disabled = true;
    try {
      if (await El.restart()) $('crash').hidden = true;
    } finally {
      $('restart').disabled = false;
      statusLine();
    }
  };
}

// ---- The panel ----------------------------------------------------------------------------

function wirePanel() {
  const togglePause = () => (el.paused ? el.play() : el.pause());
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'checkbox' && e.target.type !== 'range') return;
    if (e.target instanceof HTMLSelectElement) return;
    if (e.code === 'Space') { e.preventDefault(); el.detonate(); }
    else if (e.key === 'r' || e.key === 'R') el.reset();
    else if (e.key === 'p' || e.key === 'P') togglePause();
    else if (e.key === 's' || e.key === 'S') el.step();
    else if (e.key === 'f' || e.key === 'F') el.frameModel();
  });
  $('detonate').onclick = () => el.detonate();
  $('reset').onclick = () => el.reset();
  $('pause').onclick = togglePause;
  $('step').onclick = () => el.step();
  $('frame').onclick = () => el.frameModel();
  $('time-scale').oninput = applyPlayback;
  $('real-time').onchange = () => { applyPlayback(); syncUrl(); };
  $('solver').onchange = () => { clearError(); el.solver = $('solver').value; syncUrl(); };
  for (const u of el.unitNames) $('units').add(new Option(u, u));
  $('mode').onchange = () => {
    clearError();
    el.mode = $('mode').value;
    refreshParams(); syncUrl();
  };
  $('units').onchange = async () => {
    clearError();
    await paint('Cutting…');
    el.removeAttribute('blast'); // a model in other units is another size: its own default point
    // Re-cut in the loading worker: the load event refreshes the panel; the URL follows then.
    const cut = new Promise((res) => {
      const done = () => { for (const t of ['load', 'error', 'cancel']) el.removeEventListener(t, done); res(); };
      for (const t of ['load', 'error', 'cancel']) el.addEventListener(t, done);
    });
    el.units = $('units').value;
    await cut;
    syncUrl(); statusLine();
  };
  $('place').onclick = () => {
    clearError();
    el.blast = [$('bx').value, $('by').value, $('bz').value].map(Number).join(',');
    syncUrl();
  };
  $('teapot').onclick = () => loadModel(null, 'the teapot');
  $('file').onchange = (e) => { const files = [...e.target.files]; e.target.value = ''; loadModel(files, files.map((f) => f.name).join(', ')); };
  $('bake').onclick = async () => {
    await paint('Baking 3 s at 30 fps…');
    try {
      const blob = await el.bake(3, 30);
      const a = document.createElement('a');
      a.href = URL.createObjectURL(blob);
      a.download = 'blast.glb';
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
      window.blastfield.bakedBytes = blob.size;
    } catch { /* shown through the error event */ }
    statusLine();
  };
  $('recut').onclick = async () => {
    clearError();
    await paint('Cutting…');
    try {
      await el.recut({ pieces: Number($('pieces').value), seed: Number($('seed').value) >>> 0, parts: $('use-parts').checked });
    } catch { /* shown through the error event (a cancel is no error) */ }
    syncUrl(); statusLine();
  };
  // Checked again after the user moved the camera: back to the start view, following.
  $('follow').onchange = () => {
    el.follow = $('follow').checked ? 'blast' : 'off';
    if ($('follow').checked && !el.stats?.following) el.frameModel();
  };
  const toggles = [...document.querySelectorAll('[data-toggle]')];
  for (const box of toggles) {
    box.onchange = () => { el.show = toggles.filter((b) => b.checked).map((b) => b.dataset.toggle).join(' '); };
  }
  $('defaults').onclick = () => {
    el.mode = 'relative';
    for (const p of el.parameterTable) {
      const input = $(`p-${p.name}`);
      setParam(p.name, String(p.default), input.parentElement, input.parentElement.querySelector('.msg'));
    }
    refreshParams(); syncUrl();
  };
  $('share').onclick = () => { syncUrl(); navigator.clipboard?.writeText(location.href).catch(() => {}); };
}

// ---- Start ----------------------------------------------------------------------------

async function main() {
  wireElement();
  wireCrash();
  applyUrl();
  status(`Starting (${q.get('backend') || defaultOf('backend')})…`);
  try {
    await import('./blast-view.js'); // defines <blast-view>: the element starts with the attributes above
  } catch (e) {
    showError(`the widget failed to load: ${message(e)}`);
    return;
  }
  try { await el.ready; } catch { /* a model that failed leaves the teapot; reported already */ }
  if (!el.view) { status('No renderer'); return; }
  statusLine();
  buildParams();
  wirePanel();
  panelReady = true;
  refreshParams();
  showPlayback();
  showModelInfo(el.modelInfo);
  syncBlastInputs();
  const updateStats = () => showStats(el, $('stats'), $('follow'));
  setInterval(updateStats, 250);
  setInterval(() => drawProfile(el, $('profile')), 100);
  updateStats();
  el.addEventListener('frame', () => {
    window.blastfield.firstFrameMs = performance.now();
    window.blastfield.ready = true;
  }, { once: true });
}

main();
