// Loading a model into a <blast-view>, cutting it again, and baking its blast: load(),
// recut(), bake() and the attributes src, pieces, seed, parts and units. The work itself is a
// cut action in the loading worker (cut.js); what happens once a model is in is here: its
// texture, the blast point, pace, overlays and camera, the src attribute kept in step (load(url)
// writes it; bytes, files or the teapot remove it), the `load` and `blast-change` events, and
// autoplay. Bakes run in the loading worker too, from the scene the view packs: the view builds
// hold no baker.
import { cutter } from '../cutter.js';
import { defaultOf } from './attributes.js';
import { reducedMotion } from './settings.js';
import { readSource } from './source.js';
import { message, yieldToPage } from '../util.js';

const CUT_ATTRIBUTES = new Set(['pieces', 'seed', 'parts']);

/** The view's scene packed for a bake, as `bake_request` gives it, copied out of the view a
 *  part at a time with a turn of the page's event loop between parts. */
async function bakeParts(view) {
  const parts = view.bake_parts();
  const out = [];
  try {
    for (let p = parts.next(); p !== undefined; p = parts.next()) {
      out.push(p);
      await yieldToPage();
    }
  } finally { parts.free(); }
  return out;
}


export const LoadingMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._batch = false; // recut() is setting the cut attributes: one cut for all of them
    this._loaded = undefined; // the model last loaded (null: the teapot), for a rebuild
  }

  _attributeChanged(name, value) {
    if (name === 'src') { if (this._view) { this._ready = this.load(value ?? null); this._ready.catch(() => {}); } }
    else if (CUT_ATTRIBUTES.has(name)) { if (this._view && !this._batch) this._attemptLater(this._recut()); }
    else if (name === 'units') { if (this._view) this._attemptLater(this._setUnits(value || defaultOf('units'))); }
    else super._attributeChanged(name, value);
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
    const view = this._view;
    if (!view) throw new Error('the widget is not started');
    let bytes;
    try {
      // Packed now and copied out a part at a time, a task each (the whole cut at once was a
      // task of 60–110 ms on the page); the arrays are moved to the worker, so a worker
      // restarted after a Cancel gets the request packed again, at once.
      let packed = await bakeParts(view);
      const request = () => { const r = packed ?? view.bake_request(); packed = null; return r; };
      bytes = await cutter.run({ kind: 'bake', request, bake: { seconds: Number(seconds), fps: Number(fps) } }).done;
    } catch (e) {
      const failure = new Error(e.inPlace ? `the blast cannot be baked: ${message(e)}` : message(e));
      this._fail(failure);
      throw failure;
    }
    return new Blob([bytes], { type: 'model/gltf-binary' });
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

  /** The cut the attributes ask for: [pieces, seed, parts]. */
  _cut() {
    return [this.pieces, this.seed >>> 0, this.parts];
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
};
