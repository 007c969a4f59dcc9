// What runs in a page rather than in Node: the widget page's helpers, written as a function
// that page.evaluate runs there, and modules of this folder that a page imports as they are.
import { fileURLToPath } from 'node:url';

/** The path under which a page asks for the modules of this folder: no page of www/ has it,
 *  and each page's requests for it are answered from the file here. */
const PREFIX = '/e2e-lib/';

/** Makes the exports `names` of `file` (a module of this folder that imports nothing, such as
 *  grid-glb.mjs) globals of page `p`, imported by the page itself. */
export async function defineFromModule(p, file, ...names) {
  const path = fileURLToPath(new URL(file, import.meta.url));
  await p.route(`**${PREFIX}${file}`, (r) => r.fulfill({ path, contentType: 'text/javascript' }));
  await p.evaluate(async ({ url, names }) => {
    const m = await import(url);
    for (const n of names) {
      if (!(n in m)) throw new Error(`${url} exports no ${n}`);
      window[n] = m[n];
    }
  }, { url: PREFIX + file, names });
}

/**
 * Run in a page (`page.evaluate(widgetHelpers)`): defines there
 * - `makeWidget(attrs)`: a started 400 × 300 widget, WebGL2 and 20 pieces unless `attrs` say;
 * - `until(f, ms)`: resolves when `f()` holds, checked every frame (rejects after `ms`);
 * - `frames(w, n)`: resolves after `n` of the widget's frames;
 * - `within(promise, ms, what)`: the promise, or an error naming `what` after `ms`;
 * - `pointer(w, type, fx, fy, extra)`: a pointer event at a fraction of the canvas;
 * - `loseGpu(w)`: loses the widget's GPU context as a driver reset would (WebGL:
 *   `WEBGL_lose_context`, restored at once; WebGPU: the device destroyed) and resolves when it
 *   is rebuilt, to `{ events, ms, whileLost, noticeAfter }`: the gpu-lost / gpu-restored events
 *   (with the notice's state at the loss), the milliseconds from the loss to gpu-restored,
 *   whether the view said it was lost meanwhile (WebGL) and whether the notice is hidden after.
 * Playwright sends the function's source to the page, so it may use nothing from Node.
 */
export function widgetHelpers() {
  window.makeWidget = async (attrs = {}) => {
    const w = document.createElement('blast-view');
    w.setAttribute('backend', 'webgl');
    w.setAttribute('pieces', '20');
    for (const [k, v] of Object.entries(attrs)) w.setAttribute(k, v);
    w.style.width = '400px'; w.style.height = '300px';
    document.body.prepend(w);
    await w.ready;
    return w;
  };
  window.until = (f, ms = 20_000) => new Promise((res, rej) => {
    const t0 = performance.now();
    const k = () => { if (f()) res(); else if (performance.now() - t0 > ms) rej(new Error(`timed out: ${f}`)); else requestAnimationFrame(k); };
    k();
  });
  window.frames = (w, n) => new Promise((res) => {
    let k = 0;
    const f = () => { if (++k >= n) { w.removeEventListener('frame', f); res(); } };
    w.addEventListener('frame', f);
  });
  window.within = (promise, ms, what) => Promise.race([
    promise, new Promise((_, rej) => setTimeout(() => rej(new Error(`${what}: not after ${ms / 1000} s`)), ms)),
  ]);
  window.pointer = (w, type, fx, fy, extra = {}) => {
    const c = w.shadowRoot.querySelector('canvas'), b = c.getBoundingClientRect();
    c.dispatchEvent(new PointerEvent(type, { clientX: b.left + fx * b.width, clientY: b.top + fy * b.height, pointerId: 1, bubbles: true, button: 0, ...extra }));
  };
  window.loseGpu = async (w) => {
    const notice = w.shadowRoot.querySelector('[part=notice]');
    const out = { events: [] };
    const lost = (e) => out.events.push(['gpu-lost', e.detail.backend, notice.hidden, notice.textContent]);
    w.addEventListener('gpu-lost', lost);
    const restored = new Promise((res) => w.addEventListener('gpu-restored', (e) => { out.events.push(['gpu-restored', e.detail.backend]); res(); }, { once: true }));
    const t0 = performance.now();
    if (w.view.backend() === 'webgl') {
      const ext = w.shadowRoot.querySelector('canvas').getContext('webgl2').getExtension('WEBGL_lose_context');
      ext.loseContext();
      await until(() => !notice.hidden);
      out.whileLost = w.view.gpu_lost();
      ext.restoreContext();
    } else {
      w.view.lose_gpu_for_test();
    }
    await within(restored, 60_000, 'gpu-restored');
    out.ms = performance.now() - t0;
    out.noticeAfter = notice.hidden;
    w.removeEventListener('gpu-lost', lost);
    return out;
  };
}
