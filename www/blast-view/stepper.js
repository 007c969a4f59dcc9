// The page's side of a view's step worker (../step-worker.js): one dedicated worker per view
// steps its blast with the CPU solver, so that the page's thread only draws. Each frame the
// view's requests (BlastView.worker_messages) are posted with their buffers transferred; each
// reply goes to BlastView.worker_reply and is drawn at the next frame (one frame behind at
// most).
//
// Where no worker can run (no module workers, a Content-Security-Policy without worker-src,
// a page opened from file://, a build that cannot be fetched) or the worker fails later, the
// view takes the blast back (use_worker(false)): it replays from the worker's last whole
// state and steps on the page's thread, as before; stats.solverThread says which.
import { message } from '../util.js';

const WORKER_URL = new URL('../step-worker.js', import.meta.url).href;

/** Whether a module worker may be tried here at all. */
const canTry = () => typeof Worker !== 'undefined' && typeof location !== 'undefined' && location.protocol !== 'file:';

const spawn = () => new Worker(WORKER_URL, { type: 'module', name: 'blastfield step worker' });

// A worker started ahead of the view that will take it (warmStepWorker), and the error it
// reported meanwhile, if any.
let spare = null;

/** Starts a step worker before its view exists, so that fetching and compiling its build
 *  overlap the view's start (the GPU context, the first cut): otherwise a blast set off just
 *  after `ready` waited frames for it. The next Stepper takes it; one at most waits. */
export function warmStepWorker() {
  if (spare || !canTry()) return;
  try {
    const s = { worker: spawn(), error: null };
    s.worker.onerror = (e) => { e.preventDefault(); s.error = e.message || 'it could not be started'; };
    spare = s;
  } catch { /* the Stepper will say why */ }
}

export class Stepper {
  /** A worker for `view` (a BlastView that steps on the page until the worker is up);
   *  `onfail(why)` hears why the blast went back to the page. */
  constructor(view, onfail) {
    this.view = view;
    this.onfail = onfail;
    this.worker = null;
    if (!canTry()) return;
    const warm = spare;
    spare = null;
    if (warm?.error) {
      warm.worker.terminate();
      this._fail(`the step worker could not be started: ${warm.error}; the blast is stepped on the page's thread`);
      return;
    }
    let w;
    try {
      w = warm?.worker ?? spawn();
    } catch (e) {
      this._fail(`no step worker can run here (${message(e)}); the blast is stepped on the page's thread`);
      return;
    }
    w.onmessage = ({ data }) => this._heard(w, data);
    // A module worker that cannot be fetched or parsed reports only this.
    w.onerror = (e) => { e.preventDefault(); this._fail(`the step worker could not be started${e.message ? `: ${e.message}` : ''}; the blast is stepped on the page's thread`); };
    this.worker = w;
    view.use_worker(true);
  }

  /** Posts what the view asked for this frame. */
  post() {
    if (!this.worker) return;
    const messages = this.view.worker_messages();
    for (const m of messages) this.worker.postMessage({ message: m }, m.map((a) => a.buffer));
  }

  _heard(w, data) {
    if (w !== this.worker) return;
    if (data.error) { this._fail(`${data.error}; the blast is stepped on the page's thread`); return; }
    try {
      this.view.worker_reply(data.reply);
    } catch (e) {
      this._fail(`the step worker's reply was refused (${message(e)}); the blast is stepped on the page's thread`);
    }
  }

  _fail(why) {
    const had = !!this.worker;
    this.stop();
    if (had) this.view.use_worker(false);
    this.onfail?.(why);
  }

  /** Ends the worker (the view is going away, or is rebuilt). */
  stop() {
    this.worker?.terminate();
    this.worker = null;
  }
}
