// The GPU context of a <blast-view>: made when the view starts, given up far out of sight,
// rebuilt when it comes back, and after a loss (a driver reset, the browser reclaiming it)
// rebuilt with the same simulation, camera and parameters. A lost context shows "GPU context
// lost — restoring…" over the canvas (part "notice") and fires gpu-lost, then gpu-restored.
// When no new context can be had, the notice says so and the element tries again every few
// seconds (BlastViewElement.gpuRetryMs) and on the next pointer or key press on it.
//
// Its life is a state machine (`_gpu`, one of GpuState), with these transitions:
//
//   NONE      → ACTIVE     the view starts on its first context
//   ACTIVE    → LOST       the device or the WebGL context is lost
//   ACTIVE    → RELEASED   far out of sight
//   LOST      → RELEASED   far out of sight
//   LOST      → RESTORING  the browser restored the context, gpuRetryMs passed, or a press
//   RELEASED  → RESTORING  back in sight
//   RESTORING → ACTIVE     a new context is made
//   RESTORING → LOST       none could be had (the notice says so; tried again later)
//   RESTORING → RELEASED   far out of sight meanwhile, or none could be had out of reach
//   RESTORING → its start  given up before a context was made (removed, out of reach)
//   any       → NONE       removed, restarted, or dropped after a panic
//
// While a rebuild hands the model's texture over, the state is ACTIVE and `_gpuTask` still
// runs: the frame loop starts when it ends.
import { ensureWasm } from './wasm.js';
import { message, nextTask } from '../util.js';

export const GpuState = Object.freeze({
  /** No view: not started, removed, or dropped after a panic. */
  NONE: 'none',
  /** The view holds a context and draws with it (while in sight). */
  ACTIVE: 'active',
  /** The context was lost; a new one is asked for on the browser's restore event, after
   *  gpuRetryMs, or on the user's next pointer or key press on the element. */
  LOST: 'lost',
  /** Given up far out of sight; a new one is made when the view comes back into sight. */
  RELEASED: 'released',
  /** A new context is being made for a lost or released view. */
  RESTORING: 'restoring',
});

/** BlastViewElement.gpuRetryMs: how long a lost view waits before it tries again by itself. */
export const gpuOptions = { retryMs: 3000 };

// Making a GPU context compiles the pipelines: seconds of main thread on a software rasteriser.
// One at a time, with a turn of the event loop between, keeps a page of many views responsive.
let gpuQueue = Promise.resolve();
function oneAtATime(f) {
  const run = gpuQueue.then(nextTask).then(f);
  gpuQueue = run.catch(() => {});
  return run;
}

export const GpuContextMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._gpu = GpuState.NONE;
    this._gpuTask = null; // the rebuild under way, until its texture is handed over
    this._retryTimer = 0;
    this._canvasBackend = null; // the backend of the context the canvas holds, once one is made
    this._observer = null; // the ResizeObserver of a started view
    // After a failed attempt at a new GPU context, the user's next action tries again.
    for (const type of ['pointerdown', 'keydown']) this.addEventListener(type, () => { if (this._gpu === GpuState.LOST) this._rebuildGpu(); });
  }

  /** The first context of a starting view, for `backend` on build `wasm` (`asked`: the
   *  backend attribute) → {wasm, context, drawn}: the build and backend it draws with. */
  async _firstContext(wasm, asked, backend) {
    let canvas = this._canvas();
    this._fit(canvas);
    try {
      return { wasm, drawn: backend, context: await oneAtATime(() => wasm.GpuContext.create(canvas, backend)) };
    } catch (e) {
      if (asked !== 'auto' || backend !== 'webgpu') throw e;
      // WebGPU has an adapter but no device or surface for this view: the WebGL2 build, on a
      // fresh canvas (one that held a WebGPU context takes no other).
      const webgl = await ensureWasm('webgl');
      canvas = this._freshCanvas();
      this._fit(canvas);
      return { wasm: webgl, drawn: 'webgl', context: await oneAtATime(() => webgl.GpuContext.create(canvas, 'webgl')) };
    }
  }

  /** The started view draws with the context it was made on; its canvas follows the box. */
  _adoptContext(view) {
    this._gpu = GpuState.ACTIVE;
    this._canvasBackend = view.backend();
    this._observer = new ResizeObserver(() => this._resize(this._canvas()));
    this._observer.observe(this);
  }

  /** The view is gone (removed, restarted, dropped after a panic): so is its context. */
  _endGpu() {
    this._observer?.disconnect();
    this._observer = null;
    clearTimeout(this._retryTimer);
    this._gpu = GpuState.NONE;
    this._gpuTask = null;
    this._notice.hidden = true;
    this._freshCanvas();
  }

  _canvas() { return this.shadowRoot.querySelector('canvas'); }

  /** Replaces the canvas by a fresh one, first freeing the old one's WebGL context at once (a
   *  browser keeps only about 16 alive; garbage collection would free it only later). Only a
   *  context fully made is lost so: one still being made would fail inside the module. */
  _freshCanvas() {
    const old = this._canvas();
    old._unwire?.();
    const gl = this._canvasBackend === 'webgl' ? old.getContext('webgl2') : null;
    if (gl && !gl.isContextLost()) gl.getExtension('WEBGL_lose_context')?.loseContext();
    this._canvasBackend = null;
    const fresh = document.createElement('canvas');
    fresh.setAttribute('part', 'canvas');
    old.replaceWith(fresh);
    this._wireCanvas(fresh);
    return fresh;
  }

  /** Sizes the drawing buffer to the canvas's size on screen (before a context is made). */
  _fit(canvas) {
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * dpr));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * dpr));
  }

  _resize(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    const [cw, ch] = this._view ? this._view.resize(w, h) : [w, h];
    if (canvas.width !== cw) canvas.width = cw;
    if (canvas.height !== ch) canvas.height = ch;
  }

  /** Into sight: the loop runs again, on a new context if the view had given its up; out of
   *  sight: it halts. */
  _sightChanged(visible) {
    if (!visible) this._halt();
    else if (this._gpu === GpuState.RELEASED) this._rebuildGpu();
    else if (this._gpu === GpuState.ACTIVE && !this._gpuTask) this._run();
  }

  /** Far out of sight: no simulation, no drawing, no GPU context. */
  _hide() {
    if (!this._view || this._gpu === GpuState.RELEASED) return;
    this._halt();
    clearTimeout(this._retryTimer);
    if (this._gpu === GpuState.ACTIVE) this._view.release_gpu();
    this._gpu = GpuState.RELEASED;
    this._notice.hidden = true;
    this._freshCanvas();
  }

  /** The device or the WebGL context was lost: drop the GPU side (the simulation stays) and
   *  make a new one, at once on WebGPU, on `webglcontextrestored` on WebGL (or after a while
   *  on a fresh canvas, if the browser does not restore it). */
  _lost() {
    if (!this._view || this._gpu !== GpuState.ACTIVE) return;
    this._halt();
    const backend = this._view.backend();
    this._view.mark_gpu_lost();
    this._view.release_gpu();
    this._gpu = GpuState.LOST;
    this._say('GPU context lost — restoring…');
    this.dispatchEvent(new CustomEvent('gpu-lost', { detail: { backend } }));
    if (backend === 'webgl') this._retryLater(); else this._rebuildGpu();
  }

  /** The browser restored the canvas's WebGL context: the view takes a new one. */
  _contextRestored() {
    if (this._gpu === GpuState.LOST) this._rebuildGpu();
  }

  _retryLater() {
    clearTimeout(this._retryTimer);
    this._retryTimer = setTimeout(() => { if (this._gpu === GpuState.LOST) this._rebuildGpu(); }, gpuOptions.retryMs);
  }

  _say(text) {
    this._notice.textContent = text;
    this._notice.hidden = false;
  }

  /** A new GPU context for the released or lost view: the same simulation, camera and
   *  parameters go on; the model's texture is decoded again. Resolves to whether it worked. */
  _rebuildGpu() {
    if (this._gpuTask || !this._view || this._gpu === GpuState.ACTIVE) return this._gpuTask ?? Promise.resolve(this._gpu === GpuState.ACTIVE);
    clearTimeout(this._retryTimer);
    const view = this._view, generation = this._generation, from = this._gpu;
    const current = () => generation === this._generation && this._view === view;
    this._gpu = GpuState.RESTORING;
    const task = (async () => {
      try {
        return await this._restore(view, current, from === GpuState.LOST);
      } finally {
        if (current() && this._gpu === GpuState.RESTORING) this._gpu = from; // given up before a context was made
      }
    })();
    this._gpuTask = task;
    task.finally(() => {
      if (this._gpuTask !== task) return;
      this._gpuTask = null;
      // Back in sight while an attempt was given up: one more, on the canvas now in place.
      if (current() && this._gpu === GpuState.RELEASED && this._visible) this._rebuildGpu();
    }).catch(() => {});
    return task;
  }

  /** The rebuild's work (see _rebuildGpu); `current()`: the view is still this element's. */
  async _restore(view, current, wasLost) {
    const wasm = this._wasm;
    let canvas = this._canvas();
    const gl = this._canvasBackend === 'webgl' ? canvas.getContext('webgl2') : null;
    if (gl?.isContextLost()) canvas = this._freshCanvas();
    this._fit(canvas);
    const backend = view.backend();
    let context;
    try {
      context = await oneAtATime(() => (current() && this._inReach ? wasm.GpuContext.create(canvas, backend) : null));
    } catch (e) {
      if (current()) this._gpuFailed(e);
      return false;
    }
    if (!context) return false; // went far out of sight while waiting
    // Removed, rebuilt, or the canvas swapped meanwhile (the view went far out of sight).
    if (!current() || this._canvas() !== canvas) { context.free(); return false; }
    this._canvasBackend = backend;
    const textured = view.restore_gpu(context);
    this._gpu = GpuState.ACTIVE;
    this._resize(canvas);
    const problem = textured ? await this._applyTexture(view) : null;
    if (!current() || this._gpu !== GpuState.ACTIVE) return false;
    if (!this._inReach) { this._hide(); return false; }
    this._notice.hidden = true;
    if (this._visible) this._run();
    if (wasLost) this.dispatchEvent(new CustomEvent('gpu-restored', { detail: { backend } }));
    if (problem) this._fail(problem);
    return true;
  }

  /** No new context could be had: say so, and try again in a few seconds or on the user's
   *  next pointer or key press on the element. */
  _gpuFailed(e) {
    if (!this._inReach) { this._gpu = GpuState.RELEASED; this._notice.hidden = true; return; }
    this._gpu = GpuState.LOST;
    this._say(`No GPU context could be had (${message(e)}). Trying again every few seconds — click or press a key here to try now.`);
    this._retryLater();
  }
};
