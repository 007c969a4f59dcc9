// The page's side of the loading worker (cut-worker.js): one worker per page serves every
// <blast-view>, one job at a time in the order asked. A job is a packed cut request (and the
// file, or the model for a re-cut the worker lacks); it resolves to the packed cut, whose arrays
// arrive transferred. Cancelling the job the worker is running ends that worker (a running
// wasm call cannot be interrupted) and hands the other jobs to a fresh one.
//
// Where no worker can run (no Worker, no module workers, the worker's script cannot be
// fetched) the same jobs run on the page's own thread, on the core build (cut-job.js): the
// view builds hold no loader and no baker. Only where the core build cannot be had there
// either does a job reject with `inPlace: true`; the widget then cuts the model it shows on its
// own thread, and a file or a bake fails with that reason.
import { message, nextTask } from './util.js';

const WORKER_URL = new URL('./cut-worker.js', import.meta.url).href;

// The core build on the page's thread (cut-job.js with its loadCore()), instantiated for the
// first job that needs it; after a panic the next job gets a fresh instance.
let hereBuilt = null;
let hereInstances = 0;
const coreHere = () => (hereBuilt ??= import('./cut-job.js').then(async (job) => ({ job, ...(await job.loadCore(hereInstances)) })));

/** A worker's stand-in on the page's thread: the jobs posted to it run one after another on
 *  the core build (its failure to load: `onfail(why)`). `wanted(id)` says whether job `id` is
 *  still to be done: a cancelled or superseded one is skipped, not run for nothing (here it
 *  would hold the page), and one cancelled while its Draco decoder loads stops there. */
class HereWorker {
  constructor(onfail, wanted) {
    this.onmessage = null;
    this.onfail = onfail;
    this.wanted = wanted;
    this.chain = Promise.resolve();
    this.ended = false;
  }

  postMessage(data) {
    // Each link catches what it throws, so that one failure cannot stop the jobs after it.
    const then = (f) => { this.chain = this.chain.then(f).catch(() => {}); };
    if (data.forget !== undefined) {
      then(() => hereBuilt?.then((b) => b.core.worker_forget(data.forget)));
      return;
    }
    const live = () => !this.ended && this.wanted(data.id);
    then(async () => {
      if (!live()) return;
      let built;
      try {
        built = await coreHere();
      } catch (e) {
        this.onfail(`no loading worker can run here and the core build could not be loaded on the page: ${message(e)}`);
        return;
      }
      // A turn first, so that the page paints what it said before the job holds it.
      await nextTask();
      if (!live()) return;
      await built.job.runJob(built, data, (reply) => { if (live()) this.onmessage?.({ data: reply }); }, { here: true, live });
    });
  }

  terminate() { this.ended = true; }
}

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
    this.failed = null; // why not even the core build on the page's thread can run
  }

  /** Runs a cut in the worker: `slot` names the view, `kind` 'gltf' | 'teapot' | 'recut',
   *  `request` the packed request, `file` {name, bytes, names, extra} for 'gltf' (`draco`:
   *  {decoder}, to decode its Draco meshes first with the decoder in folder `decoder`, or null
   *  for ./draco/),
   *  `model()` the packed model, asked for only when the worker holds none for the slot;
   *  `onProgress(fraction)`; or `kind` 'bake' with a function that packs the view's scene as
   *  `request` (called for each send: its arrays are moved) and `bake` {seconds, fps}; or 'uris' with a .gltf as `file`. Returns {id, done: Promise of
   *  the packed result, the .glb's bytes or the list of names}. */
  run({ slot = 0, kind, request = null, file = null, draco = null, model = null, bake = null, onProgress = () => {} }) {
    const id = this.nextId++;
    let resolve, reject;
    const done = new Promise((res, rej) => { resolve = res; reject = rej; });
    if (this.failed) {
      reject(Object.assign(new Error(this.failed), { inPlace: true }));
      return { id, done };
    }
    const job = { id, slot, kind, request, file, draco, model, bake, onProgress, resolve, reject, sentModel: false };
    this.jobs.set(id, job);
    this._send(job);
    return { id, done };
  }

  /** The files the .gltf in `bytes` refers to, as the loader lists them (a promise). */
  externalUris(bytes) {
    return this.run({ kind: 'uris', file: { name: '', bytes, names: [], extra: [] } }).done;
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
    if (this.unusable) {
      const here = new HereWorker((why) => { if (this.worker === here) this._failed(why); }, (id) => this.jobs.has(id));
      here.onmessage = (e) => this._heard(here, e.data);
      this.worker = here;
      return here;
    }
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
    // A request given as a function (a bake's: the whole cut) is made for each send and its
    // arrays moved, not copied: cloning a cut for postMessage was a 50 ms task on the page.
    let request = job.request;
    if (typeof request === 'function') {
      try {
        request = request();
      } catch (e) {
        this.jobs.delete(job.id);
        job.reject(e);
        return;
      }
    }
    const moved = [...(model ?? []), ...(typeof job.request === 'function' ? request : [])];
    const msg = { id: job.id, slot: job.slot, kind: job.kind, request, model, file: job.file, draco: job.draco, bake: job.bake };
    w.postMessage(msg, [...new Set(moved.map((a) => a.buffer))]);
  }

  /** Ends the worker and sends what is left to a fresh one. */
  _restart() {
    this.worker?.terminate();
    this.worker = null;
    for (const job of this.jobs.values()) { job.sentModel = false; this._send(job); }
  }

  /** No worker here: every job waiting goes to the page's own thread instead. */
  _unusable(why) {
    this.unusable = why;
    this._restart();
  }

  /** Not even the core build runs here: every job waiting rejects with `inPlace`. */
  _failed(why) {
    this.failed = why;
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
    if (data.needModel) {
      job.sentModel = true;
      try {
        this._send(job);
      } catch (e) { // packing the model failed (out of memory, say)
        this.jobs.delete(data.id);
        job.reject(e);
      }
      return;
    }
    this.jobs.delete(data.id);
    if (data.result) { this.memoryBytes = data.memory ?? 0; job.resolve(data.result); return; }
    if (data.start) { this.jobs.set(job.id, job); this._unusable(data.error); return; }
    job.reject(new Error(data.error));
    if (data.panic) { // that instance is poisoned
      if (w instanceof HereWorker) { hereBuilt = null; hereInstances++; }
      this._restart();
    }
  }
}

/** The page's one loading worker. */
export const cutter = new Cutter();
