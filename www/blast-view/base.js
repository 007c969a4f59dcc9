// The base of <blast-view>: the shadow tree, the attribute table turned into reflecting
// properties and `observedAttributes`, the lifecycle callbacks the features extend, and how a
// failure is reported (the `error` event and the error box).
//
// As with <model-viewer>, every attribute reflects to a property and back (`el.pieces = 20`
// writes pieces="20"; setAttribute('pieces', '20') makes `el.pieces` 20), and properties set
// on the element before the module defined it are taken over on connection. Each feature (a
// mixin over this class, see blast-view.js) extends connectedCallback and
// disconnectedCallback, calling the base's first, and handles its own attributes in
// `_attributeChanged(name, value)`, passing the others on to the base's.
import { ATTRIBUTES, ATTRIBUTE_NAMES } from './attributes.js';
import { SHADOW_HTML } from './template.js';
import { panicOf, panicked } from './wasm.js';
import { message } from '../util.js';

const DEFAULT_ALT = 'A 3-D model that can be blown apart: drag to orbit, wheel to zoom';

export class BlastViewBase extends HTMLElement {
  static observedAttributes = [...ATTRIBUTE_NAMES];

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = SHADOW_HTML;
    this._bar = root.querySelector('.bar');
    this._err = root.querySelector('.err');
    this._pace = root.querySelector('.pace');
    this._drop = root.querySelector('.drop');
    this._notice = root.querySelector('.notice');
    this._progress = root.querySelector('.progress');
    this._quiet = null; // the attribute being written by the element itself (not to be applied)
    this._ownLabel = false; // aria-label is the element's own (from alt), not the page's
  }

  connectedCallback() {
    // A property set before the element was defined is an own property that hides the
    // prototype's accessor: it is taken off and set again through the accessor.
    for (const { property } of ATTRIBUTES) {
      if (Object.prototype.hasOwnProperty.call(this, property)) { const v = this[property]; delete this[property]; this[property] = v; }
    }
    if (!this.hasAttribute('role')) this.setAttribute('role', 'img');
    this._label();
  }

  disconnectedCallback() {}

  attributeChangedCallback(name, oldValue, value) {
    if (oldValue === value || this._quiet === name) return;
    this._attributeChanged(name, value);
  }

  /** Applies a change of attribute `name` to `value` (null: removed); the features handle
   *  theirs and pass the others on. */
  _attributeChanged(name) {
    if (name === 'alt') this._label();
  }

  /** aria-label from alt; without alt, a default one unless the page labelled the element. */
  _label() {
    const alt = this.getAttribute('alt');
    if (alt === null && this.hasAttribute('aria-label') && !this._ownLabel) return;
    this._ownLabel = true;
    this.setAttribute('aria-label', alt ?? DEFAULT_ALT);
  }

  /** Sets (or removes, for null) an attribute without acting on the change. */
  _write(name, value) {
    this._quiet = name;
    try {
      if (value === null) this.removeAttribute(name); else this.setAttribute(name, value);
    } finally { this._quiet = null; }
  }

  /** For properties and methods: a failure is reported and thrown. */
  _guard(f) {
    try { return f(); } catch (e) { this._fail(e); throw e; }
  }

  /** For attribute changes: a failure is reported (error event, error box), not thrown. */
  _attempt(f) {
    try { f(); } catch (e) { this._fail(e); }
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

  /** Fires `error` and shows the error box, unless the page called preventDefault(); a panic
   *  instead drops and rebuilds every view on the page. */
  _fail(e) {
    const panic = panicOf(e);
    if (panic) { panicked(panic); return; }
    this._showError({ message: message(e) });
  }

  /** Fires `error` with `detail`, and shows detail.message in the error box unless the
   *  event's default was prevented. */
  _showError(detail) {
    const shown = this.dispatchEvent(new CustomEvent('error', { detail, cancelable: true }));
    this._err.textContent = detail.message;
    this._err.hidden = !shown;
  }
}

// The reflecting properties, one per row of the table (`params` has its own, in settings.js).
const ACCESSORS = {
  string: ({ attribute, default: fallback }) => ({
    get() { return this.getAttribute(attribute) ?? fallback; },
    set(v) { if (v === null || v === undefined) this.removeAttribute(attribute); else this.setAttribute(attribute, String(v)); },
  }),
  number: ({ attribute, default: fallback }) => ({
    get() { const a = this.getAttribute(attribute); return a === null ? fallback : Number(a); },
    set(v) { if (v === null || v === undefined) this.removeAttribute(attribute); else this.setAttribute(attribute, String(v)); },
  }),
  boolean: ({ attribute }) => ({
    get() { return this.hasAttribute(attribute); },
    set(v) { this.toggleAttribute(attribute, Boolean(v)); },
  }),
};
for (const row of ATTRIBUTES) {
  if (!ACCESSORS[row.type]) continue;
  Object.defineProperty(BlastViewBase.prototype, row.property, { ...ACCESSORS[row.type](row), configurable: true, enumerable: true });
}
