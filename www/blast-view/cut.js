// The cut actions of a <blast-view>, off the page's thread: a load (a Draco file decoded there
// too), a re-cut, a change of units and one of the shell thickness are parsed and cut in the
// page's one loading worker (cutter.js, cut-worker.js, the core build ../pkg-core), one at a
// time per view, each from the view as the one before left it; the old scene runs until the
// new one is in. The cut is copied in, checked, simulated and uploaded a slice at a time, each
// its own task. A newer load supersedes one still waiting or running. The view builds hold no
// loader (half their size): where no module worker can run, the core build runs the same jobs
// on this thread. A cut that takes a moment shows its progress (part "progress") and a Cancel
// button (part "cancel").
import { cutter, cancelled } from '../cutter.js';
import { dracoJob } from './source.js';
import { message, yieldToPage } from '../util.js';

let nextSlot = 1;
// A cut taking longer than this shows its progress bar (a quick one would only flicker).
const PROGRESS_AFTER_MS = 150;
const STAGE = { load: 'Loading', cut: 'Cutting', units: 'Cutting', param: 'Cutting' };
// A cut from the worker is copied in slices of this many words, for at most STAGE_MS at a time.
const STAGE_SLICE = 1 << 19;
const STAGE_MS = 8;

export const CutMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._slot = nextSlot++; // this view's name for the loading worker
    this._cuts = new Set(); // the cut actions asked for and not yet finished (tickets)
    this._cutChain = Promise.resolve();
    this._paramCut = null; // [name, value] of a parameter re-cut waiting for the worker
    this._progress.querySelector('button').addEventListener('click', () => this.cancelLoad());
  }

  /** Stops the loads and cuts this view has asked for and not finished (the Cancel button):
   *  the scene it shows stays as it is, and their promises reject with an AbortError. */
  cancelLoad(why = 'the load was cancelled') {
    for (const ticket of [...this._cuts]) {
      ticket.cancelled = why;
      if (ticket.job) cutter.cancel(ticket.job, why);
    }
  }

  /** A cut action, done in the loading worker (or the core build on this thread where none
   *  can run; in place, a file excepted, where not even that can), one at a time
   *  per view, each from the view as the one before left it: `action` 'load' (`file`, or the
   *  teapot), 'cut' (the cut attributes), 'units' or 'param' (the shell thickness). A load
   *  supersedes what is still waiting. Resolves to the model info once installed; the old
   *  scene runs until then. */
  _cutAction(action, { file = null, units = '', here = false, after = null } = {}) {
    if (action === 'load') this.cancelLoad('superseded by a newer load');
    const ticket = { cancelled: null, job: null, here };
    this._cuts.add(ticket);
    // `after`: a promise to wait for first (a load asked for meanwhile supersedes this one).
    const run = () => (after ?? Promise.resolve()).then(() => this._cutNow(action, file, units, ticket));
    const done = this._cutChain.then(run, run);
    this._cutChain = done.catch(() => {});
    const end = () => { clearTimeout(ticket.timer); this._cuts.delete(ticket); this._showProgress(); };
    done.then(end, end);
    return done;
  }

  async _cutNow(action, file, units, ticket) {
    const info = await this._cutInstalled(action, file, units, ticket);
    await this._shown(this._view);
    return info;
  }

  async _cutInstalled(action, file, units, ticket) {
    const view = this._view;
    if (ticket.cancelled) throw cancelled(ticket.cancelled);
    if (!view) throw new Error('the widget was restarted while loading');
    if (action === 'load') this._configureCut();
    let request;
    if (action === 'param') {
      // The value asked for last; none once the chain got here, or one that no longer re-cuts.
      ticket.param = this._paramCut;
      this._paramCut = null;
      request = ticket.param && view.param_request(...ticket.param);
      if (!request) {
        if (ticket.param) view.set_param(...ticket.param);
        return view.model_info();
      }
    } else {
      request = view.cut_request(action, ...this._cut(), units);
    }
    const kind = action === 'load' ? (file ? 'gltf' : 'teapot') : 'recut';
    ticket.action = action;
    ticket.since = performance.now();
    ticket.fraction = 0;
    // Until the cut is in: copying, checking and uploading a large one take a while after
    // the worker is done.
    ticket.timer = setTimeout(() => { ticket.late = true; this._showProgress(); }, PROGRESS_AFTER_MS);
    let result = null;
    let inPlaceWhy = 'the loader runs only in the core build';
    try {
      const onProgress = (f) => {
        ticket.fraction = f;
        this.dispatchEvent(new CustomEvent('progress', { detail: { action, fraction: f } }));
        this._showProgress();
      };
      if (!ticket.here) {
        const { id, done } = cutter.run({ slot: this._slot, kind, request, file, draco: dracoJob(file), model: () => view.packed_model(), onProgress });
        ticket.job = id;
        result = await done;
      }
    } catch (e) {
      if (!e.inPlace) throw e;
      inPlaceWhy = message(e);
    } finally {
      ticket.job = null;
    }
    this._stillWanted(ticket, view);
    if (result) {
      const stage = await this._stage(result, () => !ticket.cancelled && this._view === view);
      this._stillWanted(ticket, view);
      try {
        // Checking (a part at a time), simulating and putting in place: each its own task.
        do { await this._turn(ticket, view); } while (!stage.check());
        await this._turn(ticket, view);
        view.build_cut(request, stage);
        await this._turn(ticket, view);
      } catch (e) {
        stage.free();
        throw e;
      }
      return view.install_cut(request, stage);
    }
    // Not even the core build could run: what needs no loader is done on this thread.
    if (action === 'load' && file) throw new Error(`${file.name} cannot be loaded: ${inPlaceWhy}`);
    if (action === 'load') return view.load_teapot();
    if (action === 'units') { view.set_units(units); return view.model_info(); }
    if (action === 'param') { view.set_param(...ticket.param); return view.model_info(); }
    return view.set_pieces(...this._cut());
  }

  /** Throws when the cut `ticket` stands for is no longer wanted in `view`. */
  _stillWanted(ticket, view) {
    if (ticket.cancelled) throw cancelled(ticket.cancelled);
    if (this._view !== view) throw new Error('the widget was restarted while loading');
  }

  /** A turn of the event loop between two steps of putting a cut in place; throws when the
   *  cut is no longer wanted then. */
  async _turn(ticket, view) {
    await yieldToPage();
    this._stillWanted(ticket, view);
  }

  /** Copies a packed cut from the worker into the view's instance a slice at a time, giving
   *  the page's thread back between slices (a million-triangle cut is about 200 MB); stops
   *  early (the stage freed) once `wanted()` is false. */
  async _stage(result, wanted) {
    const stage = new this._wasm.CutStage(result[0]);
    let t = performance.now();
    for (let i = 1; i < result.length; i++) {
      const words = result[i];
      result[i] = null; // each slice copied in can be collected
      stage.section(words.length);
      for (let at = 0; at < words.length; at += STAGE_SLICE) {
        if (performance.now() - t > STAGE_MS) {
          await yieldToPage();
          t = performance.now();
          if (!wanted()) { stage.free(); return null; }
        }
        stage.append(words.subarray(at, at + STAGE_SLICE));
      }
    }
    return stage;
  }

  /** The progress bar: the oldest cut still running, once it has taken a moment. */
  _showProgress() {
    const ticket = [...this._cuts].find((t) => t.since !== undefined);
    if (!ticket?.late) { this._progress.hidden = true; return; }
    const pct = Math.round(100 * ticket.fraction);
    this._progress.querySelector('progress').value = pct;
    this._progress.querySelector('.ptext').textContent = `${STAGE[ticket.action]}… ${pct} %`;
    this._progress.hidden = false;
  }
};
