// glTF fixtures made in the test instead of checked in: a .glb container around any glTF
// object, a small closed mesh, and (from grid-glb.mjs) a grid as large as a test needs.
export { gridGlb } from './grid-glb.mjs';

/** `b` padded with `fill` bytes to a multiple of 4. */
export const pad4 = (b, fill = 0) => Buffer.concat([b, Buffer.alloc((4 - (b.length % 4)) % 4, fill)]);

/** A .glb of a glTF `json` object and its binary chunk `bin` (both padded to 4 bytes). */
export function glb(json, bin) {
  const js = pad4(Buffer.from(JSON.stringify(json)), 0x20), b = pad4(bin);
  const header = Buffer.alloc(12), jh = Buffer.alloc(8), bh = Buffer.alloc(8);
  header.write('glTF', 0); header.writeUInt32LE(2, 4); header.writeUInt32LE(12 + 8 + js.length + 8 + b.length, 8);
  jh.writeUInt32LE(js.length, 0); jh.write('JSON', 4); bh.writeUInt32LE(b.length, 0); bh.write('BIN\0', 4);
  return Buffer.concat([header, jh, js, bh, b]);
}

/** A small closed mesh as a .glb: an octahedron 0.4 m across (× `scale`), no external data. */
export function octahedronGlb(scale = 1) {
  const p = [1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1].map((v) => v * 0.2);
  const positions = Float32Array.from(p.map((v, i) => (i % 3 === 1 ? v + 0.25 : v) * scale));
  const idx = Uint16Array.from([0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0, 4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5]);
  const bin = Buffer.concat([Buffer.from(positions.buffer), Buffer.from(idx.buffer)]);
  const json = {
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'octahedron' }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1, material: 0 }] }],
    materials: [{ pbrMetallicRoughness: { baseColorFactor: [0.2, 0.5, 0.9, 1] } }],
    buffers: [{ byteLength: bin.length }],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 72 }, { buffer: 0, byteOffset: 72, byteLength: 48 }],
    accessors: [
      { bufferView: 0, componentType: 5126, count: 6, type: 'VEC3', min: [-0.2, 0.05, -0.2].map((v) => v * scale), max: [0.2, 0.45, 0.2].map((v) => v * scale) },
      { bufferView: 1, componentType: 5123, count: 24, type: 'SCALAR' },
    ],
  };
  return glb(json, bin);
}
