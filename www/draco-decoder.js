// Google's Draco decoder (the draco3d npm package) for draco.js: loaded once per page or worker
// from a folder holding its two files (by default ./draco/ beside this module, where `make web`
// copies them; BlastViewElement.dracoDecoderUrl names another), and one Draco bufferView
// decoded with it into typed arrays. draco.js imports this module, and it is fetched only with
// draco.js, for a file that declares KHR_draco_mesh_compression.
import { message } from './util.js';

/** Where the decoder files are by default: the `draco/` folder beside this module. */
export const DEFAULT_DECODER_BASE = new URL('./draco/', import.meta.url).href;
/** draco3d's decoder: a universal Emscripten build (browser, worker, Node) and its wasm. */
export const DECODER_FILES = { script: 'draco_decoder.js', wasm: 'draco_decoder.wasm' };

// componentType → [typed array, the decoder's data type name]
export const COMPONENTS = {
  5120: [Int8Array, 'DT_INT8'], 5121: [Uint8Array, 'DT_UINT8'], 5122: [Int16Array, 'DT_INT16'],
  5123: [Uint16Array, 'DT_UINT16'], 5125: [Uint32Array, 'DT_UINT32'], 5126: [Float32Array, 'DT_FLOAT32'],
};
/** Components per element of each accessor type. */
export const WIDTH = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

/** An error in the file's data, with a message for the user; `trapped`: the decoder itself
 *  failed (threw, or trapped on data it could not handle). */
export class DracoError extends Error {}

// Decoder base URL → promise of the instantiated module. A failed load is forgotten, so that
// a later file tries again (the network may be back); so is a module that trapped.
const decoders = new Map();

/** The Draco decoder module from the folder `base` (a URL; default: ./draco/ beside this
 *  module), instantiated once per page and base. Rejects with "the Draco decoder could not be
 *  loaded from URL: why". */
export function loadDecoder(base = DEFAULT_DECODER_BASE) {
  const folder = new URL(String(base).replace(/\/?$/, '/'), globalThis.document?.baseURI ?? globalThis.location.href).href;
  let ready = decoders.get(folder);
  if (!ready) {
    ready = instantiate(folder);
    decoders.set(folder, ready);
    ready.catch(() => { if (decoders.get(folder) === ready) decoders.delete(folder); });
  }
  return ready;
}

/** Forgets the decoder module `module` (a promise loadDecoder gave), which trapped: its
 *  instance may be broken, and the next file gets a new one. */
export function forgetDecoder(module) {
  for (const [folder, ready] of decoders) if (ready === module) decoders.delete(folder);
}

async function instantiate(folder) {
  const scriptUrl = new URL(DECODER_FILES.script, folder).href, wasmUrl = new URL(DECODER_FILES.wasm, folder).href;
  const failed = (url, why) => new Error(`the Draco decoder could not be loaded from ${url}: ${why}`);
  // The wasm is fetched here rather than by Emscripten, so that an HTTP error is reported as
  // such instead of as an abort; locateFile still points Emscripten at the same folder.
  const binary = fetch(wasmUrl).then(async (r) => {
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    return new Uint8Array(await r.arrayBuffer());
  }).catch((e) => { throw failed(wasmUrl, message(e)); });
  binary.catch(() => {}); // awaited below; a script failure must not leave it unhandled
  const load = typeof document === 'undefined' ? evaluateScript : injectScript;
  const factory = await load(scriptUrl).catch((e) => { throw failed(scriptUrl, message(e)); });
  const wasmBinary = await binary;
  try {
    const draco = await factory({ wasmBinary, locateFile: (name) => new URL(name, folder).href });
    if (typeof draco?.Decoder !== 'function') throw new Error('the module has no Decoder');
    return draco;
  } catch (e) {
    throw failed(wasmUrl, message(e));
  }
}

/** Runs the decoder's classic script (a UMD file that defines the global DracoDecoderModule)
 *  and resolves to that factory; a global of the same name the page had is put back. */
function injectScript(url) {
  return new Promise((resolve, reject) => {
    const before = globalThis.DracoDecoderModule;
    const script = document.createElement('script');
    script.src = url;
    script.async = true;
    script.onload = () => {
      const factory = globalThis.DracoDecoderModule;
      if (before !== undefined) globalThis.DracoDecoderModule = before;
      script.remove();
      if (typeof factory === 'function') resolve(factory);
      else reject(new Error('the script does not define DracoDecoderModule'));
    };
    script.onerror = () => { script.remove(); reject(new Error('the script could not be fetched')); };
    document.head.append(script);
  });
}

/** In a worker (no document to add a script to; a module worker has no importScripts): runs
 *  the decoder's classic script as a function body and resolves to the factory it defines. */
async function evaluateScript(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`HTTP ${r.status}`);
  const text = await r.text();
  // eslint-disable-next-line no-new-func
  const factory = new Function(`${text}\n;return typeof DracoDecoderModule === 'undefined' ? undefined : DracoDecoderModule;`)();
  if (typeof factory !== 'function') throw new Error('the script does not define DracoDecoderModule');
  return factory;
}

/** Decodes one Draco bufferView → { points, indices (Uint32Array, for a mesh), attribute(id,
 *  accessor, where) → the values as the accessor's componentType, destroy() }. The decoder and
 *  the geometry live until destroy() (or are destroyed here when decoding fails). */
export function decodeGeometry(draco, bytes, where) {
  const decoder = new draco.Decoder();
  let geometry = null;
  try {
    const type = decoder.GetEncodedGeometryType(new Int8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));
    const mesh = type === draco.TRIANGULAR_MESH;
    if (!mesh && type !== draco.POINT_CLOUD) throw new DracoError(`${where}: the Draco data could not be decoded (not a Draco mesh or point cloud)`);
    geometry = mesh ? new draco.Mesh() : new draco.PointCloud();
    const status = mesh ? decoder.DecodeArrayToMesh(bytes, bytes.byteLength, geometry) : decoder.DecodeArrayToPointCloud(bytes, bytes.byteLength, geometry);
    // The status is the binding's static value (WebIDL [Value]): read, not destroyed.
    const ok = status.ok() && geometry.ptr !== 0;
    const why = ok ? '' : status.error_msg();
    if (!ok) throw new DracoError(`${where}: the Draco data could not be decoded (${why || 'corrupt data'})`);
    const points = geometry.num_points();
    const attributes = new Map();
    const read = (id, acc, what) => {
      const attribute = decoder.GetAttributeByUniqueId(geometry, id);
      if (!attribute || attribute.ptr === 0) throw new DracoError(`${what}: the Draco data has no attribute ${id}`);
      const width = WIDTH[acc.type], component = COMPONENTS[acc.componentType];
      if (!width || !component) throw new DracoError(`${what}: accessor type ${acc.type} / componentType ${acc.componentType} is not one glTF allows`);
      if (attribute.num_components() !== width) throw new DracoError(`${what}: the Draco data has ${attribute.num_components()} components per vertex, the accessor ${width} (${acc.type})`);
      const [Type, dataType] = component;
      const n = points * width, size = n * Type.BYTES_PER_ELEMENT;
      const ptr = draco._malloc(size);
      try {
        if (!decoder.GetAttributeDataArrayForAllPoints(geometry, attribute, draco[dataType], size, ptr)) {
          throw new DracoError(`${what}: the Draco data could not be decoded (attribute ${id} as ${dataType.slice(3).toLowerCase()})`);
        }
        return new Type(draco.HEAPF32.buffer, ptr, n).slice(); // the heap may have grown: read it now
      } finally { draco._free(ptr); }
    };
    let indices = null;
    if (mesh) {
      const n = geometry.num_faces() * 3, ptr = draco._malloc(n * 4);
      try {
        decoder.GetTrianglesUInt32Array(geometry, n * 4, ptr);
        indices = new Uint32Array(draco.HEAPF32.buffer, ptr, n).slice();
      } finally { draco._free(ptr); }
    }
    return {
      points, indices,
      attribute: (id, acc, what) => {
        const key = `${id}:${acc.componentType}:${acc.type}`;
        if (!attributes.has(key)) attributes.set(key, read(id, acc, what));
        return attributes.get(key);
      },
      destroy: () => { draco.destroy(geometry); draco.destroy(decoder); },
    };
  } catch (e) {
    if (geometry) draco.destroy(geometry);
    draco.destroy(decoder);
    throw e;
  }
}
