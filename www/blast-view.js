// <blast-view>: an embeddable blast widget. Each element owns its canvas, its GPU context and
// its animation loop, and releases them when removed from the document. The demo page
// (index.html) is a control panel around one of these; blast-view.d.ts types it, and
// docs/widget.md is its reference (attributes, properties, methods, events, parts).
//
//   <script type="module" src="blast-view.js"></script>
//   <blast-view src="model.glb" pieces="86" autoplay controls alt="A teapot"></blast-view>
//
// The element is a base and features, as <model-viewer> is built: blast-view/base.js holds the
// shadow tree, the attribute table (blast-view/attributes.js, the one source of the defaults)
// turned into reflecting properties, and the reporting of failures; each feature is a mixin
// in a module of its own under blast-view/, with its own fields, attributes and methods. An
// attribute change takes effect at once on a running view; set before the view starts, it is
// read at start. A rejected value set through a property or a method throws (and fires
// `error`); one set through an attribute only fires `error` and shows the error box.
import { BlastViewBase } from './blast-view/base.js';
import { VisibilityMixin } from './blast-view/visibility.js';
import { DropMixin } from './blast-view/drop.js';
import { PointerMixin } from './blast-view/pointer.js';
import { TextureMixin } from './blast-view/texture.js';
import { GpuContextMixin, gpuOptions } from './blast-view/gpu.js';
import { CutMixin } from './blast-view/cut.js';
import { LoadingMixin } from './blast-view/loading.js';
import { SettingsMixin } from './blast-view/settings.js';
import { PlaybackMixin } from './blast-view/playback.js';
import { LifecycleMixin } from './blast-view/lifecycle.js';
import { dracoOptions } from './blast-view/source.js';
import { liveViews, restart, selfTestPanic } from './blast-view/wasm.js';
import { cutter } from './cutter.js';

// From the base outwards: each feature's connectedCallback runs after those before it in this
// list (the view starts last, once the element is observed), and an attribute change goes to
// the last feature first, each passing on the attributes that are not its own.
const FEATURES = [
  VisibilityMixin, // in sight, within reach
  DropMixin, // files dropped on the element
  PointerMixin, // orbit, pan, zoom, pick; the canvas's context events
  TextureMixin, // the model's base-colour images
  GpuContextMixin, // the GPU context's life: made, lost, released, restored
  CutMixin, // cut actions in the loading worker, staged into the view; progress, Cancel
  LoadingMixin, // load(), recut(), bake(); src, pieces, seed, parts, units
  SettingsMixin, // params, mode, blast, show, solver, follow
  PlaybackMixin, // the frame loop, the clock, the pace and the controls
  LifecycleMixin, // start, stop, restart, and the rebuild after a panic
];

export class BlastViewElement extends FEATURES.reduce((Base, feature) => feature(Base), BlastViewBase) {
  /** Elements currently holding a live view (for leak checks). */
  static get live() { return liveViews.count; }
  static set live(n) { liveViews.count = n; }

  /** Milliseconds before a view whose GPU context is lost tries again by itself (the browser
   *  did not restore the WebGL context, or no new context could be had); a pointer or key
   *  press on the view tries at once. */
  static get gpuRetryMs() { return gpuOptions.retryMs; }
  static set gpuRetryMs(ms) { gpuOptions.retryMs = ms; }

  /** The folder (URL) the Draco decoder's files are fetched from, for files that use
   *  KHR_draco_mesh_compression; null: ./draco/ beside the module. */
  static get dracoDecoderUrl() { return dracoOptions.decoderUrl; }
  static set dracoDecoderUrl(url) { dracoOptions.decoderUrl = url; }

  /** Bytes of the loading worker's wasm memory after its last cut (0 before the first): the
   *  page's own instance is `view`'s; the worker serves every view on the page. */
  static get workerMemoryBytes() { return cutter.memoryBytes; }

  /** Re-instantiates the wasm module and rebuilds every <blast-view> on the page from its
   *  attributes and the model it last loaded (what a panic does by itself; also after repeated
   *  panics stopped the automatic restarts). Resolves to true when every view is loaded. */
  static restart() { return restart(); }

  /** Test hook: makes the wasm module panic with `message`, as a bug would, so that the
   *  recovery can be tested. Resolves (as restart()) once the views are rebuilt. */
  static selfTestPanic(message) { return selfTestPanic(message); }
}

if (!customElements.get('blast-view')) customElements.define('blast-view', BlastViewElement);
