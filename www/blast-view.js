// <blast-view>: an embeddable blast widget. One ES module; each element owns its canvas, its
// GPU context and its animation loop, and releases them when removed from the document.
//
//   <script type="module" src="blast-view.js"></script>
//   <blast-view src="model.glb" pieces="86" autoplay controls></blast-view>
//
// Attributes: src (URL of a .glb/.gltf; the built-in teapot when absent), pieces, seed,
// blast ("x,y,z" in metres), params ("u=120; a=0.3", names as in parameter_table(); in
// relative mode values are the teapot's and scale with the model), mode ("relative" |
// "absolute"), units (the file's unit: "m" | "cm" | "mm" | "in"), time-scale ("model", the
// default: any model's blast plays at the teapot's pace; "real"; or simulated seconds per
// real second), backend ("auto" | "webgpu" | "webgl"), autoplay, controls.
// Methods: detonate(), reset(), load(urlOrBytesOrFile). Properties: params (object), view
// (the underlying BlastView, once ready), ready (a promise).
// Events: load (detail: model info), detonate, settled (all fragments at rest or out of
// view), error (detail.message).
import init, { BlastView, last_panic } from './pkg/blastfield.js';

let wasmReady = null;
const ensureWasm = () => (wasmReady ??= init());

const STYLE = `
:host { display: block; position: relative; width: 100%; height: 300px; contain: content; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; outline: none; }
.bar { position: absolute; left: 8px; bottom: 8px; display: flex; gap: 6px; align-items: center; }
.pace { font: 11px system-ui, sans-serif; color: #ddd; text-shadow: 0 0 2px #000; }
.bar[hidden], .err[hidden] { display: none; }
button { font: 12px system-ui, sans-serif; padding: 3px 9px; border-radius: 4px; border: 1px solid #888; background: #2b2f36cc; color: #eee; cursor: pointer; }
.err { position: absolute; inset: auto 8px 8px 8px; padding: 6px 8px; font: 12px system-ui, sans-serif; color: #fff; background: #6b1f24e6; border-radius: 4px; white-space: pre-wrap; }
`;

const message = (e) => (e && e.message) ? e.message : String(e);

export class BlastViewElement extends HTMLElement {
  static observedAttributes = ['src', 'pieces', 'seed', 'blast', 'params', 'mode', 'units', 'time-scale', 'backend', 'controls', 'autoplay'];
  /** Elements currently holding a live view (for leak checks). */
  static live = 0;

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style><canvas part="canvas"></canvas>
      <div class="bar" part="controls" hidden><button data-act="detonate">Detonate</button><button data-act="reset">Reset</button><span class="pace" part="pace"></span></div>
      <div class="err" part="error" hidden></div>`;
    this._bar = root.querySelector('.bar');
    this._err = root.querySelector('.err');
    this._pace = root.querySelector('.pace');
    this._bar.addEventListener('click', (e) => {
      const act = e.target?.dataset?.act;
      if (act === 'detonate') this.detonate();
      else if (act === 'reset') this.reset();
    });
    this._view = null;
    this._raf = 0;
    this._generation = 0;
    this._settled = false;
  }

  /** The BlastView once the element is ready, else null. */
  get view() { return this._view; }

  /** Resolves when the current model is loaded (rejects on failure). */
  get ready() { return this._ready ?? Promise.reject(new Error('not connected')); }

  connectedCallback() {
    this._bar.hidden = !this.hasAttribute('controls');
    this._ready = this._start();
    this._ready.catch(() => {}); // reported through the error event
  }

  disconnectedCallback() {
    this._stop();
  }

  attributeChangedCallback(name, oldValue, value) {
    if (!this._view || oldValue === value) return;
    if (name === 'controls') this._bar.hidden = value === null;
    else if (name === 'backend') { this._stop(); this._ready = this._start(); this._ready.catch(() => {}); }
    else if (name === 'src') this._ready = this.load(value ?? null);
    else if (name === 'pieces' || name === 'seed') this._guard(() => this._recut());
    else if (name === 'blast') this._guard(() => this._applyBlast());
    else if (name === 'params') this._guard(() => this._applyParams(parseParams(value ?? '')));
    else if (name === 'mode') this._guard(() => { this._view.set_mode(value || 'relative'); });
    else if (name === 'units') this._guard(() => { this._view.set_units(value || 'm'); this._applyBlast(); this._applyPace(); });
    else if (name === 'time-scale') this._guard(() => this._applyPace());
  }

  /** Sets off the blast (from the start if it already ran). */
  detonate() {
    if (!this._view) return;
    this._view.detonate();
    this._settled = false;
    this.dispatchEvent(new CustomEvent('detonate'));
  }

  /** Puts the fragments back. */
  reset() { this._view?.reset(); this._settled = false; }

  /** The current simulation parameters as an object. */
  get params() {
    const out = {};
    if (!this._view) return out;
    for (const p of this._table) out[p.name] = this._view.param(p.name);
    return out;
  }

  /** Applies parameters from an object; throws (and fires `error`) on an invalid value. */
  set params(obj) { this._guard(() => this._applyParams(Object.entries(obj ?? {}))); }

  /** Loads a model from a URL, bytes (ArrayBuffer / typed array) or a File; null → teapot. */
  async load(source) {
    try {
      if (!this._view) throw new Error('the widget is not connected');
      let info;
      this._configureCut();
      if (source === null || source === undefined || source === '') {
        info = this._view.load_teapot();
      } else {
        let name = 'model.glb', bytes, names = [], extra = [];
        if (typeof source === 'string') {
          const url = new URL(source, document.baseURI);
          const res = await fetch(url);
          if (!res.ok) throw new Error(`${source}: HTTP ${res.status}`);
          bytes = new Uint8Array(await res.arrayBuffer());
          name = decodeURIComponent(url.pathname.split('/').pop() || name);
          if (/\.gltf$/i.test(name)) {
            const json = JSON.parse(new TextDecoder().decode(bytes));
            names = [...(json.buffers || []), ...(json.images || [])].map((b) => b.uri).filter((u) => u && !u.startsWith('data:'));
            extra = await Promise.all(names.map(async (u) => {
              const r = await fetch(new URL(u, url));
              if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
              return new Uint8Array(await r.arrayBuffer());
            }));
          }
        } else if (typeof File !== 'undefined' && source instanceof File) {
          name = source.name;
          bytes = new Uint8Array(await source.arrayBuffer());
        } else {
          bytes = source instanceof Uint8Array ? source : new Uint8Array(source.buffer ?? source);
        }
        info = this._view.load_gltf(name, bytes, names, extra);
      }
      this._err.hidden = true;
      this._applyBlast();
      this._applyPace();
      this.dispatchEvent(new CustomEvent('load', { detail: info }));
      if (this.hasAttribute('autoplay')) this.detonate();
      return info;
    } catch (e) {
      this._fail(e);
      throw e;
    }
  }

  async _start() {
    const generation = ++this._generation;
    const canvas = this.shadowRoot.querySelector('canvas');
    try {
      await ensureWasm();
      this._resize(canvas);
      const view = await BlastView.create(canvas, this.getAttribute('backend') || 'auto');
      if (generation !== this._generation || !this.isConnected) { view.free(); return; }
      this._view = view;
      BlastViewElement.live++;
      this._table = (await import('./pkg/blastfield.js')).parameter_table();
      this._observer = new ResizeObserver(() => this._resize(canvas));
      this._observer.observe(this);
      this._wirePointer(canvas);
      if (this.hasAttribute('units')) view.set_units(this.getAttribute('units'));
      if (this.hasAttribute('mode')) view.set_mode(this.getAttribute('mode'));
      this._applyParams(parseParams(this.getAttribute('params') ?? ''));
      const loop = (t) => {
        if (!this._view) return;
        try {
          this._view.frame(t);
        } catch (e) { this._fail(e); return; }
        if (this._view.settled() && !this._settled) { this._settled = true; this.dispatchEvent(new CustomEvent('settled')); }
        this._raf = requestAnimationFrame(loop);
      };
      this._raf = requestAnimationFrame(loop);
      await this.load(this.getAttribute('src'));
    } catch (e) {
      this._fail(e);
      throw e;
    }
  }

  _stop() {
    this._generation++;
    cancelAnimationFrame(this._raf);
    this._raf = 0;
    this._observer?.disconnect();
    this._observer = null;
    this._unwire?.();
    this._unwire = null;
    if (this._view) {
      this._view.free();
      this._view = null;
      BlastViewElement.live--;
    }
    // A fresh canvas for the next start: the old one, and its GL/WebGPU context, become
    // garbage with the freed view. (Forcing WEBGL_lose_context here would fire the context's
    // lost event into the already freed renderer.)
    const old = this.shadowRoot.querySelector('canvas');
    const fresh = document.createElement('canvas');
    fresh.setAttribute('part', 'canvas');
    old.replaceWith(fresh);
  }

  _resize(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    const [cw, ch] = this._view ? this._view.resize(w, h) : [w, h];
    canvas.width = cw; canvas.height = ch;
  }

  _wirePointer(canvas) {
    let drag = null;
    const down = (e) => { canvas.setPointerCapture(e.pointerId); drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey }; };
    const move = (e) => {
      if (!drag || !this._view) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) this._view.pan(dx / canvas.clientHeight, dy / canvas.clientHeight); else this._view.orbit(dx, dy);
    };
    const up = () => { drag = null; };
    const wheel = (e) => { e.preventDefault(); this._view?.zoom(Math.exp(e.deltaY * 0.001)); };
    const menu = (e) => e.preventDefault();
    canvas.addEventListener('pointerdown', down);
    canvas.addEventListener('pointermove', move);
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('wheel', wheel, { passive: false });
    canvas.addEventListener('contextmenu', menu);
    this._unwire = () => {
      canvas.removeEventListener('pointerdown', down);
      canvas.removeEventListener('pointermove', move);
      canvas.removeEventListener('pointerup', up);
      canvas.removeEventListener('wheel', wheel);
      canvas.removeEventListener('contextmenu', menu);
    };
  }

  _cut() {
    return [Number(this.getAttribute('pieces') ?? 86), Number(this.getAttribute('seed') ?? 1) >>> 0];
  }

  _configureCut() {
    const [pieces, seed] = this._cut();
    this._view.configure_cut(pieces, seed, false);
  }

  _recut() {
    const [pieces, seed] = this._cut();
    const info = this._view.set_pieces(pieces, seed, false);
    this.dispatchEvent(new CustomEvent('load', { detail: info }));
  }

  _applyBlast() {
    const b = this.getAttribute('blast');
    if (!b) return;
    const [x, y, z] = b.split(',').map(Number);
    this._view.set_blast(x, y, z);
  }

  /** Plays at the model's pace (default), real time, or a given rate; shows the factor. */
  _applyPace() {
    const a = (this.getAttribute('time-scale') ?? 'model').trim();
    if (a === 'model' || a === '') this._view.follow_model_time();
    else if (a === 'real') this._view.set_time_scale(1);
    else this._view.set_time_scale(Number(a));
    const rate = this._view.time_scale();
    this._pace.textContent = Math.abs(rate - 1) < 1e-3 ? '' : rate < 1 ? `slow motion × ${(1 / rate).toPrecision(3)}` : `fast forward × ${rate.toPrecision(3)}`;
  }

  _applyParams(entries) {
    for (const [name, value] of entries) this._view.set_param(name, Number(value));
  }

  _guard(f) {
    try { f(); } catch (e) { this._fail(e); throw e; }
  }

  _fail(e) {
    const panic = typeof last_panic === 'function' ? last_panic() : null;
    const text = panic ? `${message(e)} (internal error: ${panic})` : message(e);
    this._err.textContent = text;
    this._err.hidden = false;
    this.dispatchEvent(new CustomEvent('error', { detail: { message: text } }));
  }
}

/** "u=120; a=0.3" → [["u", "120"], ["a", "0.3"]] */
function parseParams(text) {
  return text.split(/[;,]/).map((s) => s.trim()).filter(Boolean).map((s) => {
    const i = s.indexOf('=');
    if (i < 0) throw new Error(`params: "${s}" is not name=value`);
    return [s.slice(0, i).trim(), s.slice(i + 1).trim()];
  });
}

if (!customElements.get('blast-view')) customElements.define('blast-view', BlastViewElement);
