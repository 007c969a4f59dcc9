// One job of the loading worker, on the core build (./pkg-core: the loader, the cut and the
// baker, no wgpu). cut-worker.js runs it in the worker; cutter.js runs it on the page's own
// thread where no worker can run. The view builds hold neither the loader nor the baker, so
// every file, .gltf listing and bake goes through here.
//
// Jobs:    { id, slot, kind: 'gltf' | 'teapot' | 'recut', request, model?, file?, draco? }
//          (draco: {decoder}, for a file whose meshes are Draco-compressed; draco.js decodes
//          them here first, with the decoder in folder `decoder` or in ./draco/)
//          { id, kind: 'bake', request, bake: {seconds, fps} }   the scene a view packed
//          { id, kind: 'uris', file }   the files a .gltf refers to, as the loader lists them
// Replies: { id, progress }           now and then, the fraction done (0 to 1)
//          { id, result, memory? }    the packed cut (a Uint8Array, then Uint32Arrays), the
//                                     .glb bytes, or the list of names; `memory`: the bytes of
//                                     the instance's memory, where asked
//          { id, needModel: true }    a re-cut for a view whose model this instance lacks
//          { id, error, panic }       the reason; `panic`: the instance is poisoned
import { message } from './util.js';

/** The core build, instantiated: {core: the module, exports: the instance's (`memory` among
 *  them)}. `instance` > 0 asks for a module of its own (after a panic poisoned the last). */
export async function loadCore(instance = 0) {
  // A literal specifier for the first, so that bundlers follow it.
  const core = instance > 0
    ? await import(`${new URL('./pkg-core/blastfield.js', import.meta.url).href}?instance=${instance}`)
    : await import('./pkg-core/blastfield.js');
  const exports = await core.default();
  return { core, exports };
}

/** draco.js, imported for the first file that needs it. */
async function dracoModule() {
  try {
    return await import('./draco.js');
  } catch (e) {
    throw new Error(`the Draco decoder could not be loaded from ${new URL('./draco.js', import.meta.url).href}: ${message(e)}`);
  }
}

/** Runs job `data` on `{core, exports}` (from loadCore), replying through `post(reply,
 *  transfer)`. `here`: on the page's thread (the reply tells no worker's memory then);
 *  `live()`: whether the job is still wanted after a wait (the Draco decoder's loading). */
export async function runJob({ core, exports }, data, post, { here = false, live = () => true } = {}) {
  const { id, slot, kind, request, model = null, draco = null } = data;
  let { file = null } = data;
  const done = (result, transfer) => post({ id, result, ...(here ? {} : { memory: exports.memory.buffer.byteLength }) }, transfer);
  try {
    if (kind === 'recut' && !model && !core.worker_has_model(slot)) {
      post({ id, needModel: true });
      return;
    }
    if (kind === 'uris') {
      done(core.gltf_external_uris(file.bytes), []);
      return;
    }
    if (kind === 'bake') {
      const bytes = core.worker_bake(request, data.bake.seconds, data.bake.fps);
      done(bytes, [bytes.buffer]);
      return;
    }
    if (file && draco) file = await (await dracoModule()).decodeDraco(file, core, draco.decoder ?? undefined);
    if (!live()) return;
    const progress = (f) => post({ id, progress: f });
    const result = core.worker_cut(slot, kind, request, model, file?.name ?? '', file?.bytes ?? new Uint8Array(0),
      file?.names ?? [], file?.extra ?? [], progress);
    done(result, result.map((a) => a.buffer));
  } catch (e) {
    const panic = core.last_panic() ?? (e instanceof WebAssembly.RuntimeError ? message(e) : null);
    post({ id, error: panic ? `internal error in the ${here ? 'page\'s core build' : 'loading worker'}: ${panic}` : message(e), panic: !!panic });
  }
}
