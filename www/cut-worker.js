// The loading worker of <blast-view>: one per page, serving every view. It runs the core build
// (./pkg-core: the loader and the cut, no wgpu), so that parsing a file and cutting it never
// block the page's thread; blast-view.js sends it a packed request and installs the packed
// result it hands back (its arrays transferred, not copied).
//
// Messages in:  { id, slot, kind: 'gltf' | 'teapot' | 'recut', request, model?, file?, draco? }
//               (draco: {decoder}, for a file whose meshes are Draco-compressed; draco.js
//               decodes them here first, with the decoder in folder `decoder` or in ./draco/)
//               { forget: slot }
// Messages out: { id, progress }           now and then, the fraction done (0 to 1)
//               { id, result, memory }     the packed cut (a Uint8Array, then Uint32Arrays) and
//                                          the bytes of this instance's memory
//               { id, needModel: true }    a re-cut for a view whose model this worker lacks
//               { id, error, panic }       the reason; `panic`: the instance is poisoned
import init, * as core from './pkg-core/blastfield.js';

const message = (e) => (e && e.message) ? e.message : String(e);

/** draco.js, imported for the first file that needs it. */
async function dracoModule() {
  try {
    return await import('./draco.js');
  } catch (e) {
    throw new Error(`the Draco decoder could not be loaded from ${new URL('./draco.js', import.meta.url).href}: ${message(e)}`);
  }
}
const ready = init();
ready.catch(() => {}); // reported with the first job

self.onmessage = async ({ data }) => {
  if (data.forget !== undefined) {
    try { await ready; core.worker_forget(data.forget); } catch { /* nothing held */ }
    return;
  }
  const { id, slot, kind, request, model = null, draco = null } = data;
  let { file = null } = data;
  let exports;
  try {
    exports = await ready;
  } catch (e) {
    self.postMessage({ id, error: `the loading worker could not start: ${message(e)}`, start: true });
    return;
  }
  if (kind === 'recut' && !model && !core.worker_has_model(slot)) {
    self.postMessage({ id, needModel: true });
    return;
  }
  try {
    if (file && draco) file = await (await dracoModule()).decodeDraco(file, core, draco.decoder ?? undefined);
    const progress = (f) => self.postMessage({ id, progress: f });
    const result = core.worker_cut(slot, kind, request, model, file?.name ?? '', file?.bytes ?? new Uint8Array(0),
      file?.names ?? [], file?.extra ?? [], progress);
    self.postMessage({ id, result, memory: exports.memory.buffer.byteLength }, result.map((a) => a.buffer));
  } catch (e) {
    const panic = core.last_panic() ?? (e instanceof WebAssembly.RuntimeError ? message(e) : null);
    self.postMessage({ id, error: panic ? `internal error in the loading worker: ${panic}` : message(e), panic: !!panic });
  }
};
