// The demo page: loads the wasm module, creates a BlastView on the canvas, and wires the UI.
import init, { BlastView, parameter_table, unit_names, last_panic } from './pkg/blastfield.js';

const $ = (id) => document.getElementById(id);
const canvas = $('view');
const url = new URL(location.href);
const q = url.searchParams;
let view = null;
let running = true;

function showError(msg) {
  const panic = typeof last_panic === 'function' ? last_panic() : null;
  const text = panic ? `${msg}\n(internal error: ${panic})` : String(msg);
  $('error').textContent = text;
  $('error').hidden = false;
  window.blastfield.errors.push(text);
}
function clearError() { $('error').hidden = true; $('error').textContent = ''; }
function status(text) { $('status').textContent = text; }
const message = (e) => (e && e.message) ? e.message : String(e);
const nextFrame = () => new Promise((r) => requestAnimationFrame(() => r()));

window.blastfield = { errors: [], ready: false, frames: 0 };

function resize() {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  const [cw, ch] = view ? view.resize(w, h) : [w, h];
  canvas.width = cw;
  canvas.height = ch;
}

function syncBlastInputs() {
  const [x, y, z] = view.blast_point();
  $('bx').value = x.toFixed(3); $('by').value = y.toFixed(3); $('bz').value = z.toFixed(3);
}

function showModelInfo(info) {
  const warn = info.warnings.length ? ` — ${info.warnings.length} warning(s): ${info.warnings.join('; ')}` : '';
  $('model-info').textContent = `${info.name}: ${info.triangles.toLocaleString()} triangles, ${info.fragments} fragments` +
    (info.islands ? ` (${info.islands} islands)` : '') + warn;
}

async function applyTexture() {
  const bytes = view.texture_bytes();
  if (!bytes) return;
  try {
    const bitmap = await createImageBitmap(new Blob([bytes], { type: view.texture_mime() }));
    const c = new OffscreenCanvas(bitmap.width, bitmap.height);
    const g = c.getContext('2d');
    g.drawImage(bitmap, 0, 0);
    const img = g.getImageData(0, 0, bitmap.width, bitmap.height);
    if (!view.set_texture(img.width, img.height, new Uint8Array(img.data.buffer))) {
      showError(`the model's texture (${img.width}×${img.height}) is too large for this GPU; drawn without it`);
    }
  } catch (e) {
    showError(`the model's texture could not be decoded (${message(e)}); drawn without it`);
  }
}

// ---- Loading models -------------------------------------------------------------------

async function loadFiles(files) {
  files = [...files];
  const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name));
  if (!main) { showError('choose a .glb or .gltf file (with its .bin and images for a .gltf)'); return; }
  const others = files.filter((f) => f !== main);
  status(`Loading ${main.name} (${(main.size / 1048576).toFixed(1)} MB)…`);
  try {
    const bytes = new Uint8Array(await main.arrayBuffer());
    const extra = await Promise.all(others.map(async (f) => new Uint8Array(await f.arrayBuffer())));
    await loadBytes(main.name, bytes, others.map((f) => f.name), extra);
  } catch (e) { showError(message(e)); }
}

async function loadBytes(name, bytes, names = [], extra = []) {
  status(`Cutting ${name}…`);
  await nextFrame(); await nextFrame(); // let the status paint before the (synchronous) cut
  try {
    const info = view.load_gltf(name, bytes, names, extra);
    clearError();
    showModelInfo(info);
    refreshParams();
    applyPlayback();
    syncBlastInputs();
    if (info.texture) await applyTexture();
    window.blastfield.model = info;
  } catch (e) {
    showError(message(e));
  } finally {
    statusLine();
  }
}

async function loadUrl(modelUrl) {
  status(`Fetching ${modelUrl}…`);
  try {
    const res = await fetch(modelUrl);
    if (!res.ok) throw new Error(`${modelUrl}: HTTP ${res.status} ${res.statusText}`);
    const bytes = new Uint8Array(await res.arrayBuffer());
    const name = decodeURIComponent(new URL(modelUrl, location.href).pathname.split('/').pop() || 'model.glb');
    if (/\.gltf$/i.test(name)) {
      // Fetch the files a .gltf refers to, relative to it.
      const json = JSON.parse(new TextDecoder().decode(bytes));
      const uris = [...(json.buffers || []), ...(json.images || [])].map((b) => b.uri).filter((u) => u && !u.startsWith('data:'));
      const base = new URL(modelUrl, location.href);
      const extra = await Promise.all(uris.map(async (u) => {
        const r = await fetch(new URL(u, base));
        if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
        return new Uint8Array(await r.arrayBuffer());
      }));
      await loadBytes(name, bytes, uris, extra);
    } else {
      await loadBytes(name, bytes);
    }
  } catch (e) {
    showError(`could not load ${modelUrl}: ${message(e)}`);
    statusLine();
  }
}

// ---- Parameters -----------------------------------------------------------------------

const table = [];
function buildParams() {
  const form = $('params');
  for (const p of parameter_table()) {
    table.push(p);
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
    input.value = +view.param(p.name).toPrecision(6);
    const eff = document.createElement('span');
    eff.className = 'effective';
    eff.id = `e-${p.name}`;
    const msg = document.createElement('div');
    msg.className = 'msg';
    input.addEventListener('change', () => setParam(p.name, input, row, msg));
    row.append(label, input, eff, msg);
    form.append(row);
  }
  refreshParams();
}

// The inputs show the values as set; beside each, in relative mode, the value this model
// actually uses (SI), when it differs.
function refreshParams() {
  const relative = view.mode() === 'relative';
  for (const p of table) {
    const input = $(`p-${p.name}`);
    if (document.activeElement !== input) input.value = +view.param(p.name).toPrecision(6);
    const eff = view.effective_param(p.name);
    const shown = relative && p.exponent !== 0 && p.name !== 'extent';
    $(`e-${p.name}`).textContent = shown || (relative && p.name === 'ground') ? `→ ${+eff.toPrecision(4)} ${p.unit}` : '';
  }
  const s = view.stats();
  $('mode').value = s.mode;
  $('units').value = s.units;
  $('mode-hint').textContent = relative
    ? `Values are for the teapot (0.41 m); this model is ${s.diagonal.toPrecision(3)} m across, so each scales with its unit (→ the value used here).`
    : `SI values used as they are for this ${s.diagonal.toPrecision(3)} m model.`;
}

// ---- Playback -------------------------------------------------------------------------

// The view plays at the model's own time scale × the speed slider (so any model's blast
// unfolds like the teapot's), or at real time × the slider.
function applyPlayback() {
  const speed = Number($('time-scale').value);
  const real = $('real-time').checked;
  const base = real ? 1 : view.model_time_scale();
  view.set_time_scale(base * speed);
  const rate = base * speed;
  const word = Math.abs(rate - 1) < 1e-3 ? 'real time' : rate < 1 ? `slow motion × ${(1 / rate).toPrecision(3)}` : `fast forward × ${rate.toPrecision(3)}`;
  const ts = view.model_time_scale();
  const d = view.stats().diagonal;
  $('time-scale-out').textContent = real || Math.abs(ts - 1) < 1e-3 ? word
    : `${word}: this ${d.toPrecision(3)} m model's blast at the teapot's pace`;
  window.blastfield.playback = { rate, word };
}

function setParam(name, input, row, msg) {
  const value = input.value.trim() === '' ? NaN : Number(input.value);
  try {
    view.set_param(name, value);
    row.classList.remove('invalid');
    msg.textContent = '';
    refreshParams();
    syncUrl();
  } catch (e) {
    row.classList.add('invalid');
    msg.textContent = message(e);
  }
}

function applyUrlParams() {
  for (const p of table) {
    const v = q.get(`p.${p.name}`);
    if (v === null) continue;
    const input = $(`p-${p.name}`);
    input.value = v;
    setParam(p.name, input, input.parentElement, input.parentElement.querySelector('.msg'));
  }
}

function syncUrl() {
  const u = new URL(location.href);
  for (const key of [...u.searchParams.keys()]) if (key.startsWith('p.')) u.searchParams.delete(key);
  for (const p of table) {
    const v = view.param(p.name);
    if (v !== undefined && Math.abs(v - p.default) > 1e-9 * Math.max(1, Math.abs(p.default))) u.searchParams.set(`p.${p.name}`, String(+v.toPrecision(6)));
  }
  if (view.mode() !== 'relative') u.searchParams.set('mode', view.mode()); else u.searchParams.delete('mode');
  if (view.units() !== 'm') u.searchParams.set('units', view.units()); else u.searchParams.delete('units');
  if ($('real-time').checked) u.searchParams.set('realtime', '1'); else u.searchParams.delete('realtime');
  u.searchParams.set('pieces', $('pieces').value);
  u.searchParams.set('seed', $('seed').value);
  if ($('use-parts').checked) u.searchParams.set('parts', '1'); else u.searchParams.delete('parts');
  const [x, y, z] = view.blast_point();
  u.searchParams.set('blast', [x, y, z].map((c) => c.toFixed(4)).join(','));
  history.replaceState(null, '', u);
}

// ---- Stats and the v(r) plot ----------------------------------------------------------

function statusLine() {
  status(`${view.backend().toUpperCase()} · ${view.adapter() || 'adapter name not disclosed by the browser'}`);
}

function updateStats() {
  const s = view.stats();
  window.blastfield.stats = s;
  const rows = [
    ['fps', s.fps.toFixed(0)], ['sim / step', `${s.stepMs.toFixed(2)} ms`], ['frame (CPU)', `${s.frameMs.toFixed(2)} ms`],
    ['fragments', `${s.moving} moving · ${s.resting} resting · ${s.fragments} total`], ['triangles', s.triangles.toLocaleString()],
    ['grid', `${s.grid}³`], ['time', `${s.time.toFixed(3)} s (model ${s.diagonal.toPrecision(3)} m, time scale ${s.modelTimeScale.toPrecision(3)})`], ['last cut', `${s.cutMs.toFixed(0)} ms`], ['backend', `${s.backend}`],
  ];
  $('stats').innerHTML = rows.map(([k, v]) => `<dt>${k}</dt><dd>${v}</dd>`).join('');
  $('pause').textContent = view.paused() ? 'Resume' : 'Pause';
}

function drawProfile() {
  const c = $('profile');
  const g = c.getContext('2d');
  const v = view.speed_profile(96);
  const max = Math.max(1e-3, ...v);
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = '#555'; g.beginPath(); g.moveTo(0, c.height - 12.5); g.lineTo(c.width, c.height - 12.5); g.stroke();
  g.strokeStyle = '#ff9d42'; g.lineWidth = 1.5; g.beginPath();
  v.forEach((s, i) => {
    const x = (i / (v.length - 1)) * c.width;
    const y = c.height - 12 - (s / max) * (c.height - 24);
    if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
  });
  g.stroke();
  g.fillStyle = '#9aa0a8'; g.font = '10px system-ui';
  g.fillText(`v(r) max ${max.toFixed(1)} m/s`, 4, 11);
  g.fillText(`r → ${view.grid_extent().toFixed(2)} m`, c.width - 64, c.height - 2);
}

// ---- Input ----------------------------------------------------------------------------

function wireInput() {
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture(e.pointerId);
    drag = { x: e.clientX, y: e.clientY, moved: 0, pan: e.button === 2 || e.shiftKey };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.moved += Math.abs(dx) + Math.abs(dy);
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) view.pan(dx / canvas.clientHeight, dy / canvas.clientHeight); else view.orbit(dx, dy);
  });
  canvas.addEventListener('pointerup', (e) => {
    if (drag && drag.moved < 4 && !drag.pan) {
      const r = canvas.getBoundingClientRect();
      if (view.pick(e.clientX - r.left, e.clientY - r.top, r.width, r.height)) { syncBlastInputs(); syncUrl(); }
    }
    drag = null;
  });
  canvas.addEventListener('wheel', (e) => { e.preventDefault(); view.zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });

  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'checkbox' && e.target.type !== 'range') return;
    if (e.code === 'Space') { e.preventDefault(); view.detonate(); }
    else if (e.key === 'r' || e.key === 'R') view.reset();
    else if (e.key === 'p' || e.key === 'P') view.set_paused(!view.paused());
    else if (e.key === 's' || e.key === 'S') view.step_once();
  });
  $('detonate').onclick = () => view.detonate();
  $('reset').onclick = () => view.reset();
  $('pause').onclick = () => view.set_paused(!view.paused());
  $('step').onclick = () => { view.set_paused(true); view.step_once(); };
  $('time-scale').oninput = applyPlayback;
  $('real-time').onchange = () => { applyPlayback(); syncUrl(); };
  for (const u of unit_names()) $('units').add(new Option(u, u));
  $('mode').onchange = () => {
    try { view.set_mode($('mode').value); clearError(); } catch (e) { showError(message(e)); }
    refreshParams(); syncUrl();
  };
  $('units').onchange = async () => {
    status('Cutting…'); await nextFrame(); await nextFrame();
    try { view.set_units($('units').value); clearError(); syncBlastInputs(); } catch (e) { showError(message(e)); }
    refreshParams(); applyPlayback(); syncUrl(); statusLine();
  };
  $('place').onclick = () => {
    try { view.set_blast(Number($('bx').value), Number($('by').value), Number($('bz').value)); clearError(); syncUrl(); }
    catch (e) { showError(message(e)); }
  };
  $('teapot').onclick = async () => {
    status('Cutting the teapot…'); await nextFrame(); await nextFrame();
    try { showModelInfo(view.load_teapot()); syncBlastInputs(); clearError(); refreshParams(); applyPlayback(); } catch (e) { showError(message(e)); }
    url.searchParams.delete('model'); history.replaceState(null, '', url); statusLine();
  };
  $('file').onchange = (e) => loadFiles(e.target.files);
  $('bake').onclick = async () => {
    status('Baking 3 s at 30 fps…'); await nextFrame(); await nextFrame();
    try {
      const bytes = view.bake_glb(3, 30);
      const a = document.createElement('a');
      a.href = URL.createObjectURL(new Blob([bytes], { type: 'model/gltf-binary' }));
      a.download = 'blast.glb';
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
      window.blastfield.bakedBytes = bytes.length;
    } catch (e) { showError(message(e)); }
    statusLine();
  };
  $('recut').onclick = async () => {
    status('Cutting…'); await nextFrame(); await nextFrame();
    try {
      showModelInfo(view.set_pieces(Number($('pieces').value), Number($('seed').value) >>> 0, $('use-parts').checked));
      clearError(); refreshParams(); syncUrl();
    } catch (e) { showError(message(e)); }
    statusLine();
  };
  for (const box of document.querySelectorAll('[data-toggle]')) {
    box.onchange = () => view.set_toggle(box.dataset.toggle, box.checked);
  }
  $('defaults').onclick = () => {
    if (view.mode() !== 'relative') { view.set_mode('relative'); }
    for (const p of table) {
      const input = $(`p-${p.name}`);
      input.value = +p.default.toPrecision(6);
      setParam(p.name, input, input.parentElement, input.parentElement.querySelector('.msg'));
    }
  };
  $('share').onclick = () => { syncUrl(); navigator.clipboard?.writeText(location.href).catch(() => {}); };

  const stage = $('stage');
  stage.addEventListener('dragover', (e) => { e.preventDefault(); $('drop-hint').hidden = false; });
  stage.addEventListener('dragleave', () => { $('drop-hint').hidden = true; });
  stage.addEventListener('drop', (e) => { e.preventDefault(); $('drop-hint').hidden = true; loadFiles(e.dataTransfer.files); });
}

// ---- Start ----------------------------------------------------------------------------

function loop(t) {
  if (!running) return;
  try {
    view.frame(t);
    window.blastfield.frames += 1;
  } catch (e) {
    showError(message(e));
    running = false;
    return;
  }
  requestAnimationFrame(loop);
}

async function main() {
  try {
    await init();
  } catch (e) {
    showError(`the WebAssembly module failed to load: ${message(e)}`);
    return;
  }
  resize();
  const backend = q.get('backend') || 'auto';
  status(`Starting (${backend})…`);
  try {
    view = await BlastView.create(canvas, backend);
  } catch (e) {
    showError(`could not start the renderer: ${message(e)}`);
    status('No renderer');
    return;
  }
  window.blastfield.view = view;
  resize();
  new ResizeObserver(resize).observe(canvas);
  statusLine();
  buildParams();
  wireInput();
  if (q.has('pieces')) $('pieces').value = q.get('pieces');
  if (q.has('seed')) $('seed').value = q.get('seed');
  if (q.get('parts') === '1') $('use-parts').checked = true;
  if (q.get('realtime') === '1') $('real-time').checked = true;
  if (q.has('units')) { try { view.set_units(q.get('units')); } catch (e) { showError(message(e)); } }
  if (q.has('mode')) { try { view.set_mode(q.get('mode')); } catch (e) { showError(message(e)); } }
  applyUrlParams();
  refreshParams();
  applyPlayback();
  if (q.has('pieces') || q.has('seed') || q.has('parts')) {
    try { showModelInfo(view.set_pieces(Number($('pieces').value), Number($('seed').value) >>> 0, $('use-parts').checked)); }
    catch (e) { showError(message(e)); }
  } else {
    showModelInfo(view.model_info());
  }
  if (q.has('model')) await loadUrl(q.get('model'));
  if (q.has('blast')) {
    const [x, y, z] = q.get('blast').split(',').map(Number);
    try { view.set_blast(x, y, z); } catch (e) { showError(message(e)); }
  }
  syncBlastInputs();
  setInterval(updateStats, 250);
  setInterval(drawProfile, 100);
  updateStats();
  requestAnimationFrame((t) => {
    loop(t);
    window.blastfield.firstFrameMs = performance.now();
    window.blastfield.ready = true;
    if (q.get('autoplay') === '1') view.detonate();
  });
}

main();
