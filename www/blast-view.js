// <blast-view>: an embeddable blast widget. One ES module; each element owns its canvas, its
// GPU context and its animation loop, and releases them when removed from the document. The
// demo page (index.html) is a control panel around one of these; blast-view.d.ts types it.
//
// Out of sight, a view neither simulates nor draws; half a viewport or more away it also gives
// its GPU context up (browsers keep only about 16 WebGL contexts alive, see many.html), and
// takes a new one when it comes back. A view starts when it first comes into sight, so `ready`
// of an element below the fold resolves once it is scrolled to.
//
// A lost GPU context (a driver reset, the browser reclaiming it) shows "GPU context lost —
// restoring…" over the canvas (part "notice") and is rebuilt with the same simulation, camera
// and parameters (gpu-lost, then gpu-restored). When no new context can be had, the notice says
// so and the element tries again every few seconds and on the next pointer or key press on it.
// A panic in the wasm module (a bug) poisons its instance: every widget on the page then fires
// `error` (detail.panic true) and is rebuilt on a fresh instance from its attributes and the
// model it last loaded; after 3 panics in 30 s they stay down until BlastViewElement.restart().
//
//   <script type="module" src="blast-view.js"></script>
//   <blast-view src="model.glb" pieces="86" autoplay controls alt="A teapot"></blast-view>
//
// As with <model-viewer>, every attribute reflects to a property and back (`el.pieces = 20`
// writes pieces="20"; setAttribute('pieces', '20') makes `el.pieces` 20). An attribute change
// takes effect at once on a running view; set before the view starts, it is read at start.
// Properties set on the element before this module defined it are taken over on connection.
// A rejected value set through a property or a method throws (and fires `error`); one set
// through an attribute only fires `error` and shows the error box.
//
// Attributes (property in brackets where the name differs):
//   src            URL of a .glb or a .gltf (its external .bin and images are fetched relative to
//                  it); absent: the built-in teapot. A successful load() keeps it in step
//                  without loading twice: load(url) writes it; bytes, files or the teapot remove
//                  it.
//   pieces, seed   the cut: number of fragments (default 86) and seed (default 1).
//   parts          boolean: one fragment per part of the model instead of cutting it into pieces.
//   blast          "x,y,z" in metres: the blast point, applied on every load (absent: the model's
//                  own default point). A click with place-on-click moves the point, not this.
//   params         "u=120; a=0.3": simulation parameters, names as in parameter_table(); in
//                  relative mode the values are the teapot's and scale with the model. Setting
//                  the attribute applies the values it lists (the others keep theirs). The
//                  `params` property reads every parameter's current value as an object; set
//                  (an object or such a string), it applies the values, all or none, and merges
//                  them into the attribute.
//   mode           "relative" (default) | "absolute" (SI values as they are). Switching converts
//                  the values, and the params attribute is rewritten in the new mode's terms.
//   units          the unit the file was authored in: "m" (default) | "cm" | "mm" | "in".
//   time-scale     [timeScale] "model" (default: any model's blast plays at the teapot's pace),
//                  "real", or simulated seconds per real second.
//   speed          a playback multiplier on top of time-scale (default 1; 0.5 is half speed).
//   follow         "blast" (default): after detonation the view backs off smoothly as the
//                  debris spreads (never closer, at most twice the start distance); the first
//                  orbit, zoom or pan switches it off until the view is framed again. "off":
//                  the camera stays. stats.following says whether it follows now.
//   show           the overlays drawn, space-separated, of cracks front slice arrows ground
//                  (default "cracks ground"; "" draws none).
//   backend        "auto" (default) | "webgpu" | "webgl"; a change restarts the view.
//   solver         where the blast is stepped: "auto" (default: in compute shaders on WebGPU,
//                  on the CPU on WebGL2) | "gpu" (the same; WebGL2 has no compute) | "cpu".
//                  stats.solver says which runs. The GPU's state is read back a few times a
//                  second for stats, settled and picking; a lost GPU resumes the same blast.
//   alt            the accessible description: the element has role="img" (unless the page
//                  gives it another role) and alt as its aria-label (a default one without alt,
//                  unless the page set its own aria-label).
//   autoplay       boolean: detonate as soon as a model is loaded, unless the user's system asks
//                  for reduced motion (prefers-reduced-motion: reduce). A detonation is sudden,
//                  large motion across the whole view, the kind that setting exists to avoid, so
//                  then the model waits, whole, for detonate() or the Detonate button.
//   controls       boolean: the widget's own Detonate / Reset buttons and pace label.
//   place-on-click [placeOnClick] boolean: a click (not a drag) on the model places the blast
//                  just inside the surface hit (fires blast-change).
//   drop-files     [dropFiles] boolean: files dropped on the element are loaded as by load().
//
// Read-only properties:
//   view           the underlying BlastView once started, else null (an escape hatch).
//   ready          a promise: resolves to the model info when the current model is loaded
//                  and cut (the view draws the teapot whole before), rejects on failure; a src
//                  or backend change renews it.
//   stats          view.stats(): fps, stepMs, frameMs, cutMs, moving, resting, fragments,
//                  triangles, grid, time, timeScale, modelTimeScale, diagonal, mode, units,
//                  solver ("gpu" | "cpu"), stateTime (the time moving, resting and settled
//                  describe: with the GPU solver its last read-back), backend, adapter, framesDrawn (a view redraws only when its picture
//                  changes), detonated, settled, airborne (share of pieces in the air),
//                  stable (share of resting pieces in poses that could stand), following;
//                  null before the start.
//   modelInfo      {name, triangles, fragments, requested, islands, warnings, texture}.
//   blastPoint     the blast point in use, [x, y, z].
//   paused, effectiveParams (the SI value of each parameter this model uses), parameterTable
//   (parameter_table(): name, unit, min, max, doc, default, range, exponent), unitNames.
//   Static: BlastViewElement.live (views alive, for leak checks); BlastViewElement.gpuRetryMs
//   (3000: how long a view whose GPU context is lost waits before it tries again by itself,
//   when the browser has not restored it or no new one could be had); BlastViewElement.
//   dracoDecoderUrl (null: the folder draco/ beside this module; see Draco below).
// Static methods:
//   BlastViewElement.restart()  a fresh wasm instance and every widget rebuilt (what a panic
//                              does by itself) → Promise of true when all are loaded again.
//   BlastViewElement.selfTestPanic(message)  test hook: makes the module panic with `message`
//                              → Promise, as restart().
// Methods:
//   detonate(), reset()        set off the blast (from the start if it ran) / put it back.
//   pause(), play(), step()    stop / run the simulation clock; step() pauses and advances
//                              one fixed step (τ). Rendering and the camera go on.
//   load(source)               a URL, bytes, a Blob or File, or several Files (a .gltf with its
//                              .bin and images); null: the teapot. → Promise of the model info.
//   recut({pieces, seed, parts})  sets the attributes given and cuts once → Promise of the
//                              model info.
//   cancelLoad()               stops the loads and re-cuts running or waiting (the Cancel
//                              button): they reject with an AbortError, the scene stays.
//   bake(seconds = 3, fps = 30)   → Promise of a Blob: a .glb with one node per fragment and
//                              the blast as an animation (the view is reset).
//   frameModel()               the camera back to the start view.
//   speedProfile(samples = 96) → {speeds, extent}: the air speed v(r) (m/s) along +x from the
//                              blast point out to `extent` (m); null before the start.
// Events (CustomEvent, not bubbling):
//   load           detail: the model info; also after a re-cut, a change of units and one of
//                  the shell thickness (which re-cuts).
//   progress       a load or re-cut in the worker got further; detail: {action, fraction}.
//   cancel         a load or re-cut was cancelled (or superseded); detail.message.
//   error          detail.message; cancelable: preventDefault() keeps the widget's own error
//                  box hidden, for a page that shows errors itself. detail.panic: true when the
//                  module panicked (the widget is being rebuilt; see above).
//   gpu-lost       the GPU context was lost; detail.backend. The simulation waits.
//   gpu-restored   a new context draws the same simulation again; detail.backend.
//   detonate, reset, play, pause   as the methods (and the buttons) change the state.
//   settled        every fragment at rest or out of view after a detonation.
//   blast-change   the point in use moved; detail: {point, reason: "load" (a model loaded or
//                  re-cut) | "pick" | "attribute" | "units"}.
//   frame          after each animation frame while the view runs (drawn when its picture
//                  changed); detail.time: the frame's timestamp.
// Pointer: drag orbits, right- or shift-drag pans, the wheel zooms; pointercancel (the browser
// took the pointer) ends a drag without a click.
// Parts: canvas, controls, pace, drop-hint, notice (the GPU-loss notice), progress (the bar
// of a cut that takes a moment), cancel (its button), error.
// Loading off the page's thread: a load (a Draco file decoded there too), a re-cut, a change of
// units and one of the shell thickness are parsed and cut in the page's one loading worker
// (cutter.js, cut-worker.js, the core build ./pkg-core), one at
// a time per view, each from the view as the one before left it; the old scene runs until the
// new one is in. The cut is copied in, checked, simulated and uploaded a slice at a time, each
// its own task. A newer load supersedes one still waiting or running. Bakes run there too, from
// the scene the view packs. The view builds hold no loader and no baker (half their size):
// where no module worker can run, the core build runs the same jobs on this thread.
// A view starts with the teapot whole (no cells, no shell: a fraction of a cut's time) and draws
// it at once; then it cuts the teapot, or loads the src attribute's model in the loading worker,
// and `ready` waits for that.
// Performance marks (DevTools' timeline, performance.getEntriesByType('mark')), each time a view
// starts, with detail.backend: blast-view:wasm (its build instantiated), blast-view:context (its
// GPU context made: adapter, device, pipelines), blast-view:model (the teapot built, whole),
// blast-view:first-frame (the first frame drawn), blast-view:ready (the model cut and in: `ready`
// resolves).
// Draco (KHR_draco_mesh_compression): a file that declares it is decoded first, in the loading
// worker (on the page's thread where no worker runs), by draco.js with Google's decoder from the draco3d
// package (draco/draco_decoder.js and .wasm), and the loader gets plain accessors. Both are
// fetched only for such a file, once per worker (or page);
// BlastViewElement.dracoDecoderUrl points at another folder holding the two decoder files. A
// file that cannot be decoded fails its load as any other (error event), and the model stays.
// Two builds of one source (`make web`): ./pkg-webgpu draws with WebGPU only and is about a
// quarter of the download; ./pkg draws with WebGL2 only (wgpu's GL back end, the shaders as
// naga IR made when the crate is built). A view takes the first when it
// draws with WebGPU (backend "webgpu", or "auto" where navigator.gpu yields an adapter) and the
// second otherwise, so a page whose views all draw with WebGPU never fetches the WebGL2 build.
import { cutter, cancelled } from './cutter.js';

const BUILD_URLS = {
  webgpu: new URL('./pkg-webgpu/blastfield.js', import.meta.url).href,
  webgl: new URL('./pkg/blastfield.js', import.meta.url).href,
};
// Each build's current instance: { bindings, ready } once asked for. A panic poisons a wasm
// instance for good, so recovery imports the bindings again under another URL: a new module
// record, hence a new instance with fresh memory (the old one stays in the module map until
// the page is reloaded).
const builds = { webgpu: null, webgl: null };
let instances = 1;
let swapping = null; // the swap to fresh instances, while it runs
let stopped = null; // the message, once repeated panics stopped the automatic restarts
let autoRestarts = []; // when the last automatic restarts happened (ms)
const elements = new Set(); // the connected <blast-view> elements

/** The bindings of build `kind` ("webgpu" | "webgl"), instantiated. */
async function ensureWasm(kind) {
  while (swapping) await swapping.catch(() => {});
  if (stopped) throw new Error(`${stopped} (call BlastViewElement.restart() to start again)`);
  return loadBuild(kind);
}

function loadBuild(kind) {
  if (!builds[kind]) {
    const url = instances === 1 ? BUILD_URLS[kind] : `${BUILD_URLS[kind]}?instance=${instances}`;
    const build = { bindings: null, ready: null };
    build.ready = import(url).then(async (m) => { await m.default(); build.bindings = m; return m; });
    build.ready.catch(() => { if (builds[kind] === build) builds[kind] = null; }); // a failed fetch is tried again
    builds[kind] = build;
  }
  return builds[kind].ready;
}

const mark = (name, backend) => {
  try { performance.mark(`blast-view:${name}`, { detail: { backend } }); } catch { /* no User Timing level 3 */ }
};

/** The instances made so far (for the panic checks). */
const liveBindings = () => Object.values(builds).map((b) => b?.bindings).filter(Boolean);

// Whether WebGPU yields an adapter here, asked once per page: "auto" views then take the
// WebGPU build (fetched meanwhile where the browser has navigator.gpu).
const hasWebGPU = typeof navigator !== 'undefined' && !!navigator.gpu;
let probe = null;
const webgpuWorks = () => (probe ??= hasWebGPU
  ? navigator.gpu.requestAdapter().then((a) => !!a, () => false)
  : Promise.resolve(false));

/** The panic behind `e`, if there was one: the instance's last_panic(), or a trap. */
function panicOf(e) {
  let text = null;
  for (const b of liveBindings()) {
    try { text ||= b.last_panic() ?? null; } catch { /* a poisoned instance may throw here too */ }
  }
  if (text) return text;
  return typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError ? message(e) : null;
}

/** A panic happened: every element drops its view and fires `error`; then, unless panics keep
 *  coming (3 in 30 s), all are rebuilt on a fresh instance. */
function panicked(text) {
  if (swapping) return swapping;
  const now = performance.now();
  autoRestarts = autoRestarts.filter((t) => now - t < 30_000);
  const again = autoRestarts.length < 3;
  if (again) autoRestarts.push(now);
  else stopped = `stopped after repeated internal errors: ${text}`;
  const shown = again ? `internal error, the view restarts: ${text}` : `internal error, stopped after repeated failures: ${text}`;
  const crashed = [...elements];
  for (const el of crashed) el._crash(shown);
  return again ? restartAll() : Promise.resolve(false);
}

/** A fresh module instance, then every connected element's view rebuilt from its attributes
 *  and the model it last loaded. Resolves to true when every view is loaded again. */
async function restartAll() {
  for (const el of elements) el._crash(null);
  const task = (async () => {
    // Fresh instances of the builds in use, made before any view asks for one.
    const kinds = Object.keys(builds).filter((k) => builds[k]);
    instances++;
    for (const k of Object.keys(builds)) builds[k] = null;
    await Promise.all(kinds.map((k) => loadBuild(k)));
  })();
  swapping = task;
  try { await task; } finally { swapping = null; }
  const results = await Promise.allSettled([...elements].map((el) => el._resume()));
  return results.every((r) => r.status === 'fulfilled');
}

// A view out of sight stops simulating and drawing; one farther than half a viewport away also
// gives its GPU context up (browsers keep only about 16 WebGL contexts alive), and takes a new
// one when it comes back. The margin spares the rebuild to views scrolled just out and back.
const observe = (f, rootMargin) => (typeof IntersectionObserver === 'function'
  ? new IntersectionObserver((entries) => { for (const e of entries) f(e.target, e.isIntersecting); }, { rootMargin })
  : null);
const sight = observe((el, on) => el._seen(on), '0px');
/** Whether `el` is in the viewport now, by its box clipped by every ancestor that clips: the
 *  observer says so only after the next frame is rendered, which a slow page (a software
 *  rasteriser's one or two frames a second) makes a wait of half a second. Asked only until the
 *  observer's first report, and only a "yes" is taken from it. */
const inViewNow = (el) => {
  if (typeof document === 'undefined' || document.visibilityState === 'hidden') return false;
  let { left, top, right, bottom } = el.getBoundingClientRect();
  if (right - left <= 0 || bottom - top <= 0) return false;
  for (let a = el.parentElement ?? el.getRootNode()?.host; a && a !== document.documentElement;
    a = a.parentElement ?? a.getRootNode()?.host) {
    if (getComputedStyle(a).overflow === 'visible') continue;
    const c = a.getBoundingClientRect();
    left = Math.max(left, c.left); top = Math.max(top, c.top);
    right = Math.min(right, c.right); bottom = Math.min(bottom, c.bottom);
  }
  return right > Math.max(left, 0) && bottom > Math.max(top, 0) && left < innerWidth && top < innerHeight;
};
const reach = observe((el, on) => el._reach(on), '50%');

// Making a GPU context compiles the pipelines: seconds of main thread on a software rasteriser.
// One at a time, with a turn of the event loop between, keeps a page of many views responsive.
let gpuQueue = Promise.resolve();
const nextTask = () => new Promise((res) => setTimeout(res, 0));
function oneAtATime(f) {
  const run = gpuQueue.then(nextTask).then(f);
  gpuQueue = run.catch(() => {});
  return run;
}

const STYLE = `
:host { display: block; position: relative; width: 100%; height: 300px; contain: content; }
canvas { display: block; width: 100%; height: 100%; touch-action: none; outline: none; }
.bar { position: absolute; left: 8px; bottom: 8px; display: flex; gap: 6px; align-items: center; }
.pace { font: 11px system-ui, sans-serif; color: #ddd; text-shadow: 0 0 2px #000; }
.bar[hidden], .err[hidden], .drop[hidden], .notice[hidden], .progress[hidden] { display: none; }
.progress { position: absolute; left: 50%; bottom: 44px; transform: translateX(-50%); display: flex; gap: 8px; align-items: center; padding: 6px 10px; font: 12px system-ui, sans-serif; color: #eee; background: #20242bdd; border: 1px solid #777; border-radius: 4px; }
.progress progress { width: 120px; }
button { font: 12px system-ui, sans-serif; padding: 3px 9px; border-radius: 4px; border: 1px solid #888; background: #2b2f36cc; color: #eee; cursor: pointer; }
.err { position: absolute; inset: auto 8px 8px 8px; padding: 6px 8px; font: 12px system-ui, sans-serif; color: #fff; background: #6b1f24e6; border-radius: 4px; white-space: pre-wrap; }
.notice { position: absolute; left: 50%; top: 12px; transform: translateX(-50%); max-width: calc(100% - 24px); padding: 6px 10px; font: 12px system-ui, sans-serif; color: #eee; background: #20242bdd; border: 1px solid #777; border-radius: 4px; }
.drop { position: absolute; inset: 0; display: grid; place-items: center; background: #0009; color: #eee; font: 16px system-ui, sans-serif; pointer-events: none; }
`;

const DEFAULT_ALT = 'A 3-D model that can be blown apart: drag to orbit, wheel to zoom';
const TOGGLES = ['cracks', 'front', 'slice', 'arrows', 'ground'];
// property → [attribute, default]
const STRINGS = {
  src: ['src', null], blast: ['blast', null], mode: ['mode', 'relative'], units: ['units', 'm'],
  timeScale: ['time-scale', 'model'], show: ['show', 'cracks ground'], backend: ['backend', 'auto'], alt: ['alt', null],
  solver: ['solver', 'auto'], follow: ['follow', 'blast'],
};
const NUMBERS = { pieces: ['pieces', 86], seed: ['seed', 1], speed: ['speed', 1] };
const BOOLEANS = { parts: 'parts', autoplay: 'autoplay', controls: 'controls', placeOnClick: 'place-on-click', dropFiles: 'drop-files' };

const message = (e) => (e && e.message) ? e.message : String(e);
let nextSlot = 1;
// A cut taking longer than this shows its progress bar (a quick one would only flicker).
const PROGRESS_AFTER_MS = 150;
const STAGE = { load: 'Loading', cut: 'Cutting', units: 'Cutting', param: 'Cutting' };
// A cut from the worker is copied in slices of this many words, for at most STAGE_MS at a time.
const STAGE_SLICE = 1 << 19;
const STAGE_MS = 8;
/** A turn of the event loop (a task, not a timer clamped to 4 ms). */
const yieldToPage = () => (globalThis.scheduler?.yield ? globalThis.scheduler.yield() : new Promise((res) => {
  const ch = new MessageChannel();
  ch.port1.onmessage = () => res();
  ch.port2.postMessage(null);
}));
const reducedMotion = () => typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;

export class BlastViewElement extends HTMLElement {
  static observedAttributes = [
    ...Object.values(STRINGS).map(([a]) => a), ...Object.values(NUMBERS).map(([a]) => a), ...Object.values(BOOLEANS), 'params',
  ];
  /** Elements currently holding a live view (for leak checks). */
  static live = 0;
  /** Milliseconds before a view whose GPU context is lost tries again by itself (the browser
   *  did not restore the WebGL context, or no new context could be had); a pointer or key
   *  press on the view tries at once. */
  static gpuRetryMs = 3000;
  /** The folder (URL) the Draco decoder's files are fetched from, for files that use
   *  KHR_draco_mesh_compression; null: ./draco/ beside the module. */
  static dracoDecoderUrl = null;

  /** Bytes of the loading worker's wasm memory after its last cut (0 before the first): the
   *  page's own instance is `view`'s; the worker serves every view on the page. */
  static get workerMemoryBytes() { return cutter.memoryBytes; }

  /** Re-instantiates the wasm module and rebuilds every <blast-view> on the page from its
   *  attributes and the model it last loaded (what a panic does by itself; also after repeated
   *  panics stopped the automatic restarts). Resolves to true when every view is loaded. */
  static async restart() {
    while (swapping) await swapping.catch(() => {});
    stopped = null;
    autoRestarts = [];
    return restartAll();
  }

  /** Test hook: makes the wasm module panic with `message`, as a bug would, so that the
   *  recovery can be tested. Resolves (as restart()) once the views are rebuilt. */
  static async selfTestPanic(message) {
    const b = liveBindings()[0] ?? await ensureWasm('webgl');
    try {
      b.self_test_panic(String(message));
    } catch (e) {
      const panic = panicOf(e);
      if (panic) return panicked(panic);
      throw e;
    }
    return false;
  }

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style><canvas part="canvas"></canvas>
      <div class="bar" part="controls" hidden><button data-act="detonate">Detonate</button><button data-act="reset">Reset</button><span class="pace" part="pace"></span></div>
      <div class="drop" part="drop-hint" hidden>Drop a .glb, or a .gltf with its .bin and images</div>
      <div class="notice" part="notice" role="status" hidden></div>
      <div class="progress" part="progress" hidden><progress max="100" value="0"></progress><span class="ptext" role="status"></span><button data-act="cancel" part="cancel">Cancel</button></div>
      <div class="err" part="error" role="alert" hidden></div>`;
    this._bar = root.querySelector('.bar');
    this._err = root.querySelector('.err');
    this._pace = root.querySelector('.pace');
    this._drop = root.querySelector('.drop');
    this._notice = root.querySelector('.notice');
    this._progress = root.querySelector('.progress');
    this._progress.querySelector('button').addEventListener('click', () => this.cancelLoad());
    this._bar.addEventListener('click', (e) => {
      const act = e.target?.dataset?.act;
      if (act === 'detonate') this.detonate();
      else if (act === 'reset') this.reset();
    });
    this._wireDrop();
    this._wireCanvas(root.querySelector('canvas'));
    // After a failed attempt at a new GPU context, the user's next action tries again.
    for (const type of ['pointerdown', 'keydown']) this.addEventListener(type, () => { if (this._gpu === 'lost') this._rebuildGpu(); });
    this._view = null;
    this._wasm = null; // the bindings (build and instance) the view lives in
    this._raf = 0;
    this._readyWaiters = new Set(); // _shown's checks, asked after each frame
    this._paramCut = null; // [name, value] of a parameter re-cut waiting for the worker
    this._paramAction = null; // the cut that will take it
    this._loopToken = 0;
    this._generation = 0;
    this._gpu = null; // 'active' | 'lost' (waiting for a new context) | 'released' (out of sight)
    this._gpuTask = null;
    this._retryTimer = 0;
    this._visible = !sight; // in sight (known once the IntersectionObserver has reported)
    this._sightKnown = false; // the IntersectionObserver has reported on this element
    this._inReach = true; // not farther than the margin of `reach`
    this._clockOffset = 0; // ms the loop was halted with the GPU kept: hidden from the clock
    this._haltedAt = null;
    this._whenSeen = null;
    this._loaded = undefined; // the model last loaded (null: the teapot), for a rebuild
    this._resumeState = null;
    this._settled = false;
    this._quiet = null; // the attribute being written by the element itself (not to be applied)
    this._batch = false;
    this._point = null;
    this._slot = nextSlot++; // this view's name for the loading worker
    this._cuts = new Set(); // the cut actions asked for and not yet finished (tickets)
    this._cutChain = Promise.resolve();
  }

  /** The BlastView once the element is ready, else null. */
  get view() { return this._view; }

  /** Resolves when the current model is loaded (rejects on failure). */
  get ready() { return this._ready ?? Promise.reject(new Error('not connected')); }

  get stats() { return this._view ? this._view.stats() : null; }
  get modelInfo() { return this._view ? this._view.model_info() : null; }
  get blastPoint() { return this._view ? [...this._view.blast_point()] : null; }
  get paused() { return this._view ? this._view.paused() : false; }
  get parameterTable() { return this._table ?? []; }
  get unitNames() { return this._wasm && this._table ? this._wasm.unit_names() : []; }

  get effectiveParams() {
    const out = {};
    if (!this._view) return out;
    for (const p of this._table) out[p.name] = this._view.effective_param(p.name);
    return out;
  }

  /** Every parameter's current value (before start: the params attribute's values). */
  get params() {
    if (!this._view) return Object.fromEntries(safeParse(this.getAttribute('params')).map(([k, v]) => [k, Number(v)]));
    const out = {};
    for (const p of this._table) out[p.name] = this._view.param(p.name);
    return out;
  }

  /** Applies parameters (object or "name=value; ..."), all or none; throws (and fires `error`)
   *  on an invalid value. The values are merged into the params attribute. */
  set params(value) {
    const entries = typeof value === 'string' ? parseParams(value) : Object.entries(value ?? {}).map(([k, v]) => [k, String(v)]);
    if (this._view) this._guard(() => this._applyParams(entries));
    const merged = new Map(safeParse(this.getAttribute('params')));
    for (const [k, v] of entries) merged.set(k, v);
    this._write('params', merged.size ? formatParams(merged) : null);
  }

  connectedCallback() {
    for (const name of [...Object.keys(STRINGS), ...Object.keys(NUMBERS), ...Object.keys(BOOLEANS), 'params']) {
      if (Object.prototype.hasOwnProperty.call(this, name)) { const v = this[name]; delete this[name]; this[name] = v; }
    }
    if (!this.hasAttribute('role')) this.setAttribute('role', 'img');
    this._label();
    this._bar.hidden = !this.hasAttribute('controls');
    this._connected = true;
    elements.add(this);
    sight?.observe(this);
    reach?.observe(this);
    this._restart();
  }

  disconnectedCallback() {
    this._connected = false;
    elements.delete(this);
    sight?.unobserve(this);
    reach?.unobserve(this);
    this._visible = !sight;
    this._sightKnown = false;
    this._inReach = true;
    this._stop();
  }

  attributeChangedCallback(name, oldValue, value) {
    if (oldValue === value || this._quiet === name) return;
    if (name === 'controls') { this._bar.hidden = value === null; return; }
    if (name === 'alt') { this._label(); return; }
    if (name === 'backend') { if (this._connected) { this._stop(); this._restart(); } return; }
    if (!this._view) return; // read when the view starts
    else if (name === 'src') { this._ready = this.load(value ?? null); this._ready.catch(() => {}); }
    else if (name === 'pieces' || name === 'seed' || name === 'parts') { if (!this._batch) this._attemptLater(this._recut()); }
    else if (name === 'blast') this._attempt(() => { this._applyBlast(); this._blastMoved('attribute'); });
    else if (name === 'params') this._attempt(() => this._applyParams(parseParams(value ?? '')));
    else if (name === 'mode') this._attempt(() => { this._view.set_mode(value || 'relative'); this._reflectParams(); });
    else if (name === 'units') this._attemptLater(this._setUnits(value || 'm'));
    else if (name === 'time-scale' || name === 'speed') this._attempt(() => this._applyPace());
    else if (name === 'show') this._attempt(() => this._applyShow());
    else if (name === 'solver') this._attempt(() => this._view.set_solver((value ?? 'auto').trim() || 'auto'));
    else if (name === 'follow') this._attempt(() => this._applyFollow());
  }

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

  /** Sets the cut's attributes that are given and re-cuts once, in the loading worker (the
   *  old scene runs meanwhile); resolves to the model info (null before the start). */
  async recut({ pieces, seed, parts } = {}) {
    this._batch = true;
    try {
      if (pieces !== undefined) this.pieces = pieces;
      if (seed !== undefined) this.seed = seed;
      if (parts !== undefined) this.parts = parts;
    } finally { this._batch = false; }
    if (!this._view) return null;
    try {
      return await this._recut();
    } catch (e) {
      this._failOrCancel(e);
      throw e;
    }
  }

  /** Bakes `seconds` of the blast at `fps` into a .glb Blob, from the start, in the loading
   *  worker (the core build on this thread where no worker runs): the view keeps running. */
  async bake(seconds = 3, fps = 30) {
    if (!this._view) throw new Error('the widget is not started');
    const request = this._guard(() => this._view.bake_request());
    let bytes;
    try {
      bytes = await cutter.run({ kind: 'bake', request, bake: { seconds: Number(seconds), fps: Number(fps) } }).done;
    } catch (e) {
      const failure = new Error(e.inPlace ? `the blast cannot be baked: ${message(e)}` : message(e));
      this._fail(failure);
      throw failure;
    }
    return new Blob([bytes], { type: 'model/gltf-binary' });
  }

  /** Loads a model from a URL, bytes (ArrayBuffer / typed array), a File, or several Files (a
   *  .gltf with its .bin and images); null → teapot. Resolves to the model info. */
  async load(source) {
    try {
      if (!this._view) throw new Error('the widget is not connected');
      const generation = this._generation;
      const file = await readSource(source);
      return await this._install(file, generation, { src: typeof source === 'string' && source !== '' ? source : null });
    } catch (e) {
      this._failOrCancel(e);
      throw e;
    }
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
   *  teapot), 'cut' (the cut attributes) or 'units'. A load supersedes what is still waiting.
   *  Resolves to the model info once installed; the old scene runs until then. */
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
        const draco = file && declaresDraco(file.bytes) ? { decoder: dracoBase() } : null;
        const { id, done } = cutter.run({ slot: this._slot, kind, request, file, draco, model: () => view.packed_model(), onProgress });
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

  /** Puts a read model into the view. `cut`: true (a load, in the loading worker where one
   *  runs), 'recut' (the model it has, cut again on this thread, once `after` resolves) or
   *  false (as it is). `resume`: a rebuild after a panic, which keeps the src attribute and
   *  the error box as they are and puts the blast back where it was. */
  async _install(file, generation, { src = null, resume = null, cut = true, after = null } = {}) {
    const view = this._view;
    if (generation !== this._generation || !view) throw new Error('the widget was restarted while loading');
    const info = !cut ? view.model_info()
      : cut === 'recut' ? await this._cutAction('cut', { here: true, after }) // the model it has, here
        : await this._cutAction('load', { file });
    if (!resume) this._err.hidden = true;
    const textureProblem = info.texture ? await this._applyTexture(view) : null;
    if (this._view !== view) throw new Error('the widget was restarted while loading');
    this._loaded = file;
    this._applyBlast();
    if (resume?.point) { try { view.set_blast(...resume.point); } catch { /* the model's own point stays */ } }
    this._applyPace();
    this._applyShow();
    this._applyFollow();
    if (!resume) this._write('src', src);
    this.dispatchEvent(new CustomEvent('load', { detail: info }));
    this._blastMoved('load');
    if (textureProblem) this._fail(textureProblem);
    if (this.hasAttribute('autoplay') && !reducedMotion()) this.detonate();
    return info;
  }

  _restart(resume = null) {
    this._ready = this._start(resume);
    this._ready.catch(() => {}); // reported through the error event
  }

  /** Starts the view once the element is in sight (or near it): a view out of sight holds no
   *  GPU context. `resume`: what a rebuild after a panic puts back. */
  async _start(resume) {
    const generation = ++this._generation;
    try {
      const asked = this.getAttribute('backend') || 'auto';
      if (asked === 'auto' && hasWebGPU) ensureWasm('webgpu').catch(() => {});
      const backend = asked === 'auto' ? (await webgpuWorks() ? 'webgpu' : 'webgl') : asked;
      let wasm = await ensureWasm(backend === 'webgpu' ? 'webgpu' : 'webgl');
      mark('wasm', backend);
      // Before the observer's first report, a view whose box is on screen need not wait for it.
      if (!this._visible && !this._sightKnown && inViewNow(this)) this._visible = true;
      if (!this._visible) await new Promise((res) => { this._whenSeen = res; });
      if (generation !== this._generation || !this.isConnected) return undefined;
      let canvas = this._canvas();
      this._fit(canvas);
      let context, drawn = backend;
      try {
        context = await oneAtATime(() => wasm.GpuContext.create(canvas, backend));
      } catch (e) {
        if (asked !== 'auto' || backend !== 'webgpu') throw e;
        // WebGPU has an adapter but no device or surface for this view: the WebGL2 build, on a
        // fresh canvas (one that held a WebGPU context takes no other).
        wasm = await ensureWasm('webgl');
        drawn = 'webgl';
        canvas = this._freshCanvas();
        this._fit(canvas);
        context = await oneAtATime(() => wasm.GpuContext.create(canvas, 'webgl'));
      }
      mark('context', drawn);
      // A model to load: the loading worker's build compiles while this one draws the teapot.
      if (this.getAttribute('src') || resume?.file) cutter.warm();
      await nextTask();
      const view = wasm.BlastView.with_gpu_whole(context);
      mark('model', view.backend());
      this._firstFrame = true;
      if (generation !== this._generation || !this.isConnected || !liveBindings().includes(wasm)) { view.free(); return undefined; }
      this._wasm = wasm;
      this._view = view;
      this._gpu = 'active';
      this._canvasBackend = view.backend();
      BlastViewElement.live++;
      this._table = wasm.parameter_table();
      this._observer = new ResizeObserver(() => this._resize(this._canvas()));
      this._observer.observe(this);
      if (this.hasAttribute('units')) view.set_units(this.getAttribute('units'));
      if (this.hasAttribute('mode')) view.set_mode(this.getAttribute('mode'));
      if (this.hasAttribute('solver')) this._attempt(() => view.set_solver(this.getAttribute('solver').trim() || 'auto'));
      // In place: a thickness rebuilds the whole teapot (no cut yet), and the cut to come, or
      // the src attribute's, takes it.
      this._applyParams(parseParams(this.getAttribute('params') ?? ''), { here: true });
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
    const src = this.getAttribute('src');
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

  _halt() {
    if (this._raf) this._haltedAt ??= performance.now();
    this._loopToken++;
    cancelAnimationFrame(this._raf);
    this._raf = 0;
    for (const k of [...this._readyWaiters]) k();
  }

  _stop() {
    this._generation++;
    this.cancelLoad('the widget was removed');
    cutter.forget(this._slot);
    this._halt();
    this._observer?.disconnect();
    this._observer = null;
    if (this._view) {
      this._view.free();
      this._view = null;
      this._wasm = null;
      BlastViewElement.live--;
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
    this._observer?.disconnect();
    this._observer = null;
    if (this._view) {
      // free() would run the old instance's destructors; this only unregisters the wrapper.
      if (typeof this._view.__destroy_into_raw === 'function') this._view.__destroy_into_raw();
      this._view = null;
      this._wasm = null;
      BlastViewElement.live--;
    }
    this._endGpu();
    if (text === null) return;
    const shown = this.dispatchEvent(new CustomEvent('error', { detail: { message: text, panic: true }, cancelable: true }));
    this._err.textContent = text;
    this._err.hidden = !shown;
  }

  /** The rebuild on a fresh instance (see restartAll). */
  _resume() {
    if (!this._connected) return Promise.resolve();
    const resume = this._resumeState;
    this._resumeState = null;
    this._restart(resume);
    return this._ready;
  }

  _endGpu() {
    clearTimeout(this._retryTimer);
    this._gpu = null;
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

  /** In sight or not: the loop runs only in sight (a view starts only then, too). */
  _seen(visible) {
    this._visible = visible;
    this._sightKnown = true;
    if (visible) this._inReach = true;
    if (visible && this._whenSeen) { this._whenSeen(); this._whenSeen = null; }
    if (!this._view) return;
    if (!visible) this._halt();
    else if (this._gpu === 'released') this._rebuildGpu();
    else if (this._gpu === 'active' && !this._gpuTask) this._run();
  }

  /** Farther than the margin: the GPU context is given up. */
  _reach(near) {
    this._inReach = near;
    if (!near && this._view) this._hide();
  }

  /** Far out of sight: no simulation, no drawing, no GPU context. */
  _hide() {
    if (!this._view || this._gpu === 'released') return;
    this._halt();
    clearTimeout(this._retryTimer);
    if (this._gpu === 'active') this._view.release_gpu();
    this._gpu = 'released';
    this._notice.hidden = true;
    this._freshCanvas();
  }

  /** The device or the WebGL context was lost: drop the GPU side (the simulation stays) and
   *  make a new one, at once on WebGPU, on `webglcontextrestored` on WebGL (or after a while
   *  on a fresh canvas, if the browser does not restore it). */
  _lost() {
    if (!this._view || this._gpu !== 'active') return;
    this._halt();
    const backend = this._view.backend();
    this._view.mark_gpu_lost();
    this._view.release_gpu();
    this._gpu = 'lost';
    this._say('GPU context lost — restoring…');
    this.dispatchEvent(new CustomEvent('gpu-lost', { detail: { backend } }));
    if (backend === 'webgl') this._retryLater(); else this._rebuildGpu();
  }

  _retryLater() {
    clearTimeout(this._retryTimer);
    this._retryTimer = setTimeout(() => { if (this._gpu === 'lost') this._rebuildGpu(); }, BlastViewElement.gpuRetryMs);
  }

  _say(text) {
    this._notice.textContent = text;
    this._notice.hidden = false;
  }

  /** A new GPU context for the released or lost view: the same simulation, camera and
   *  parameters go on; the model's texture is decoded again. Resolves to whether it worked. */
  _rebuildGpu() {
    if (this._gpuTask || !this._view || this._gpu === 'active') return this._gpuTask ?? Promise.resolve(this._gpu === 'active');
    clearTimeout(this._retryTimer);
    const view = this._view, generation = this._generation, wasLost = this._gpu === 'lost', wasm = this._wasm;
    const current = () => generation === this._generation && this._view === view;
    const task = (async () => {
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
      this._gpu = 'active';
      this._resize(canvas);
      const problem = textured ? await this._applyTexture(view) : null;
      if (!current() || this._gpu !== 'active') return false;
      if (!this._inReach) { this._hide(); return false; }
      this._notice.hidden = true;
      if (this._visible) this._run();
      if (wasLost) this.dispatchEvent(new CustomEvent('gpu-restored', { detail: { backend } }));
      if (problem) this._fail(problem);
      return true;
    })();
    this._gpuTask = task;
    task.finally(() => {
      if (this._gpuTask !== task) return;
      this._gpuTask = null;
      // Back in sight while an attempt was given up: one more, on the canvas now in place.
      if (current() && this._gpu === 'released' && this._visible) this._rebuildGpu();
    }).catch(() => {});
    return task;
  }

  /** No new context could be had: say so, and try again in a few seconds or on the user's
   *  next pointer or key press on the element. */
  _gpuFailed(e) {
    if (!this._inReach) { this._gpu = 'released'; this._notice.hidden = true; return; }
    this._gpu = 'lost';
    this._say(`No GPU context could be had (${message(e)}). Trying again every few seconds — click or press a key here to try now.`);
    this._retryLater();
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

  /** The pointer (orbit, pan, zoom, pick) and the WebGL context's loss and restoration. */
  _wireCanvas(canvas) {
    let drag = null;
    const down = (e) => {
      canvas.setPointerCapture(e.pointerId);
      drag = { id: e.pointerId, x: e.clientX, y: e.clientY, moved: 0, pan: e.button === 2 || e.shiftKey };
    };
    const move = (e) => {
      if (!drag || e.pointerId !== drag.id || !this._view) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.moved += Math.abs(dx) + Math.abs(dy);
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) this._view.pan(dx / canvas.clientHeight, dy / canvas.clientHeight); else this._view.orbit(dx, dy);
    };
    const up = (e) => {
      const click = drag && e.pointerId === drag.id && drag.moved < 4 && !drag.pan;
      drag = null;
      if (click && this.hasAttribute('place-on-click') && this._view) {
        const r = canvas.getBoundingClientRect();
        if (this._view.pick(e.clientX - r.left, e.clientY - r.top, r.width, r.height)) this._blastMoved('pick');
      }
    };
    // The browser took the pointer (a touch turned into a scroll, the window lost focus…):
    // the drag is over, and no click follows.
    const cancel = () => { drag = null; };
    const wheel = (e) => { e.preventDefault(); this._view?.zoom(Math.exp(e.deltaY * 0.001)); };
    const menu = (e) => e.preventDefault();
    // wgpu does not see a lost WebGL context; preventDefault() lets the browser restore it.
    const lost = (e) => { e.preventDefault(); this._lost(); };
    const restored = () => { if (this._gpu === 'lost') this._rebuildGpu(); };
    const handlers = {
      pointerdown: down, pointermove: move, pointerup: up, pointercancel: cancel, contextmenu: menu,
      webglcontextlost: lost, webglcontextrestored: restored,
    };
    for (const [type, f] of Object.entries(handlers)) canvas.addEventListener(type, f);
    canvas.addEventListener('wheel', wheel, { passive: false });
    canvas._unwire = () => {
      for (const [type, f] of Object.entries(handlers)) canvas.removeEventListener(type, f);
      canvas.removeEventListener('wheel', wheel);
    };
  }

  _wireDrop() {
    const inside = (node) => node && (node === this || this.contains(node));
    this.addEventListener('dragover', (e) => {
      if (!this.hasAttribute('drop-files')) return;
      e.preventDefault();
      this._drop.hidden = false;
    });
    this.addEventListener('dragleave', (e) => { if (!inside(e.relatedTarget)) this._drop.hidden = true; });
    this.addEventListener('drop', (e) => {
      this._drop.hidden = true;
      if (!this.hasAttribute('drop-files')) return;
      e.preventDefault();
      this.load(e.dataTransfer?.files ?? []).catch(() => {}); // reported through the error event
    });
  }

  /** aria-label from alt; without alt, a default one unless the page labelled the element. */
  _label() {
    const alt = this.getAttribute('alt');
    if (alt === null && this.hasAttribute('aria-label') && !this._ownLabel) return;
    this._ownLabel = true;
    this.setAttribute('aria-label', alt ?? DEFAULT_ALT);
  }

  /** Decodes the model's base-colour images (one per textured material), scales them to the
   *  one layer size the view asks for, and hands them over; problems → one text, or null. */
  async _applyTexture(view) {
    if (view.gpu_lost()) return null; // handed over when the view has a GPU context again
    const count = view.texture_count();
    const decoded = await Promise.all(Array.from({ length: count }, async (_, i) => {
      try {
        return await createImageBitmap(new Blob([view.texture_bytes(i)], { type: view.texture_mime(i) }));
      } catch (e) {
        return new Error(`image ${i + 1} of ${count} could not be decoded (${message(e)})`);
      }
    }));
    const bitmaps = decoded.filter((b) => !(b instanceof Error));
    const problems = decoded.filter((b) => b instanceof Error).map((e) => e.message);
    try {
      if (this._view !== view || view.gpu_lost()) return null;
      const [w, h] = view.texture_layer_size(bitmaps.flatMap((b) => [b.width, b.height]));
      const c = new OffscreenCanvas(w, h);
      const g = c.getContext('2d', { willReadFrequently: true });
      for (const [i, b] of decoded.entries()) {
        if (b instanceof Error) continue;
        g.clearRect(0, 0, w, h);
        g.drawImage(b, 0, 0, w, h);
        const img = g.getImageData(0, 0, w, h);
        if (this._view !== view || view.gpu_lost()) return null;
        if (!view.set_texture(i, w, h, new Uint8Array(img.data.buffer))) {
          problems.push(`image ${i + 1} of ${count} (${b.width}×${b.height}, as ${w}×${h}) is too large for this GPU`);
        }
      }
    } finally {
      for (const b of bitmaps) b.close();
    }
    if (problems.length === 0) return null;
    return `the model's texture ${problems.join('; ')}; ${problems.length === 1 ? 'its material is' : 'their materials are'} drawn without it`;
  }

  _cut() {
    return [Number(this.getAttribute('pieces') ?? 86), Number(this.getAttribute('seed') ?? 1) >>> 0, this.hasAttribute('parts')];
  }

  _configureCut() {
    this._view.configure_cut(...this._cut());
  }

  async _recut() {
    const info = await this._cutAction('cut');
    this.dispatchEvent(new CustomEvent('load', { detail: info }));
    this._blastMoved('load');
    return info;
  }

  async _setUnits(units) {
    const info = await this._cutAction('units', { units });
    this._applyBlast();
    this._applyPace();
    this.dispatchEvent(new CustomEvent('load', { detail: info }));
    this._blastMoved('units');
  }

  _applyBlast() {
    const b = this.getAttribute('blast');
    if (!b) return;
    const [x, y, z] = b.split(',').map(Number);
    this._view.set_blast(x, y, z);
  }

  /** Fires blast-change when the point in use is not the one last reported. */
  _blastMoved(reason) {
    const point = this.blastPoint;
    if (!point || (this._point && point.every((v, i) => v === this._point[i]))) return;
    this._point = point;
    this.dispatchEvent(new CustomEvent('blast-change', { detail: { point, reason } }));
  }

  /** Plays at the model's pace (default), real time, or a given rate, × speed; shows the factor. */
  _applyPace() {
    const a = (this.getAttribute('time-scale') ?? 'model').trim();
    const speed = Number(this.getAttribute('speed') ?? 1);
    if (!(speed > 0)) throw new Error(`speed "${this.getAttribute('speed')}" must be a positive number`);
    if ((a === 'model' || a === '') && speed === 1) this._view.follow_model_time();
    else if (a === 'model' || a === '') this._view.set_time_scale(this._view.model_time_scale() * speed);
    else if (a === 'real') this._view.set_time_scale(speed);
    else this._view.set_time_scale(Number(a) * speed);
    const rate = this._view.time_scale();
    this._pace.textContent = Math.abs(rate - 1) < 1e-3 ? '' : rate < 1 ? `slow motion × ${(1 / rate).toPrecision(3)}` : `fast forward × ${rate.toPrecision(3)}`;
  }

  /** follow="blast" (default): the view backs off as the debris spreads, until the user
   *  moves the camera; "off": it stays. */
  _applyFollow() {
    const f = (this.getAttribute('follow') ?? 'blast').trim() || 'blast';
    if (f !== 'blast' && f !== 'off') throw new Error(`follow "${f}": use blast or off`);
    this._view.set_follow(f === 'blast');
  }

  _applyShow() {
    const on = (this.getAttribute('show') ?? 'cracks ground').split(/[\s,]+/).filter(Boolean);
    const unknown = on.filter((t) => !TOGGLES.includes(t));
    if (unknown.length) throw new Error(`show: unknown overlay "${unknown[0]}" (use ${TOGGLES.join(', ')})`);
    for (const t of TOGGLES) this._view.set_toggle(t, on.includes(t));
  }

  /** Sets each value; when one is rejected, puts back those already set and throws. A value
   *  that re-cuts (the shell thickness) is checked here and cut in the loading worker, after
   *  which `load` fires; the others apply at once. `here`: every value at once, re-cuts too. */
  _applyParams(entries, { here = false } = {}) {
    const done = [], recut = [];
    try {
      for (const [name, text] of entries) {
        const value = text.trim() === '' ? NaN : Number(text);
        if (!here && this._view.param_request(name, value)) { recut.push([name, value]); continue; }
        const before = this._view.param(name);
        this._view.set_param(name, value);
        done.push([name, before]);
      }
    } catch (e) {
      for (const [name, before] of done.reverse()) this._view.set_param(name, before);
      throw e;
    }
    for (const [name, value] of recut) this._recutParam(name, value);
  }

  /** Cuts again for parameter `name` = `value` in the worker; a newer value asked for before
   *  that cut began replaces this one (a dragged slider cuts once per pause, not per step). */
  _recutParam(name, value) {
    const queued = this._paramCut !== null;
    this._paramCut = [name, value];
    if (queued) return;
    const cut = this._cutAction('param');
    this._paramAction = cut;
    this._attemptLater((async () => {
      let info;
      try {
        info = await cut;
      } catch (e) {
        // Failed before it took the value: the next value must start a cut of its own.
        if (this._paramAction === cut) this._paramCut = null;
        // The params attribute says what the view holds, not the value that was not cut.
        if (this._view && this._paramCut === null) this._reflectParams();
        throw e;
      }
      this.dispatchEvent(new CustomEvent('load', { detail: info }));
      this._blastMoved('load');
    })());
  }

  /** Rewrites the params attribute's values as the view now holds them (after a mode switch). */
  _reflectParams() {
    const listed = safeParse(this.getAttribute('params'));
    if (!listed.length) return;
    this._write('params', formatParams(new Map(listed.map(([k, v]) => [k, String(+(this._view.param(k) ?? Number(v)).toPrecision(7))]))));
  }

  /** Sets (or removes, for null) an attribute without acting on the change. */
  _write(name, value) {
    this._quiet = name;
    try {
      if (value === null) this.removeAttribute(name); else this.setAttribute(name, value);
    } finally { this._quiet = null; }
  }

  _guard(f) {
    try { return f(); } catch (e) { this._fail(e); throw e; }
  }

  /** For attribute changes done later: a failure is reported, not thrown; a cancel is not one. */
  _attemptLater(promise) {
    promise.catch((e) => this._failOrCancel(e));
  }

  /** A cancelled cut fires `cancel`; anything else is a failure. */
  _failOrCancel(e) {
    if (e?.name === 'AbortError') this.dispatchEvent(new CustomEvent('cancel', { detail: { message: e.message } }));
    else this._fail(e);
  }

  /** For attribute changes: a failure is reported (error event, error box), not thrown. */
  _attempt(f) {
    try { f(); } catch (e) { this._fail(e); }
  }

  _fail(e) {
    const panic = panicOf(e);
    if (panic) { panicked(panic); return; }
    const text = message(e);
    const shown = this.dispatchEvent(new CustomEvent('error', { detail: { message: text }, cancelable: true }));
    this._err.textContent = text;
    this._err.hidden = !shown;
  }
}

for (const [prop, [attr, fallback]] of Object.entries(STRINGS)) {
  Object.defineProperty(BlastViewElement.prototype, prop, {
    get() { return this.getAttribute(attr) ?? fallback; },
    set(v) { if (v === null || v === undefined) this.removeAttribute(attr); else this.setAttribute(attr, String(v)); },
    configurable: true, enumerable: true,
  });
}
for (const [prop, [attr, fallback]] of Object.entries(NUMBERS)) {
  Object.defineProperty(BlastViewElement.prototype, prop, {
    get() { const a = this.getAttribute(attr); return a === null ? fallback : Number(a); },
    set(v) { if (v === null || v === undefined) this.removeAttribute(attr); else this.setAttribute(attr, String(v)); },
    configurable: true, enumerable: true,
  });
}
for (const [prop, attr] of Object.entries(BOOLEANS)) {
  Object.defineProperty(BlastViewElement.prototype, prop, {
    get() { return this.hasAttribute(attr); },
    set(v) { this.toggleAttribute(attr, Boolean(v)); },
    configurable: true, enumerable: true,
  });
}

/** Reads a load() source: null for the teapot, else {name, bytes, names, extra}. */
async function readSource(source) {
  if (source === null || source === undefined || source === '') return null;
  if (typeof source === 'string') return fetchModel(source);
  if (typeof File !== 'undefined' && source instanceof File) return readFiles([source]);
  if (typeof source[Symbol.iterator] === 'function' && !ArrayBuffer.isView(source)) return readFiles([...source]);
  if (typeof Blob !== 'undefined' && source instanceof Blob) return { name: 'model.glb', bytes: new Uint8Array(await source.arrayBuffer()), names: [], extra: [] };
  const bytes = source instanceof Uint8Array ? source : new Uint8Array(source.buffer ?? source);
  return { name: 'model.glb', bytes, names: [], extra: [] };
}

/** BlastViewElement.dracoDecoderUrl as an absolute URL (the worker resolves against its own
 *  location), or null for the default folder. */
function dracoBase() {
  const url = BlastViewElement.dracoDecoderUrl;
  return url == null ? null : new URL(String(url), document.baseURI).href;
}

/** Whether the file's extensionsUsed or extensionsRequired names KHR_draco_mesh_compression.
 *  Cheap: only the JSON (a .glb's JSON chunk) is read, and parsed only if it holds the name. A
 *  file that cannot be read so is left to the loader, which says what is wrong with it. */
function declaresDraco(bytes) {
  try {
    const data = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const glb = bytes.byteLength >= 20 && data.getUint32(0, true) === 0x46546c67; // "glTF"
    const text = new TextDecoder().decode(glb ? bytes.subarray(20, 20 + data.getUint32(12, true)) : bytes);
    if (!text.includes('KHR_draco_mesh_compression')) return false;
    const json = JSON.parse(text);
    return ['extensionsUsed', 'extensionsRequired'].some((k) => Array.isArray(json[k]) && json[k].includes('KHR_draco_mesh_compression'));
  } catch {
    return false;
  }
}

/** A model from a URL; for a .gltf, the files it refers to too (the loader's own list of
 *  them: percent-decoded paths relative to the .gltf, fetched relative to its URL). */
async function fetchModel(source) {
  const url = new URL(source, document.baseURI);
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${source}: HTTP ${res.status}`);
  const bytes = new Uint8Array(await res.arrayBuffer());
  const name = decodeURIComponent(url.pathname.split('/').pop() || 'model.glb');
  let names = [], extra = [];
  if (/\.gltf$/i.test(name)) {
    names = await cutter.externalUris(bytes);
    extra = await Promise.all(names.map(async (u) => {
      // Each decoded segment encoded again, so that "#", "?" or "%" in a file name stay in it.
      const r = await fetch(new URL(u.split('/').map(encodeURIComponent).join('/'), url));
      if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
      return new Uint8Array(await r.arrayBuffer());
    }));
  }
  return { name, bytes, names, extra };
}

async function readFiles(files) {
  const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name)) ?? (files.length === 1 ? files[0] : null);
  if (!main) throw new Error('choose a .glb or .gltf file (with its .bin and images for a .gltf)');
  const others = files.filter((f) => f !== main);
  return {
    name: main.name,
    bytes: new Uint8Array(await main.arrayBuffer()),
    names: others.map((f) => f.name),
    extra: await Promise.all(others.map(async (f) => new Uint8Array(await f.arrayBuffer()))),
  };
}

/** "u=120; a=0.3" → [["u", "120"], ["a", "0.3"]] */
function parseParams(text) {
  return text.split(/[;,]/).map((s) => s.trim()).filter(Boolean).map((s) => {
    const i = s.indexOf('=');
    if (i < 0) throw new Error(`params: "${s}" is not name=value`);
    return [s.slice(0, i).trim(), s.slice(i + 1).trim()];
  });
}

function safeParse(text) {
  try { return parseParams(text ?? ''); } catch { return []; }
}

const formatParams = (map) => [...map].map(([k, v]) => `${k}=${v}`).join('; ');

if (!customElements.get('blast-view')) customElements.define('blast-view', BlastViewElement);
