// What load() reads a model from: a URL (a .gltf with the files it refers to), bytes, a Blob
// or File, or several Files; and whether the file needs the Draco decoder.
//
// Draco (KHR_draco_mesh_compression): a file that declares it is decoded first, in the loading
// worker (on the page's thread where no worker runs), by draco.js with Google's decoder from
// the draco3d package (draco/draco_decoder.js and .wasm), and the loader gets plain accessors.
// Both are fetched only for such a file, once per worker (or page);
// BlastViewElement.dracoDecoderUrl points at another folder holding the two decoder files. A
// file that cannot be decoded fails its load as any other (error event), and the model stays.
import { cutter } from '../cutter.js';

/** BlastViewElement.dracoDecoderUrl: the folder of the Draco decoder's files (null: draco/
 *  beside draco.js). */
export const dracoOptions = { decoderUrl: null };

/** Reads a load() source: null for the teapot, else {name, bytes, names, extra}. */
export async function readSource(source) {
  if (source === null || source === undefined || source === '') return null;
  if (typeof source === 'string') return fetchModel(source);
  if (typeof File !== 'undefined' && source instanceof File) return readFiles([source]);
  if (typeof source[Symbol.iterator] === 'function' && !ArrayBuffer.isView(source)) return readFiles([...source]);
  if (typeof Blob !== 'undefined' && source instanceof Blob) return { name: 'model.glb', bytes: new Uint8Array(await source.arrayBuffer()), names: [], extra: [] };
  const bytes = source instanceof Uint8Array ? source : new Uint8Array(source.buffer ?? source);
  return { name: 'model.glb', bytes, names: [], extra: [] };
}

/** The Draco job of `file` for the loading worker: {decoder} (the decoder's folder as an
 *  absolute URL, as the worker resolves against its own location; null: the default one), or
 *  null when the file does not declare the extension. */
export function dracoJob(file) {
  if (!file || !declaresDraco(file.bytes)) return null;
  const url = dracoOptions.decoderUrl;
  return { decoder: url == null ? null : new URL(String(url), document.baseURI).href };
}

/** Whether the file's extensionsUsed or extensionsRequired names KHR_draco_mesh_compression.
 *  Cheap: only the JSON (a .glb's JSON chunk) is read, and parsed only if it holds the name. A
 *  file that cannot be read so is left to the loader, which says what is wrong with it. */
function declaresDraco(bytes) {
  try {
    const data = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const glb = bytes.byteLength >= 20 && data.getUint32(0, true) === 0x46546c67; // "glTF"
    const text = new TextDecoder().decode(glb ? bytes.subarray(20, 20 + data.getUint32(12, true)) : bytes);
    if (!text.includes('KHR_draco_mesh_compression')) return false;
    const json = JSON.parse(text);
    return ['extensionsUsed', 'extensionsRequired'].some((k) => Array.isArray(json[k]) && json[k].includes('KHR_draco_mesh_compression'));
  } catch {
    return false;
  }
}

/** A model from a URL; for a .gltf, the files it refers to too (the loader's own list of
 *  them: percent-decoded paths relative to the .gltf, fetched relative to its URL). */
async function fetchModel(source) {
  const url = new URL(source, document.baseURI);
  const res = await fetch(url);
  if (!res.ok) throw new Error(`${source}: HTTP ${res.status}`);
  const bytes = new Uint8Array(await res.arrayBuffer());
  const name = decodeURIComponent(url.pathname.split('/').pop() || 'model.glb');
  let names = [], extra = [];
  if (/\.gltf$/i.test(name)) {
    names = await cutter.externalUris(bytes);
    extra = await Promise.all(names.map(async (u) => {
      // Each decoded segment encoded again, so that "#", "?" or "%" in a file name stay in it.
      const r = await fetch(new URL(u.split('/').map(encodeURIComponent).join('/'), url));
      if (!r.ok) throw new Error(`${u}: HTTP ${r.status}`);
      return new Uint8Array(await r.arrayBuffer());
    }));
  }
  return { name, bytes, names, extra };
}

async function readFiles(files) {
  const main = files.find((f) => /\.(glb|gltf)$/i.test(f.name)) ?? (files.length === 1 ? files[0] : null);
  if (!main) throw new Error('choose a .glb or .gltf file (with its .bin and images for a .gltf)');
  const others = files.filter((f) => f !== main);
  return {
    name: main.name,
    bytes: new Uint8Array(await main.arrayBuffer()),
    names: others.map((f) => f.name),
    extra: await Promise.all(others.map(async (f) => new Uint8Array(await f.arrayBuffer()))),
  };
}
