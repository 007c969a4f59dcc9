// KHR_draco_mesh_compression in the widget and the page (www/draco.js): files made here by
// Google's Draco encoder (the draco3d package) load with the decoder fetched only for them, keep
// the source's triangles and size within the encoder's quantization, and fail with messages
// that say what went wrong while the previous model stays.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import draco3d from 'draco3d';
import { useBrowser, widgetPage, openPage, glb, pad4 } from './browser.mjs';

// ---- Fixtures: a UV sphere, plain and Draco-compressed --------------------------------------

const RADIUS = 0.2, CENTRE = [0, 0.25, 0];
// Quantization bits the encoder is given: positions to 2⁻¹⁴ of their range (0.4 m: 24 µm).
const BITS = { POSITION: 14, NORMAL: 10, TEX_COORD: 12 };

/** A UV sphere with seams and poles split by UV: positions, normals, texcoords, 16-bit indices. */
function sphere(segments = 24, rings = 12) {
  const positions = [], normals = [], uvs = [], indices = [];
  for (let r = 0; r <= rings; r++) {
    const theta = (r / rings) * Math.PI;
    for (let s = 0; s <= segments; s++) {
      const phi = (s / segments) * 2 * Math.PI;
      const n = [Math.sin(theta) * Math.cos(phi), Math.cos(theta), Math.sin(theta) * Math.sin(phi)];
      normals.push(...n);
      positions.push(...n.map((v, k) => CENTRE[k] + RADIUS * v));
      uvs.push(s / segments, r / rings);
    }
  }
  const at = (r, s) => r * (segments + 1) + s;
  for (let r = 0; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      if (r > 0) indices.push(at(r, s), at(r, s + 1), at(r + 1, s));
      if (r < rings - 1) indices.push(at(r, s + 1), at(r + 1, s + 1), at(r + 1, s));
    }
  }
  return { positions: Float32Array.from(positions), normals: Float32Array.from(normals), uvs: Float32Array.from(uvs), indices: Uint16Array.from(indices) };
}

const minMax = (values, width) => {
  const min = new Array(width).fill(Infinity), max = new Array(width).fill(-Infinity);
  values.forEach((v, i) => { min[i % width] = Math.min(min[i % width], v); max[i % width] = Math.max(max[i % width], v); });
  return { min, max };
};

const scene = (primitive, extra = {}) => ({
  asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'sphere' }],
  meshes: [{ primitives: [{ material: 0, ...primitive }] }],
  materials: [{ pbrMetallicRoughness: { baseColorFactor: [0.8, 0.4, 0.2, 1] } }],
  ...extra,
});

/** The sphere uncompressed, as a .glb: the reference the Draco files are compared with. */
function plainGlb(mesh) {
  const arrays = [mesh.positions, mesh.normals, mesh.uvs, mesh.indices];
  const parts = arrays.map((a) => pad4(Buffer.from(a.buffer)));
  let offset = 0;
  const bufferViews = arrays.map((a, i) => { const v = { buffer: 0, byteOffset: offset, byteLength: a.byteLength }; offset += parts[i].length; return v; });
  const points = mesh.positions.length / 3;
  return glb(scene({ attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_0: 2 }, indices: 3 }, {
    buffers: [{ byteLength: offset }], bufferViews,
    accessors: [
      { bufferView: 0, componentType: 5126, count: points, type: 'VEC3', ...minMax(mesh.positions, 3) },
      { bufferView: 1, componentType: 5126, count: points, type: 'VEC3' },
      { bufferView: 2, componentType: 5126, count: points, type: 'VEC2' },
      { bufferView: 3, componentType: 5123, count: mesh.indices.length, type: 'SCALAR' },
    ],
  }), Buffer.concat(parts));
}

/** Encodes `mesh` with Google's encoder (edgebreaker, BITS), then decodes it with Google's
 *  decoder to learn what a glTF's accessors must say of the decoded data (the encoder may
 *  reorder and merge points). → { bytes, ids: {POSITION, NORMAL, TEXCOORD_0}, points, faces,
 *  bounds } */
async function dracoEncode(mesh) {
  const E = await draco3d.createEncoderModule({});
  const D = await draco3d.createDecoderModule({});
  const m = new E.Mesh(), builder = new E.MeshBuilder(), encoder = new E.Encoder(), out = new E.DracoInt8Array();
  const points = mesh.positions.length / 3;
  builder.AddFacesToMesh(m, mesh.indices.length / 3, Uint32Array.from(mesh.indices));
  const ids = {
    POSITION: builder.AddFloatAttributeToMesh(m, E.POSITION, points, 3, mesh.positions),
    NORMAL: builder.AddFloatAttributeToMesh(m, E.NORMAL, points, 3, mesh.normals),
    TEXCOORD_0: builder.AddFloatAttributeToMesh(m, E.TEX_COORD, points, 2, mesh.uvs),
  };
  for (const [k, bits] of Object.entries(BITS)) encoder.SetAttributeQuantization(E[k], bits);
  encoder.SetEncodingMethod(E.MESH_EDGEBREAKER_ENCODING);
  const length = encoder.EncodeMeshToDracoBuffer(m, out);
  assert.ok(length > 0, 'the Draco encoder failed');
  const bytes = Buffer.alloc(length);
  for (let i = 0; i < length; i++) bytes[i] = out.GetValue(i);
  for (const o of [m, builder, encoder, out]) E.destroy(o);

  const decoder = new D.Decoder(), decoded = new D.Mesh();
  const status = decoder.DecodeArrayToMesh(bytes, bytes.length, decoded);
  assert.ok(status.ok(), status.error_msg());
  const n = decoded.num_points(), attr = decoder.GetAttributeByUniqueId(decoded, ids.POSITION);
  const ptr = D._malloc(n * 12);
  decoder.GetAttributeDataArrayForAllPoints(decoded, attr, D.DT_FLOAT32, n * 12, ptr);
  const bounds = minMax(new Float32Array(D.HEAPF32.buffer, ptr, n * 3).slice(), 3);
  D._free(ptr);
  const result = { bytes, ids, points: n, faces: decoded.num_faces(), bounds };
  for (const o of [status, decoded, decoder]) D.destroy(o);
  return result;
}

/** The glTF of a Draco-compressed sphere: accessors without bufferViews describing the decoded
 *  data, bufferView 0 holding the Draco bytes in buffer 0. `required`: extensionsRequired. */
function dracoJson(enc, { buffer = {}, required = ['KHR_draco_mesh_compression'] } = {}) {
  return scene({
    attributes: { POSITION: 0, NORMAL: 1, TEXCOORD_0: 2 }, indices: 3,
    extensions: { KHR_draco_mesh_compression: { bufferView: 0, attributes: enc.ids } },
  }, {
    extensionsUsed: [...new Set(['KHR_draco_mesh_compression', ...required])], extensionsRequired: required,
    buffers: [{ byteLength: enc.bytes.length, ...buffer }],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: enc.bytes.length }],
    accessors: [
      { componentType: 5126, count: enc.points, type: 'VEC3', ...enc.bounds },
      { componentType: 5126, count: enc.points, type: 'VEC3' },
      { componentType: 5126, count: enc.points, type: 'VEC2' },
      { componentType: 5123, count: enc.faces * 3, type: 'SCALAR' },
    ],
  });
}

const diagonal = ({ min, max }) => Math.hypot(...max.map((v, k) => v - min[k]));

let mesh, enc, files;
before(async () => {
  mesh = sphere();
  enc = await dracoEncode(mesh);
  const instanced = dracoJson(enc, { required: ['KHR_draco_mesh_compression', 'EXT_mesh_gpu_instancing'] });
  instanced.nodes[0].extensions = { EXT_mesh_gpu_instancing: { attributes: {} } };
  // Corrupt: the Draco data cut short (the header intact, so the decoder gets to the geometry).
  const cut = dracoJson(enc);
  cut.bufferViews[0].byteLength = Math.floor(enc.bytes.length / 3);
  files = {
    plain: plainGlb(mesh),
    draco: glb(dracoJson(enc), enc.bytes),
    corrupt: glb(cut, enc.bytes),
    instanced: glb(instanced, enc.bytes),
  };
});
const browser = useBrowser('www', { built: ['www/pkg/blastfield_bg.wasm', 'www/draco/draco_decoder.wasm'] });

/** The decoder's files (and draco.js, draco-decoder.js) among the requests a page made. */
const dracoRequests = (urls) => urls.map((u) => new URL(u).pathname).filter((p) => /\/draco(\.js|-decoder\.js|\/)/.test(p));
/** What a Draco file fetches, once: the two modules and the decoder's two files. */
const DRACO_FETCHES = ['/draco-decoder.js', '/draco.js', '/draco/draco_decoder.js', '/draco/draco_decoder.wasm'];

/** What the page's own thread fetched (its resource timing; a worker keeps its own). */
const pageResources = (p) => p.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name));

/** The widget page, with every request it makes recorded in `requests`. */
async function bare() {
  const page = await widgetPage(browser.ctx, browser.url);
  const requests = [];
  page.p.on('request', (r) => requests.push(r.url()));
  return { ...page, requests };
}

test('a Draco .glb loads in the widget: the source\'s triangles and size, the decoder fetched only for it and only once', async () => {
  assert.ok(enc.faces === mesh.indices.length / 3 && enc.faces > 400, `${enc.faces} faces`);
  const { p, problems, requests } = await bare();
  const bytes = (k) => [...files[k]];
  const loadAndSee = (k) => p.evaluate(async (b) => {
    const w = document.querySelector('blast-view');
    const info = await w.load(new Uint8Array(b));
    return { triangles: info.triangles, diagonal: w.stats.diagonal, warnings: info.warnings };
  }, bytes(k));
  await p.evaluate(() => makeWidget({}));
  const teapot = dracoRequests(requests);
  const plain = await loadAndSee('plain');
  const afterPlain = dracoRequests(requests);
  const draco = await loadAndSee('draco');
  const afterDraco = dracoRequests(requests);
  await loadAndSee('draco');
  const again = dracoRequests(requests);
  assert.deepEqual(teapot, [], 'the teapot fetched the Draco decoder');
  assert.deepEqual(afterPlain, [], 'a plain .glb fetched the Draco decoder');
  assert.deepEqual(afterDraco.sort(), DRACO_FETCHES);
  assert.deepEqual(again.sort(), afterDraco, 'the decoder was fetched again for a second file');
  // Decoded in the loading worker: the page's own thread fetched none of it.
  assert.deepEqual(dracoRequests(await pageResources(p)), [], 'the page\'s thread fetched the decoder');
  assert.equal(plain.triangles, mesh.indices.length / 3);
  assert.equal(draco.triangles, plain.triangles);
  // 14-bit positions over a 0.4 m range: each coordinate within 2⁻¹⁴ × 0.4 m of the source, so
  // the box's diagonal within √3 of that (plus float rounding).
  const tolerance = Math.sqrt(3) * 2 * RADIUS * 2 ** -BITS.POSITION + 1e-6;
  assert.ok(Math.abs(draco.diagonal - plain.diagonal) <= tolerance, `diagonal ${draco.diagonal} vs ${plain.diagonal} (± ${tolerance})`);
  assert.ok(Math.abs(plain.diagonal - diagonal(minMax(mesh.positions, 3))) < 1e-6, `plain diagonal ${plain.diagonal}`);
  assert.deepEqual(draco.warnings, []);
  assert.deepEqual(problems, []);
  await p.close();
});

test('a Draco .gltf by URL: its percent-escaped .bin in a subfolder is found as the loader finds it', async () => {
  const json = dracoJson(enc, { buffer: { uri: 'parts/Draco%20%E2%9D%A4%20data%23.bin' } });
  const asked = [];
  await browser.ctx.route(`${browser.url}models/**`, (r) => {
    const path = decodeURIComponent(new URL(r.request().url()).pathname);
    asked.push(path);
    if (path === '/models/sphere.gltf') return r.fulfill({ contentType: 'model/gltf+json', body: JSON.stringify(json) });
    if (path === '/models/parts/Draco ❤ data#.bin') return r.fulfill({ contentType: 'application/octet-stream', body: enc.bytes });
    return r.fulfill({ status: 404, body: 'not found' });
  });
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ src: 'models/sphere.gltf' });
    return { name: w.modelInfo.name, triangles: w.modelInfo.triangles, src: w.src };
  });
  assert.deepEqual(r, { name: 'sphere.gltf', triangles: enc.faces, src: 'models/sphere.gltf' });
  assert.deepEqual(asked, ['/models/sphere.gltf', '/models/parts/Draco ❤ data#.bin']);
  assert.deepEqual(problems, []);
  await browser.ctx.unroute(`${browser.url}models/**`);
  await p.close();
});

test('failures say what went wrong and keep the previous model: corrupt Draco data, a missing .bin, the decoder unreachable, Draco with GPU instancing', async () => {
  const { p, problems } = await bare();
  const json = dracoJson(enc, { buffer: { uri: 'sphere.bin' } });
  const r = await p.evaluate(async ({ corrupt, instanced, draco, gltf }) => {
    const w = await makeWidget({});
    const El = customElements.get('blast-view');
    await w.load(new Uint8Array(draco));
    const before = w.modelInfo;
    const attempt = async (source) => {
      let event = null, thrown = null;
      const f = (e) => { event = e.detail.message; };
      w.addEventListener('error', f);
      try { await w.load(source); } catch (e) { thrown = e.message; }
      w.removeEventListener('error', f);
      const box = w.shadowRoot.querySelector('[part=error]');
      return { event, thrown, box: box.hidden ? null : box.textContent, kept: w.modelInfo.triangles === before.triangles && w.modelInfo.name === before.name };
    };
    const out = {};
    out.corrupt = await attempt(new Uint8Array(corrupt));
    out.missing = await attempt([new File([gltf], 'sphere.gltf')]);
    El.dracoDecoderUrl = new URL('no-such-folder/', location.href).href;
    out.unreachable = await attempt(new Uint8Array(draco));
    El.dracoDecoderUrl = null;
    out.instanced = await attempt(new Uint8Array(instanced));
    out.stillRuns = w.view.stats().fragments > 0;
    out.again = (await w.load(new Uint8Array(draco))).triangles;
    return out;
  }, { corrupt: [...files.corrupt], instanced: [...files.instanced], draco: [...files.draco], gltf: JSON.stringify(json) });
  for (const [what, x] of Object.entries(r).filter(([, x]) => typeof x === 'object')) {
    assert.ok(x.event && x.event === x.thrown && x.box === x.event, `${what}: the error event, the rejection and the error box differ: ${JSON.stringify(x)}`);
    assert.ok(x.kept, `${what}: the previous model was not kept`);
  }
  assert.match(r.corrupt.event, /^model\.glb: primitive 0 of mesh 0: the Draco data could not be decoded \(.+\)$/);
  assert.match(r.missing.event, /^sphere\.gltf: primitive 0 of mesh 0: the Draco data is in the file 'sphere\.bin', which was not supplied/);
  assert.match(r.unreachable.event, /^the Draco decoder could not be loaded from http:\/\/127\.0\.0\.1:\d+\/no-such-folder\/draco_decoder\.(js|wasm): /);
  assert.match(r.instanced.event, /EXT_mesh_gpu_instancing/);
  assert.match(r.instanced.event, /GPU instancing/);
  assert.doesNotMatch(r.instanced.event, /Draco/, 'the Draco part was decoded: only instancing is refused');
  assert.equal(r.stillRuns, true);
  assert.equal(r.again, enc.faces, 'the default decoder loads after the override failed');
  // The decoder's missing files are the only console errors allowed.
  assert.deepEqual(problems.filter((x) => !/404/.test(x)), []);
  await p.close();
});

test('where no worker can run, the page decodes Draco itself', async () => {
  await browser.ctx.route('**/cut-worker.js', (route) => route.fulfill({ status: 404, body: 'not here' }));
  try {
    const { p, problems } = await bare();
    const triangles = await p.evaluate(async (b) => {
      const w = await makeWidget({});
      return (await w.load(new Uint8Array(b))).triangles;
    }, [...files.draco]);
    assert.equal(triangles, enc.faces);
    assert.deepEqual(dracoRequests(await pageResources(p)).sort(), DRACO_FETCHES);
    assert.deepEqual(problems.filter((x) => !/404/.test(x)), []);
    await p.close();
  } finally {
    await browser.ctx.unroute('**/cut-worker.js');
  }
});

test('the page on WebGPU: a Draco .gltf with its .bin from the file input loads; the decoder was not fetched before', async () => {
  const { p, problems } = await openPage(browser.ctx, browser.url + 'index.html?backend=webgpu&pieces=20');
  const requests = [];
  p.on('request', (r) => requests.push(r.url()));
  await p.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
  const before = dracoRequests(requests);
  const json = dracoJson(enc, { buffer: { uri: 'sphere.bin' } });
  await p.setInputFiles('#file', [
    { name: 'sphere.gltf', mimeType: 'model/gltf+json', buffer: Buffer.from(JSON.stringify(json)) },
    { name: 'sphere.bin', mimeType: 'application/octet-stream', buffer: enc.bytes },
  ]);
  await p.waitForFunction(() => window.blastfield.model?.name === 'sphere.gltf', null, { timeout: 60_000 });
  const r = await p.evaluate(() => ({ triangles: window.blastfield.model.triangles, backend: window.blastfield.view.stats().backend, errors: window.blastfield.errors }));
  assert.deepEqual(before, []);
  assert.deepEqual(dracoRequests(requests).sort(), DRACO_FETCHES);
  assert.deepEqual(r, { triangles: enc.faces, backend: 'webgpu', errors: [] });
  assert.deepEqual(problems, []);
  await p.close();
});
