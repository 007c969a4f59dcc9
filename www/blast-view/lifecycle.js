// The life of a <blast-view>'s view: started on connection (once the element is in sight),
// stopped on removal (its GPU context, animation loop and worker state released), restarted by
// a backend change, dropped after a panic and resumed on a fresh instance (wasm.js).
//
// A view starts with the teapot whole (no cells, no shell: a fraction of a cut's time) and
// draws it at once; then it cuts the teapot, or loads the src attribute's model in the loading
// worker, and `ready` waits for that. Performance marks (DevTools' timeline,
// performance.getEntriesByType('mark')), each time a view starts, with detail.backend:
// blast-view:wasm (its build instantiated), blast-view:context (its GPU context made: adapter,
// device, pipelines), blast-view:model (the teapot built, whole), blast-view:first-frame (the
// first frame drawn), blast-view:ready (the model cut and in: `ready` resolves).
import { cutter } from '../cutter.js';
import { defaultOf } from './attributes.js';
import { elements, ensureWasm, hasWebGPU, liveBindings, liveViews, webgpuWorks } from './wasm.js';
import { nextTask } from '../util.js';
import { warmStepWorker } from './stepper.js';

/** Marks a step of a view's start in the page's performance timeline. */
export const mark = (name, backend) => {
  try { performance.mark(`blast-view:${name}`, { detail: { backend } }); } catch { /* no User Timing level 3 */ }
};

export const LifecycleMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._view = null;
    this._wasm = null; // the bindings (build and instance) the view lives in
    this._generation = 0; // counts starts and stops: work begun for an earlier one is dropped
    this._connected = false;
    this._ready = null;
    this._resumeState = null; // what a rebuild after a panic puts back
  }

  connectedCallback() {
    super.connectedCallback();
    this._connected = true;
    elements.add(this);
    this._restart();
  }

  disconnectedCallback() {
    this._connected = false;
    elements.delete(this);
    super.disconnectedCallback();
    this._stop();
  }

  _attributeChanged(name, value) {
    if (name === 'backend') { if (this._connected) { this._stop(); this._restart(); } }
    else super._attributeChanged(name, value);
  }

  /** The BlastView once the element is ready, else null. */
  get view() { return this._view; }

  /** Resolves when the current model is loaded (rejects on failure). */
  get ready() { return this._ready ?? Promise.reject(new Error('not connected')); }

  _restart(resume = null) {
    this._ready = this._start(resume);
    this._ready.catch(() => {}); // reported through the error event
  }

  /** Starts the view once the element is in sight (or near it): a view out of sight holds no
   *  GPU context. `resume`: what a rebuild after a panic puts back. */
  async _start(resume) {
    const generation = ++this._generation;
    try {
      const asked = this.backend || defaultOf('backend');
      if (asked === 'auto' && hasWebGPU) ensureWasm('webgpu').catch(() => {});
      const backend = asked === 'auto' ? (await webgpuWorks() ? 'webgpu' : 'webgl') : asked;
      // The CPU solver's step worker loads while the view starts.
      if (backend !== 'webgpu' || this.solver === 'cpu') warmStepWorker();
      const first = await ensureWasm(backend === 'webgpu' ? 'webgpu' : 'webgl');
      mark('wasm', backend);
      await this._untilSeen();
      if (generation !== this._generation || !this.isConnected) return undefined;
      const { wasm, context, drawn } = await this._firstContext(first, asked, backend);
      mark('context', drawn);
      // A model to load: the loading worker's build compiles while this one draws the teapot.
      if (this.src || resume?.file) cutter.warm();
      await nextTask();
      const view = wasm.BlastView.with_gpu_whole(context);
      mark('model', view.backend());
      this._firstFrame = true;
      if (generation !== this._generation || !this.isConnected || !liveBindings().includes(wasm)) { view.free(); return undefined; }
      this._wasm = wasm;
      this._view = view;
      this._adoptContext(view);
      liveViews.count++;
      this._startSettings(view);
      if (!this._inReach) this._hide(); // it went far out of sight while the context was made
      else if (this._visible) this._run();
    } catch (e) {
      this._fail(e);
      throw e;
    }
    const started = (info) => { if (generation === this._generation) mark('ready', this._view?.backend()); return info; };
    if (resume && resume.file !== undefined) {
      try { return started(await this._install(resume.file, generation, { resume })); } catch (e) { this._fail(e); throw e; }
    }
    // The teapot, whole until now, is cut here once it is on screen, before the view is ready
    // (a cut done after would undo a detonate() called at ready): the first cut of a fresh
    // instance takes about as long here as in a worker, which would first have to start.
    const src = this.src;
    if (!src) {
      try {
        const cut = !this._view.is_cut_as(...this._cut()) && 'recut';
        return started(await this._install(null, generation, { cut, after: this._drawnOnce().then(nextTask) }));
      } catch (e) {
        if (generation !== this._generation) return undefined; // removed or restarted meanwhile
        // A load asked for before the teapot was cut supersedes its cut: ready follows it.
        if (e?.name === 'AbortError') { await this._cutChain; return started(this._view?.model_info()); }
        this._fail(e);
        throw e;
      }
    }
    return started(await this.load(src)); // reports its own failure
  }

  _stop() {
    this._generation++;
    this.cancelLoad('the widget was removed');
    cutter.forget(this._slot);
    this._halt();
    this._endStepper();
    if (this._view) {
      this._view.free();
      this._view = null;
      this._wasm = null;
      liveViews.count--;
    }
    this._endGpu();
  }

  /** After a panic (`text`: the message to report) or before a restart (null): drops the view
   *  without running code in the old instance, keeping what a rebuild needs. */
  _crash(text) {
    if (this._view || this._loaded !== undefined) this._resumeState = { file: this._loaded, point: this._point };
    this._generation++;
    this.cancelLoad('the widget was restarted');
    this._halt();
    this._endStepper();
    if (this._view) {
      // free() would run the old instance's destructors; this only unregisters the wrapper.
      if (typeof this._view.__destroy_into_raw === 'function') this._view.__destroy_into_raw();
      this._view = null;
      this._wasm = null;
      liveViews.count--;
    }
    this._endGpu();
    if (text !== null) this._showError({ message: text, panic: true });
  }

  /** The rebuild on a fresh instance (see restartAll in wasm.js). */
  _resume() {
    if (!this._connected) return Promise.resolve();
    const resume = this._resumeState;
    this._resumeState = null;
    this._restart(resume);
    return this._ready;
  }
};
