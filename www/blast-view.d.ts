// Types of the <blast-view> custom element (blast-view.js; docs/widget.md is its reference).
// Importing the module defines the element; `document.querySelector('blast-view')` and
// `document.createElement('blast-view')` are then typed as BlastViewElement.
import type { BlastView } from './pkg/blastfield.js';

/** What a load (or re-cut) produced: the `load` event's detail and `modelInfo`. */
export interface BlastViewModelInfo {
  name: string;
  triangles: number;
  fragments: number;
  requested?: number;
  islands?: number;
  warnings: string[];
  /** The model has a base-colour image (the element decodes it). */
  texture: boolean;
  /** How many base-colour images its materials are drawn with (one per textured material,
   *  shared where materials share an image). */
  textures: number;
  /** The model's diagonal (m). */
  diagonal?: number;
  /** The intact model's bounding box (m, after the file's unit). */
  boundsMin?: [number, number, number];
  boundsMax?: [number, number, number];
}

/** `stats`: a snapshot of the running view. */
export interface BlastViewStats {
  fps: number;
  stepMs: number;
  frameMs: number;
  cutMs: number;
  moving: number;
  resting: number;
  fragments: number;
  triangles: number;
  grid: number;
  /** Simulated seconds per real second in force. */
  timeScale: number;
  /** How much slower than the teapot's this model's blast unfolds. */
  modelTimeScale: number;
  /** The model's diagonal (m). */
  diagonal: number;
  mode: BlastViewMode;
  units: BlastViewUnits;
  backend: 'webgpu' | 'webgl';
  adapter: string;
  /** Where the blast is stepped: in compute shaders ("gpu", WebGPU) or on the CPU. */
  solver: 'gpu' | 'cpu';
  /** The simulated time (s) `moving`, `resting` and `settled` describe: `time` on the CPU;
   *  with the GPU solver its last state read back (a few times a second, at once when paused). */
  stateTime: number;
  /** 'worker': the CPU solver steps in a worker of the view's own; 'page': on the page's
   *  thread (no worker may run here, or the GPU solver's driver). */
  solverThread: 'worker' | 'page';
  /** Simulation steps the page's thread has taken for this view: 0 while a worker steps. */
  stepsHere: number;
  /** Frames drawn since the GPU context was made: a view redraws only when its picture
   *  changes (a paused, settled or untouched view draws nothing). */
  framesDrawn: number;
  /** Simulated time since the detonation (s). */
  time: number;
  detonated: boolean;
  /** The debris is at rest and the smoke and dust are gone. */
  settled: boolean;
  /** Share of the fragments in the air: moving, touching nothing, centre more than 0.1 of
   *  the model's diagonal above the ground. */
  airborne: number;
  /** Share of the resting fragments in poses that could stand (toppling angle ≥ 10°). */
  stable: number;
  /** Whether the view follows the blast now (`follow="blast"` and the camera not moved). */
  following: boolean;
  /** Smoke and dust particles the CPU solver shows: 0 while `show` lacks `smoke`, and with
   *  the GPU solver (which steps them on the GPU and counts none). The `particles` parameter
   *  caps them (6000 by default). */
  particles: number;
}

/** One entry of `parameterTable`. */
export interface BlastViewParameter {
  name: string;
  unit: string;
  min: number;
  max: number;
  doc: string;
  default: number;
  range: [number, number];
  /** The value scales as λ^exponent with the model's size in relative mode. */
  exponent: number;
}

export type BlastViewMode = 'relative' | 'absolute';
export type BlastViewUnits = 'm' | 'cm' | 'mm' | 'in';
export type BlastViewBackend = 'auto' | 'webgpu' | 'webgl';
export type BlastViewOverlay = 'cracks' | 'front' | 'slice' | 'arrows' | 'ground';
/** What `load()` accepts: a URL, bytes, a File, or several Files (a .gltf with its .bin and
 *  images); null, undefined or '' load the built-in teapot. */
export type BlastViewSource = string | ArrayBuffer | ArrayBufferView | Blob | File | FileList | Iterable<File> | null | undefined;

export interface BlastChangeDetail {
  /** The blast point now in use (m). */
  point: [number, number, number];
  reason: 'load' | 'pick' | 'attribute' | 'units';
}

/** The element's events; each is a CustomEvent that does not bubble. */
export interface BlastViewEventMap {
  /** A model was loaded or re-cut (pieces, seed, parts or units). */
  load: CustomEvent<BlastViewModelInfo>;
  /** A load or re-cut running in the loading worker got further; `fraction` from 0 to 1. */
  progress: CustomEvent<{ action: 'load' | 'cut' | 'units'; fraction: number }>;
  /** A load was cancelled (cancelLoad(), the Cancel button, a newer load); the scene shown
   *  stays as it was. */
  cancel: CustomEvent<{ message: string }>;
  /** Cancelable: preventDefault() keeps the element's own error box hidden. `panic`: the
   *  wasm module panicked; the element is being rebuilt on a fresh instance. */
  error: CustomEvent<{ message: string; panic?: boolean }>;
  /** The GPU context was lost; the simulation waits for a new one. */
  'gpu-lost': CustomEvent<{ backend: 'webgpu' | 'webgl' }>;
  /** A new GPU context draws the same simulation again. */
  'gpu-restored': CustomEvent<{ backend: 'webgpu' | 'webgl' }>;
  detonate: CustomEvent<null>;
  reset: CustomEvent<null>;
  play: CustomEvent<null>;
  pause: CustomEvent<null>;
  /** Every fragment at rest or out of view after a detonation. */
  settled: CustomEvent<null>;
  'blast-change': CustomEvent<BlastChangeDetail>;
  /** After each drawn frame; `time` is the frame's timestamp (ms). */
  frame: CustomEvent<{ time: number }>;
}

export declare class BlastViewElement extends HTMLElement {
  static readonly observedAttributes: string[];
  /** Elements currently holding a live view (for leak checks). */
  static live: number;
  /** Milliseconds (default 3000) before a view whose GPU context is lost tries again by itself
   *  (the browser did not restore the WebGL context, or no new one could be had); a pointer or
   *  key press on the view tries at once. */
  static gpuRetryMs: number;
  /** The folder (URL) holding the Draco decoder's files (draco_decoder.js and
   *  draco_decoder.wasm), fetched only for a file that uses KHR_draco_mesh_compression; null
   *  (default): the draco/ folder beside the widget's module. */
  static dracoDecoderUrl: string | null;
  /** Bytes of the loading worker's wasm memory after its last cut (0 before the first); the
   *  worker serves every view on the page. */
  static readonly workerMemoryBytes: number;
  /** A fresh wasm module instance and every <blast-view> on the page rebuilt from its
   *  attributes and the model it last loaded (what a panic does by itself). Resolves to true
   *  when every view is loaded again. */
  static restart(): Promise<boolean>;
  /** Test hook: makes the wasm module panic with `message`, to test the recovery; resolves as
   *  restart(). */
  static selfTestPanic(message: string): Promise<boolean>;

  // ---- Properties reflecting attributes ------------------------------------------------
  /** `src`: URL of a .glb/.gltf; null: the built-in teapot. */
  src: string | null;
  /** `pieces` (default 86). */
  pieces: number;
  /** `seed` (default 1). */
  seed: number;
  /** `parts`: one fragment per part of the model. */
  parts: boolean;
  /** `blast`: "x,y,z" in metres, applied on every load; null: the model's default point. */
  blast: string | null;
  /** `mode` (default "relative"). */
  mode: BlastViewMode;
  /** `units` (default "m"). */
  units: BlastViewUnits;
  /** `time-scale`: "model" (default), "real" or simulated seconds per real second. */
  timeScale: string;
  /** `speed`: playback multiplier on top of time-scale (default 1). */
  speed: number;
  /** `show`: the overlays drawn, space-separated (default "cracks ground flash smoke"; `flash`,
   *  the flash and fireball, stays off where the user prefers reduced motion; `smoke`, the
   *  smoke and dust, on either solver). */
  show: string;
  /** `backend` (default "auto"); a change restarts the view. */
  backend: BlastViewBackend;
  /** `solver`: "auto" (default: the GPU on WebGPU, the CPU on WebGL2), "gpu" or "cpu". */
  solver: 'auto' | 'gpu' | 'cpu';
  /** `follow`: "blast" (default: the view backs off as the debris spreads, until the user
   *  moves the camera) or "off". */
  follow: 'blast' | 'off';
  /** `alt`: the accessible description (the element's aria-label). */
  alt: string | null;
  /** `autoplay`: detonate on load, unless the user prefers reduced motion. */
  autoplay: boolean;
  /** `controls`: the element's own Detonate / Reset buttons. */
  controls: boolean;
  /** `place-on-click`: a click on the model places the blast there. */
  placeOnClick: boolean;
  /** `drop-files`: files dropped on the element are loaded. */
  dropFiles: boolean;
  /** Reads every parameter's current value; setting (an object or "name=value; ...") applies
   *  the values, all or none, throws on an invalid one, and merges them into `params`. */
  get params(): Record<string, number>;
  set params(value: Record<string, number | string> | string | null | undefined);

  // ---- Read-only state -----------------------------------------------------------------
  /** The underlying BlastView once started, else null. */
  readonly view: BlastView | null;
  /** Resolves to the model info when the current model is loaded and cut (a view draws the
   *  teapot whole before); rejects on failure. A src or backend change, or a rebuild after a
   *  panic, renews it. A view starts when it first comes into sight. */
  readonly ready: Promise<BlastViewModelInfo | undefined>;
  readonly stats: BlastViewStats | null;
  readonly modelInfo: BlastViewModelInfo | null;
  /** The blast point in use [x, y, z] (m). */
  readonly blastPoint: [number, number, number] | null;
  readonly paused: boolean;
  /** The SI value of each parameter this model uses. */
  readonly effectiveParams: Record<string, number>;
  readonly parameterTable: BlastViewParameter[];
  readonly unitNames: string[];

  // ---- Methods -------------------------------------------------------------------------
  /** Sets off the blast (from the start if it already ran). */
  detonate(): void;
  /** Puts the fragments back. */
  reset(): void;
  /** Stops the simulation clock (rendering and the camera go on). */
  pause(): void;
  /** Lets the simulation clock run again. */
  play(): void;
  /** Pauses and advances one fixed step (τ). */
  step(): void;
  /** Loads a model (parsed and cut in the loading worker; the old scene runs meanwhile);
   *  resolves to its info, rejects (and fires `error`) on failure, or with an AbortError
   *  (and fires `cancel`) when cancelled. */
  load(source: BlastViewSource): Promise<BlastViewModelInfo>;
  /** Sets the given cut attributes and re-cuts once, in the loading worker; null before the
   *  view has started. */
  recut(options?: { pieces?: number; seed?: number; parts?: boolean }): Promise<BlastViewModelInfo | null>;
  /** Stops the loads and re-cuts in progress or waiting (what the Cancel button does); their
   *  promises reject with an AbortError and the scene stays as it was. */
  cancelLoad(reason?: string): void;
  /** Bakes the blast from the start into a .glb (one node per fragment, one animation), in the
   *  loading worker: the view keeps running. Rejects (and fires `error`) with the reason. */
  bake(seconds?: number, fps?: number): Promise<Blob>;
  /** Camera back to the start view of the model. */
  frameModel(): void;
  /** Air speed v(r) (m/s) along +x from the blast point out to `extent` (m). */
  speedProfile(samples?: number): { speeds: Float32Array; extent: number } | null;

  addEventListener<K extends keyof BlastViewEventMap>(type: K, listener: (this: BlastViewElement, ev: BlastViewEventMap[K]) => any, options?: boolean | AddEventListenerOptions): void;
  addEventListener<K extends Exclude<keyof HTMLElementEventMap, keyof BlastViewEventMap>>(type: K, listener: (this: BlastViewElement, ev: HTMLElementEventMap[K]) => any, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof BlastViewEventMap>(type: K, listener: (this: BlastViewElement, ev: BlastViewEventMap[K]) => any, options?: boolean | EventListenerOptions): void;
  removeEventListener<K extends Exclude<keyof HTMLElementEventMap, keyof BlastViewEventMap>>(type: K, listener: (this: BlastViewElement, ev: HTMLElementEventMap[K]) => any, options?: boolean | EventListenerOptions): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}

declare global {
  interface HTMLElementTagNameMap {
    'blast-view': BlastViewElement;
  }
}
