// The pointer on a <blast-view>'s canvas: drag orbits, right- or shift-drag pans, the wheel
// zooms, and with place-on-click a click (not a drag) on the model places the blast just inside
// the surface hit (blast-change). pointercancel (the browser took the pointer) ends a drag
// without a click. The canvas's listeners also take the loss and restoration of its WebGL
// context to gpu.js.

export const PointerMixin = (Base) => class extends Base {
  constructor() {
    super();
    this._wireCanvas(this.shadowRoot.querySelector('canvas'));
  }

  /** Listens on `canvas` (each fresh canvas gets its own); canvas._unwire() stops. */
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
    const restored = () => this._contextRestored();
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
};
