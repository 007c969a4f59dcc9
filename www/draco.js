// KHR_draco_mesh_compression for <blast-view>: the wasm loader refuses files that require it, so
// their meshes are decoded here first, with Google's Draco decoder (the draco3d npm package),
// and the loader gets an ordinary glTF. The loading worker's jobs (cut-job.js, on the page's
// thread where no worker runs) import this module only for a file that declares it, and
// the decoder (about 330 kB) is fetched only then, once per worker or page, by draco-decoder.js
// from ./draco/ next to it (BlastViewElement.dracoDecoderUrl overrides it).
//
// What decodeDraco() does to the file: every primitive with the extension has its Draco
// bufferView decoded; the decoded attributes and indices go into ONE new buffer (each view
// 4-byte aligned), supplied with the file's other resources under DECODED_BUFFER_NAME; the
// primitive's accessors point at the new views (count, componentType where the indices need a
// wider one, and min/max computed from the decoded values; `normalized` kept), and the extension
// is removed from the primitive and from extensionsUsed / extensionsRequired. Attributes that
// the Draco data does not hold stay as they are, as do the Draco bufferViews (now unused). A
// .glb keeps its BIN chunk; only its JSON chunk is rewritten.
import { COMPONENTS, DEFAULT_DECODER_BASE, DracoError, WIDTH, decodeGeometry, forgetDecoder, loadDecoder } from './draco-decoder.js';
import { message } from './util.js';

export { DEFAULT_DECODER_BASE, DECODER_FILES, loadDecoder } from './draco-decoder.js';
/** The name the decoded data is supplied under (a buffer `uri`). */
export const DECODED_BUFFER_NAME = 'blastfield-draco-decoded.bin';
const EXTENSION = 'KHR_draco_mesh_compression';

const GLB_MAGIC = 0x46546c67; // "glTF"
const CHUNK_JSON = 0x4e4f534a; // "JSON"

/**
 * `file` ({name, bytes, names, extra}, as the widget reads a model) with its Draco-compressed
 * primitives decoded: → {name, bytes, names, extra} with the new JSON and the decoded buffer
 * added to the resources. The buffers are found by the wasm module's own rules
 * (the core build's `gltf_buffers`: the GLB chunk, data: URIs, the supplied files by URI), so a file loads
 * or fails here as it would in the loader. A file without Draco primitives is returned as is.
 */
export async function decodeDraco(file, wasm, decoderBase = DEFAULT_DECODER_BASE) {
  const { json, glb } = readDocument(file.bytes);
  const primitives = dracoPrimitives(json);
  if (!primitives.length) return file;
  const buffers = wasm.gltf_buffers(file.bytes, file.names, file.extra);
  const module = loadDecoder(decoderBase);
  const draco = await module;
  const bufferName = uniqueName(DECODED_BUFFER_NAME, file.names, json);
  let decoded;
  try {
    decoded = decodeAll(draco, json, primitives, buffers, bufferName);
  } catch (e) {
    // A trap inside the decoder may leave its instance broken: the next file gets a new one.
    if (e.trapped) forgetDecoder(module);
    // A plain Error (the widget takes a WebAssembly.RuntimeError for its own panic), named by
    // the file as the loader's errors are.
    throw new Error(`${file.name}: ${message(e)}`);
  }
  return {
    name: file.name,
    bytes: glb ? writeGlb(file.bytes, glb, json) : new TextEncoder().encode(JSON.stringify(json)),
    names: [...file.names, bufferName],
    extra: [...file.extra, decoded],
  };
}

/** The JSON of a .glb (and where its JSON chunk ends) or of a .gltf. */
function readDocument(bytes) {
  const data = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.byteLength >= 20 && data.getUint32(0, true) === GLB_MAGIC) {
    const length = data.getUint32(12, true);
    if (data.getUint32(16, true) !== CHUNK_JSON || 20 + length > bytes.byteLength) throw new Error('the .glb has no JSON chunk where its header says');
    return { json: JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + length))), glb: { jsonEnd: 20 + length } };
  }
  return { json: JSON.parse(new TextDecoder().decode(bytes)), glb: null };
}

/** The same .glb with `json` as its JSON chunk; the chunks after it (BIN) are copied as they are. */
function writeGlb(bytes, { jsonEnd }, json) {
  let text = new TextEncoder().encode(JSON.stringify(json));
  const padded = new Uint8Array((text.length + 3) & ~3).fill(0x20);
  padded.set(text);
  text = padded;
  const rest = bytes.subarray(jsonEnd);
  const out = new Uint8Array(20 + text.length + rest.length);
  const view = new DataView(out.buffer);
  out.set(bytes.subarray(0, 12));
  view.setUint32(8, out.length, true);
  view.setUint32(12, text.length, true);
  view.setUint32(16, CHUNK_JSON, true);
  out.set(text, 20);
  out.set(rest, 20 + text.length);
  return out;
}

/** [mesh index, primitive index, primitive] of every primitive with the extension. */
function dracoPrimitives(json) {
  const out = [];
  (json.meshes ?? []).forEach((mesh, m) => (mesh?.primitives ?? []).forEach((p, i) => {
    if (p?.extensions?.[EXTENSION]) out.push([m, i, p]);
  }));
  return out;
}

/** `wanted`, or wanted with a number, so that it is neither a supplied file nor a buffer URI. */
function uniqueName(wanted, names, json) {
  const taken = new Set([...names, ...(json.buffers ?? []).map((b) => b?.uri)]);
  let name = wanted;
  for (let k = 2; taken.has(name); k++) name = wanted.replace(/\.bin$/, `-${k}.bin`);
  return name;
}

/** Decodes every primitive, rewrites `json` in place and returns the new buffer's bytes. */
function decodeAll(draco, json, primitives, buffers, bufferName) {
  const out = new Layout();
  const geometries = new Map(); // Draco bufferView → its decoded geometry (decoded once)
  const owners = new Map(); // accessor → what it now holds ("bufferView:attribute")
  const copies = new Map(); // "accessor|what" → the copy made for a second use of an accessor
  json.bufferViews ??= [];
  json.accessors ??= [];
  const buffer = (json.buffers ??= []).length;
  /** The accessor that is to hold `key`: `index` itself, unless it already holds something
   *  else (an accessor shared by two Draco primitives) or is absent; then a copy or a new one.
   *  `describe` fills it in the first time. */
  const retarget = (index, key, describe) => {
    if (index === undefined || (owners.has(index) && owners.get(index) !== key)) {
      const copy = `${index}|${key}`;
      if (!copies.has(copy)) copies.set(copy, json.accessors.push(index === undefined ? {} : { ...json.accessors[index] }) - 1);
      index = copies.get(copy);
    }
    if (owners.get(index) !== key) { describe(json.accessors[index]); owners.set(index, key); }
    return index;
  };
  let where = '';
  try {
    for (const [m, i, primitive] of primitives) {
      where = `primitive ${i} of mesh ${m}`;
      const ext = primitive.extensions[EXTENSION];
      if (!geometries.has(ext.bufferView)) geometries.set(ext.bufferView, decodeGeometry(draco, dracoBytes(json, buffers, ext.bufferView, where), where));
      const geometry = geometries.get(ext.bufferView);
      for (const [name, id] of Object.entries(ext.attributes ?? {})) {
        if (primitive.attributes?.[name] === undefined) continue; // not a vertex attribute of this primitive
        primitive.attributes[name] = retarget(primitive.attributes[name], `${ext.bufferView}:${id}`, (acc) => {
          const values = geometry.attribute(id, acc, `${where}, attribute ${name}`);
          placeAccessor(acc, out.add(values, WIDTH[acc.type], 'vertex'), values, WIDTH[acc.type], name === 'POSITION');
        });
      }
      if (geometry.indices) {
        primitive.indices = retarget(primitive.indices, `${ext.bufferView}:indices`, (acc) => {
          const values = narrowIndices(geometry.indices, acc.componentType, geometry.points);
          acc.type = 'SCALAR';
          placeAccessor(acc, out.add(values, 1, 'index'), values, 1, false);
        });
      }
      delete primitive.extensions[EXTENSION];
      if (!Object.keys(primitive.extensions).length) delete primitive.extensions;
    }
  } catch (e) {
    if (e instanceof DracoError) throw e;
    const failed = new DracoError(`${where}: the Draco data could not be decoded (${message(e)})`);
    failed.trapped = true;
    throw failed;
  } finally {
    for (const g of geometries.values()) { try { g.destroy(); } catch { /* a trapped instance is dropped anyway */ } }
  }
  for (const key of ['extensionsUsed', 'extensionsRequired']) {
    if (!Array.isArray(json[key])) continue;
    json[key] = json[key].filter((n) => n !== EXTENSION);
    if (!json[key].length) delete json[key];
  }
  const bytes = out.bytes();
  const firstView = json.bufferViews.length;
  json.buffers.push({ uri: bufferName, byteLength: bytes.byteLength });
  json.bufferViews.push(...out.views.map((v) => ({ buffer, ...v })));
  for (const acc of json.accessors) {
    if (acc._view === undefined) continue;
    acc.bufferView = firstView + acc._view;
    delete acc._view;
  }
  return bytes;
}

/** The decoded data, laid out in one buffer: each view starts on a 4-byte boundary, and vertex
 *  data whose element is not a multiple of 4 bytes (a VEC3 of bytes or shorts) gets a byteStride
 *  that is, as glTF asks of vertex attributes. */
class Layout {
  constructor() { this.views = []; this.parts = []; this.length = 0; }

  /** Adds `values` (`width` components per element) → the view's index among this.views. */
  add(values, width, use) {
    const size = values.BYTES_PER_ELEMENT * width;
    const stride = use === 'vertex' ? (size + 3) & ~3 : size;
    const count = values.length / width;
    let bytes = new Uint8Array(values.buffer, values.byteOffset, values.byteLength);
    if (stride !== size) {
      const strided = new Uint8Array(count * stride);
      for (let k = 0; k < count; k++) strided.set(bytes.subarray(k * size, (k + 1) * size), k * stride);
      bytes = strided;
    }
    const view = { byteOffset: this.length, byteLength: bytes.byteLength, target: use === 'vertex' ? 34962 : 34963 };
    if (stride !== size) view.byteStride = stride;
    this.parts.push([this.length, bytes]);
    this.length = (this.length + bytes.byteLength + 3) & ~3;
    return this.views.push(view) - 1;
  }

  bytes() {
    const out = new Uint8Array(this.length);
    for (const [offset, bytes] of this.parts) out.set(bytes, offset);
    return out;
  }
}

/** Draco's 32-bit indices in the accessor's componentType when they fit (the file's own
 *  choice), else as 32-bit. */
function narrowIndices(indices, componentType, points) {
  if (componentType === 5121 && points <= 0x100) return Uint8Array.from(indices);
  if (componentType === 5123 && points <= 0x10000) return Uint16Array.from(indices);
  return indices;
}

/** Points `acc` at the new view (index within the new buffer's views, fixed up at the end),
 *  with the decoded count, and min/max of the decoded values where it had them or (POSITION,
 *  `bounds`) glTF requires them: the bounds describe the data as decoded. */
function placeAccessor(acc, view, values, width, bounds) {
  acc._view = view;
  delete acc.byteOffset;
  acc.count = values.length / width;
  acc.componentType = componentTypeOf(values);
  if (acc.sparse) return; // its bounds include the sparse values: kept as they were
  if (!bounds && acc.min === undefined && acc.max === undefined) return;
  const min = new Array(width).fill(Infinity), max = new Array(width).fill(-Infinity);
  for (let k = 0; k < values.length; k++) {
    const c = k % width;
    if (values[k] < min[c]) min[c] = values[k];
    if (values[k] > max[c]) max[c] = values[k];
  }
  acc.min = min.map((v) => (Number.isFinite(v) ? v : 0));
  acc.max = max.map((v) => (Number.isFinite(v) ? v : 0));
}

function componentTypeOf(values) {
  return Number(Object.keys(COMPONENTS).find((t) => values instanceof COMPONENTS[t][0]));
}

/** The Draco bytes of bufferView `index`, from the buffers as the loader finds them. */
function dracoBytes(json, buffers, index, where) {
  const view = json.bufferViews?.[index];
  if (!view) throw new DracoError(`${where}: the Draco data's bufferView ${index} does not exist`);
  const data = buffers[view.buffer];
  if (!data) {
    const uri = json.buffers?.[view.buffer]?.uri;
    if (uri && !uri.startsWith('data:')) {
      throw new DracoError(`${where}: the Draco data is in the file '${decodeURIComponentSafe(uri)}', which was not supplied or is shorter than its buffer: load it together with the .gltf file`);
    }
    throw new DracoError(`${where}: the Draco data's buffer ${view.buffer} is missing or shorter than its byteLength`);
  }
  const start = view.byteOffset ?? 0, end = start + view.byteLength;
  if (!(end <= data.byteLength)) throw new DracoError(`${where}: the Draco data's bufferView ${index} runs past the end of buffer ${view.buffer}`);
  return data.subarray(start, end);
}

const decodeURIComponentSafe = (s) => { try { return decodeURIComponent(s); } catch { return s; } };
