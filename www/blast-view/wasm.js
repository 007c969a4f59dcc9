// The page's wasm builds for <blast-view>, and the recovery from a panic in them.
//
// Two builds of one source (`make web`): ../pkg-webgpu draws with WebGPU only and is about a
// quarter of the download; ../pkg draws with WebGL2 only (wgpu's GL back end, the shaders as
// naga IR made when the crate is built). A view takes the first when it draws with WebGPU
// (backend "webgpu", or "auto" where navigator.gpu yields an adapter) and the second otherwise,
// so a page whose views all draw with WebGPU never fetches the WebGL2 build.
//
// A panic in the wasm module (a bug) poisons its instance: every widget on the page then fires
// `error` (detail.panic true) and is rebuilt on a fresh instance from its attributes and the
// model it last loaded; after 3 panics in 30 s they stay down until BlastViewElement.restart().
import { message } from '../util.js';

const BUILD_URLS = {
  webgpu: new URL('../pkg-webgpu/blastfield.js', import.meta.url).href,
  webgl: new URL('../pkg/blastfield.js', import.meta.url).href,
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

/** The connected <blast-view> elements, which a panic drops and a restart rebuilds. */
export const elements = new Set();
/** How many elements hold a live view now (BlastViewElement.live, for leak checks). */
export const liveViews = { count: 0 };

/** The bindings of build `kind` ("webgpu" | "webgl"), instantiated. */
export async function ensureWasm(kind) {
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

/** The instances made so far (for the panic checks). */
export const liveBindings = () => Object.values(builds).map((b) => b?.bindings).filter(Boolean);

// Whether WebGPU yields an adapter here, asked once per page: "auto" views then take the
// WebGPU build (fetched meanwhile where the browser has navigator.gpu).
export const hasWebGPU = typeof navigator !== 'undefined' && !!navigator.gpu;
let probe = null;
export const webgpuWorks = () => (probe ??= hasWebGPU
  ? navigator.gpu.requestAdapter().then((a) => !!a, () => false)
  : Promise.resolve(false));

/** The panic behind `e`, if there was one: the instance's last_panic(), or a trap. */
export function panicOf(e) {
  let text = null;
  for (const b of liveBindings()) {
    try { text ||= b.last_panic() ?? null; } catch { /* a poisoned instance may throw here too */ }
  }
  if (text) return text;
  return typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError ? message(e) : null;
}

/** A panic happened: every element drops its view and fires `error`; then, unless panics keep
 *  coming (3 in 30 s), all are rebuilt on a fresh instance. */
export function panicked(text) {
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

/** BlastViewElement.restart(): what a panic does by itself, also after repeated panics stopped
 *  the automatic restarts. */
export async function restart() {
  while (swapping) await swapping.catch(() => {});
  stopped = null;
  autoRestarts = [];
  return restartAll();
}

/** BlastViewElement.selfTestPanic(): makes the wasm module panic with `text`, as a bug would. */
export async function selfTestPanic(text) {
  const b = liveBindings()[0] ?? await ensureWasm('webgl');
  try {
    b.self_test_panic(String(text));
  } catch (e) {
    const panic = panicOf(e);
    if (panic) return panicked(panic);
    throw e;
  }
  return false;
}
