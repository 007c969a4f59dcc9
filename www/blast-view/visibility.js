// Whether a <blast-view> is in sight, and whether it is within reach. Out of sight, a view
// neither simulates nor draws; half a viewport or more away it also gives its GPU context up
// (browsers keep only about 16 WebGL contexts alive, see many.html), and takes a new one when
// it comes back (gpu.js). The margin spares the rebuild to views scrolled just out and back.
// A view starts when it first comes into sight, so `ready` of an element below the fold
// resolves once it is scrolled to.

const observe = (f, rootMargin) => (typeof IntersectionObserver === 'function'
  ? new IntersectionObserver((entries) => { for (const e of entries) f(e.target, e.isIntersecting); }, { rootMargin })
  : null);
const sight = observe((el, on) => el._seen(on), '0px');
const reach = observe((el, on) => el._reach(on), '50%');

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

export const VisibilityMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._visible = !sight; // in sight (known once the IntersectionObserver has reported)
    this._sightKnown = false; // the IntersectionObserver has reported on this element
    this._inReach = true; // not farther than the margin of `reach`
    this._whenSeen = null; // resolves the wait of a view that starts out of sight
  }

  connectedCallback() {
    super.connectedCallback();
    sight?.observe(this);
    reach?.observe(this);
  }

  disconnectedCallback() {
    super.disconnectedCallback();
    sight?.unobserve(this);
    reach?.unobserve(this);
    this._visible = !sight;
    this._sightKnown = false;
    this._inReach = true;
  }

  /** Resolves once the element is in sight (at once if it is). Before the observer's first
   *  report, a view whose box is on screen need not wait for it. */
  async _untilSeen() {
    if (!this._visible && !this._sightKnown && inViewNow(this)) this._visible = true;
    if (!this._visible) await new Promise((res) => { this._whenSeen = res; });
  }

  /** In sight or not: the loop runs only in sight (a view starts only then, too). */
  _seen(visible) {
    this._visible = visible;
    this._sightKnown = true;
    if (visible) this._inReach = true;
    if (visible && this._whenSeen) { this._whenSeen(); this._whenSeen = null; }
    if (this._view) this._sightChanged(visible);
  }

  /** Farther than the margin: the GPU context is given up. */
  _reach(near) {
    this._inReach = near;
    if (!near && this._view) this._hide();
  }
};
