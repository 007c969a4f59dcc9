// The settings of a running <blast-view>: the simulation parameters (the params attribute and
// property, and the parameter table), the mode, the blast point, the overlays drawn, the solver
// and whether the camera follows the blast. An attribute change takes effect at once on a
// running view; set before the view starts, it is read at start (`_startSettings`).
//
// params: "u=120; a=0.3", names as in parameter_table(); in relative mode the values are the
// teapot's and scale with the model. Setting the attribute applies the values it lists (the
// others keep theirs). The `params` property reads every parameter's current value as an
// object; set (an object or such a string), it applies the values, all or none, and merges them
// into the attribute. A value that re-cuts (the shell thickness) is cut in the loading worker.
import { OVERLAYS, defaultOf } from './attributes.js';

// The user's reduced-motion setting (prefers-reduced-motion): no flash, no autoplay. Views
// that drew their overlays are told when it changes (weakly held: a view dropped is forgotten).
const calmQuery = typeof matchMedia === 'function' ? matchMedia('(prefers-reduced-motion: reduce)') : null;
export const reducedMotion = () => !!calmQuery?.matches;
const following = new Set();
calmQuery?.addEventListener?.('change', () => {
  for (const ref of [...following]) {
    const el = ref.deref();
    if (!el) { following.delete(ref); continue; }
    try { if (el.isConnected && el._view) el._applyShow(); } catch { /* the show attribute was checked when set */ }
  }
});

/** "u=120; a=0.3" → [["u", "120"], ["a", "0.3"]] */
export function parseParams(text) {
  return text.split(/[;,]/).map((s) => s.trim()).filter(Boolean).map((s) => {
    const i = s.indexOf('=');
    if (i < 0) throw new Error(`params: "${s}" is not name=value`);
    return [s.slice(0, i).trim(), s.slice(i + 1).trim()];
  });
}

/** parseParams, or nothing for text that does not parse. */
export function safeParse(text) {
  try { return parseParams(text ?? ''); } catch { return []; }
}

const formatParams = (map) => [...map].map(([k, v]) => `${k}=${v}`).join('; ');

/** The solver attribute's value, or its default when absent or blank. */
const solverOf = (value) => (value ?? '').trim() || defaultOf('solver');

export const SettingsMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._table = null; // parameter_table() of the build the view runs on
    this._point = null; // the blast point last reported by blast-change
    this._paramAction = null; // the parameter re-cut that will take the value asked for last
  }

  _attributeChanged(name, value) {
    if (!['blast', 'params', 'mode', 'show', 'solver', 'follow'].includes(name)) super._attributeChanged(name, value);
    else if (!this._view) { /* read when the view starts */ }
    else if (name === 'blast') this._attempt(() => { this._applyBlast(); this._blastMoved('attribute'); });
    else if (name === 'params') this._attempt(() => this._applyParams(parseParams(value ?? '')));
    else if (name === 'mode') this._attempt(() => { this._view.set_mode(value || defaultOf('mode')); this._reflectParams(); });
    else if (name === 'show') this._attempt(() => this._applyShow());
    else if (name === 'solver') this._attempt(() => this._view.set_solver(solverOf(value)));
    else this._attempt(() => this._applyFollow());
  }

  get blastPoint() { return this._view ? [...this._view.blast_point()] : null; }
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

  /** What the attributes ask of a view that has just started, before its first model is in:
   *  units, mode, solver and parameters (in place: a thickness rebuilds the whole teapot, which
   *  has no cut yet, and the cut to come, or the src attribute's, takes it). */
  _startSettings(view) {
    this._table = this._wasm.parameter_table();
    if (this.hasAttribute('units')) view.set_units(this.getAttribute('units'));
    if (this.hasAttribute('mode')) view.set_mode(this.getAttribute('mode'));
    if (this.hasAttribute('solver')) this._attempt(() => view.set_solver(solverOf(this.getAttribute('solver'))));
    this._applyParams(parseParams(this.getAttribute('params') ?? ''), { here: true });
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

  /** follow="blast" (default): the view backs off as the debris spreads, until the user
   *  moves the camera; "off": it stays. */
  _applyFollow() {
    const f = this.follow.trim() || defaultOf('follow');
    if (f !== 'blast' && f !== 'off') throw new Error(`follow "${f}": use blast or off`);
    this._view.set_follow(f === 'blast');
  }

  _applyShow() {
    const on = this.show.split(/[\s,]+/).filter(Boolean);
    const unknown = on.filter((t) => !OVERLAYS.includes(t));
    if (unknown.length) throw new Error(`show: unknown overlay "${unknown[0]}" (use ${OVERLAYS.join(', ')})`);
    // No flash for a user who asked for reduced motion, whatever the page lists; re-applied
    // when the user changes the setting.
    const calm = reducedMotion();
    if (!this._calmRef) { this._calmRef = new WeakRef(this); following.add(this._calmRef); }
    for (const t of OVERLAYS) this._view.set_toggle(t, on.includes(t) && !(t === 'flash' && calm));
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
};
