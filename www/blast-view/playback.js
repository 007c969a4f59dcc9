// The frame loop and the simulation clock of a <blast-view>: detonate(), reset(), pause(),
// play(), step(), the events of the same names, `frame` after each animation frame and
// `settled` once the debris is at rest; the pace (time-scale × speed, shown as a factor by the
// controls' pace label), and the element's own Detonate / Reset buttons (the controls
// attribute). A view redraws only when its picture changes; the loop runs only while the view
// is in sight and holds a GPU context.
import { panicked } from './wasm.js';
import { mark } from './lifecycle.js';
import { Stepper } from './stepper.js';

export const PlaybackMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._raf = 0;
    this._loopToken = 0;
    this._readyWaiters = new Set(); // _shown's checks, asked after each frame
    this._clockOffset = 0; // ms the loop was halted with the GPU kept: hidden from the clock
    this._haltedAt = null;
    this._firstFrame = false; // the next frame is the view's first (blast-view:first-frame)
    this._settled = false;
    this._bar.addEventListener('click', (e) => {
      const act = e.target?.dataset?.act;
      if (act === 'detonate') this.detonate();
      else if (act === 'reset') this.reset();
    });
  }

  connectedCallback() {
    super.connectedCallback();
    this._bar.hidden = !this.hasAttribute('controls');
  }

  _attributeChanged(name, value) {
    if (name === 'controls') this._bar.hidden = value === null;
    else if (name === 'time-scale' || name === 'speed') { if (this._view) this._attempt(() => this._applyPace()); }
    else super._attributeChanged(name, value);
  }

  get stats() { return this._view ? this._view.stats() : null; }
  get modelInfo() { return this._view ? this._view.model_info() : null; }
  get paused() { return this._view ? this._view.paused() : false; }

  /** Sets off the blast (from the start if it already ran). */
  detonate() {
    if (!this._view) return;
    const wasPaused = this._view.paused();
    this._view.detonate();
    this._settled = false;
    this.dispatchEvent(new CustomEvent('detonate'));
    if (wasPaused) this.dispatchEvent(new CustomEvent('play'));
  }

  /** Puts the fragments back. */
  reset() {
    if (!this._view) return;
    this._view.reset();
    this._settled = false;
    this.dispatchEvent(new CustomEvent('reset'));
  }

  /** Stops the simulation clock (the view still renders and can be orbited). */
  pause() {
    if (!this._view || this._view.paused()) return;
    this._view.set_paused(true);
    this.dispatchEvent(new CustomEvent('pause'));
  }

  /** Lets the simulation clock run again. */
  play() {
    if (!this._view || !this._view.paused()) return;
    this._view.set_paused(false);
    this.dispatchEvent(new CustomEvent('play'));
  }

  /** Pauses and advances the simulation by one fixed step (τ). */
  step() {
    if (!this._view) return;
    this.pause();
    this._settled = false;
    this._view.step_once();
  }

  /** Camera back to the start view of the model. */
  frameModel() { this._view?.frame_model(); }

  /** v(r) along +x from the blast point: {speeds (m/s), extent (m)}; null before start. */
  speedProfile(samples = 96) {
    if (!this._view) return null;
    return { speeds: this._view.speed_profile(samples), extent: this._view.grid_extent() };
  }

  /** The frame loop, while the view has a GPU context: draws, watches for a lost device and
   *  for a panic. */
  _run() {
    this._halt();
    if (this._haltedAt !== null) this._clockOffset += performance.now() - this._haltedAt;
    this._haltedAt = null;
    const token = this._loopToken;
    const loop = (t) => {
      const view = this._view;
      if (!view || token !== this._loopToken) return;
      try {
        if (view.gpu_lost()) { this._lost(); return; }
        view.frame(t - this._clockOffset);
        this._stepInWorker(view);
        const panic = this._wasm.last_panic();
        if (panic) { panicked(panic); return; }
        for (const k of [...this._readyWaiters]) k();
        if (this._firstFrame) { this._firstFrame = false; mark('first-frame', view.backend()); }
      } catch (e) { this._fail(e); return; }
      this._raf = requestAnimationFrame(loop);
      this.dispatchEvent(new CustomEvent('frame', { detail: { time: t } }));
      if (!this._settled && this._view?.settled()) { this._settled = true; this.dispatchEvent(new CustomEvent('settled')); }
    };
    this._raf = requestAnimationFrame(loop);
  }

  /** The CPU solver's steps go to a worker of the view's own from its first frame on the CPU
   *  solver (stepper.js); then this frame's requests are posted. */
  _stepInWorker(view) {
    if (!this._stepper && !this._noStepper && view.wants_worker()) {
      this._stepper = new Stepper(view, (why) => { console.warn(`blastfield: ${why}`); this._stepper = null; this._noStepper = true; });
      if (!this._stepper.worker) { this._stepper = null; this._noStepper = true; }
    }
    this._stepper?.post();
  }

  /** Ends the view's step worker (the view is being dropped). */
  _endStepper() {
    this._stepper?.stop();
    this._stepper = null;
    this._noStepper = false;
  }

  _halt() {
    if (this._raf) this._haltedAt ??= performance.now();
    this._loopToken++;
    cancelAnimationFrame(this._raf);
    this._raf = 0;
    for (const k of [...this._readyWaiters]) k();
  }

  /** Resolves once the view has drawn a frame (at once while it is not drawing). */
  _drawnOnce() {
    return new Promise((res) => {
      if (!this._raf) { res(); return; }
      const k = () => { this._readyWaiters.delete(k); res(); };
      this._readyWaiters.add(k);
    });
  }

  /** Resolves once the view's current cut is drawn (uploaded over as many frames as it takes),
   *  or at once while the view is not drawing (out of sight, no GPU context). */
  _shown(view) {
    return new Promise((res) => {
      const k = () => {
        if (this._view === view && this._raf && !view.model_ready()) return;
        this._readyWaiters.delete(k);
        res();
      };
      // Asked again right after each frame (the one that completes an upload does not draw,
      // so this resolves before the first, possibly long, draw of the new cut) and when the
      // loop halts.
      this._readyWaiters.add(k);
      k();
    });
  }

  /** Plays at the model's pace (default), real time, or a given rate, × speed; shows the factor. */
  _applyPace() {
    const a = this.timeScale.trim();
    const speed = this.speed;
    if (!(speed > 0)) throw new Error(`speed "${this.getAttribute('speed')}" must be a positive number`);
    if ((a === 'model' || a === '') && speed === 1) this._view.follow_model_time();
    else if (a === 'model' || a === '') this._view.set_time_scale(this._view.model_time_scale() * speed);
    else if (a === 'real') this._view.set_time_scale(speed);
    else this._view.set_time_scale(Number(a) * speed);
    const rate = this._view.time_scale();
    this._pace.textContent = Math.abs(rate - 1) < 1e-3 ? '' : rate < 1 ? `slow motion × ${(1 / rate).toPrecision(3)}` : `fast forward × ${rate.toPrecision(3)}`;
  }
};
