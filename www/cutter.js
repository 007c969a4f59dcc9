// The page's side of the loading worker (cut-worker.js): one worker per page serves every
// <blast-view>, one job at a time in the order asked. A job is a packed cut request (and the
// file, or the model for a re-cut the worker lacks); it resolves to the packed cut, whose arrays
// arrive transferred. Cancelling the job the worker is running ends that worker (a running
// wasm call cannot be interrupted) and hands the other jobs to a fresh one.
//
// Where no worker can run (no Worker, no module workers, the core build cannot be fetched) a
// job rejects with `inPlace: true` and the widget does the action on its own thread, as before.

const WORKER_URL = new URL('./cut-worker.js', import.meta.url).href;
const message = (e) => (e && e.message) ? e.message : String(e);

/** The error a cancelled job rejects with (name "AbortError", as fetch's). */
export function cancelled(why = 'the load was cancelled') {
  const e = new Error(why);
  e.name = 'AbortError';
  return e;
}

class Cutter {
  constructor() {
    this.worker = null;
    this.jobs = new Map(); // id → job, in the order sent: the first is the one running
    this.nextId = 1;
    this.memoryBytes = 0; // the worker's wasm memory after its last cut (0: none yet)
    this.unusable = typeof Worker === 'function' ? null : 'this browser has no Web Workers';
  }

  /** Runs a cut in the worker: `slot` names the view, `kind` 'gltf' | 'teapot' | 'recut',
   *  `request` the packed request, `file` {name, bytes, names, extra} for 'gltf' (`draco`:
   *  {decoder}, to decode its Draco meshes first with the decoder in folder `decoder`, or null
   *  for ./draco/),
   *  `model()` the packed model, asked for only when the worker holds none for the slot;
   *  `onProgress(fraction)`. Returns {id, done: Promise of the packed result}. */
  run({ slot, kind, request, file = null, draco = null, model = null, onProgress = () => {} }) {
    const id = this.nextId++;
    let resolve, reject;
    const done = new Promise((res, rej) => { resolve = res; reject = rej; });
    if (this.unusable) {
      reject(Object.assign(new Error(this.unusable), { inPlace: true }));
      return { id, done };
    }
    const job = { id, slot, kind, request, file, draco, model, onProgress, resolve, reject, sentModel: false };
    this.jobs.set(id, job);
    this._send(job);
    return { id, done };
  }

  /** Starts the worker before its first job, so that fetching and compiling its build
   *  overlap the page's own start (nothing happens where no worker can run). */
  warm() {
    if (!this.unusable && !this.worker) this._spawn();
  }

  /** Cancels job `id` (if it is still to finish): it rejects with an AbortError. */
  cancel(id, why) {
    const job = this.jobs.get(id);
    if (!job) return;
    const running = this.jobs.keys().next().value === id;
    this.jobs.delete(id);
    job.reject(cancelled(why));
    if (running) this._restart();
  }

  /** The worker may drop what it holds for `slot` (the view is gone). */
  forget(slot) {
    this.worker?.postMessage({ forget: slot });
  }

  _spawn() {
    let w;
    try {
      w = new Worker(WORKER_URL, { type: 'module' });
    } catch (e) {
      this._unusable(`the loading worker could not be started: ${message(e)}`);
      return null;
    }
    w.onmessage = (e) => this._heard(w, e.data);
    // A module worker that cannot be fetched or parsed reports only this.
    w.onerror = (e) => { e.preventDefault(); if (this.worker === w) this._unusable(`the loading worker could not be started${e.message ? `: ${e.message}` : ''}`); };
    this.worker = w;
    return w;
  }

  _send(job) {
    const w = this.worker ?? this._spawn();
    if (!w) return;
    const model = job.sentModel ? job.model() : null;
    const msg = { id: job.id, slot: job.slot, kind: job.kind, request: job.request, model, file: job.file, draco: job.draco };
    w.postMessage(msg, model ? model.map((a) => a.buffer) : []);
  }

  /** Ends the worker and sends what is left to a fresh one. */
  _restart() {
    this.worker?.terminate();
    this.worker = null;
    for (const job of this.jobs.values()) { job.sentModel = false; this._send(job); }
  }

  /** No worker here: every job waiting is done in place instead. */
  _unusable(why) {
    this.unusable = why;
    this.worker?.terminate();
    this.worker = null;
    const waiting = [...this.jobs.values()];
    this.jobs.clear();
    for (const job of waiting) job.reject(Object.assign(new Error(why), { inPlace: true }));
  }

  _heard(w, data) {
    if (w !== this.worker) return;
    const job = this.jobs.get(data.id);
    if (!job) return; // cancelled meanwhile
    if (data.progress !== undefined) { try { job.onProgress(data.progress); } catch { /* the page's handler */ } return; }
    if (data.needModel) { job.sentModel = true; this._send(job); return; }
    this.jobs.delete(data.id);
    if (data.result) { this.memoryBytes = data.memory ?? 0; job.resolve(data.result); return; }
    if (data.start) { this.jobs.set(job.id, job); this._unusable(data.error); return; }
    job.reject(new Error(data.error));
    if (data.panic) this._restart(); // that instance is poisoned
  }
}

/** The page's one loading worker. */
export const cutter = new Cutter();
