// A model as large as a test needs, made where it is used: in Node, or in a page (this module
// imports nothing and uses only what both have, so in-page.mjs can serve it to a page).

/** An n × n vertex grid (2 (n − 1)² triangles, 1 m across, gently waved) as a .glb: n = 708
 *  gives a million triangles. */
export function gridGlb(n) {
  const pos = new Float32Array(n * n * 3);
  for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
    const k = 3 * (j * n + i);
    pos[k] = i / (n - 1); pos[k + 1] = 0.05 * Math.sin(i * 0.05) * Math.cos(j * 0.05); pos[k + 2] = j / (n - 1);
  }
  const idx = new Uint32Array(6 * (n - 1) * (n - 1));
  let t = 0;
  for (let j = 0; j < n - 1; j++) for (let i = 0; i < n - 1; i++) {
    const a = j * n + i, b = a + 1, c = a + n, d = c + 1;
    idx.set([a, c, b, b, c, d], t); t += 6;
  }
  const bin = new Uint8Array(pos.byteLength + idx.byteLength);
  bin.set(new Uint8Array(pos.buffer), 0);
  bin.set(new Uint8Array(idx.buffer), pos.byteLength);
  const json = JSON.stringify({
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1 }] }],
    buffers: [{ byteLength: bin.byteLength }],
    bufferViews: [{ buffer: 0, byteLength: pos.byteLength }, { buffer: 0, byteOffset: pos.byteLength, byteLength: idx.byteLength }],
    accessors: [
      { bufferView: 0, componentType: 5126, count: n * n, type: 'VEC3', min: [0, -0.05, 0], max: [1, 0.05, 1] },
      { bufferView: 1, componentType: 5125, count: idx.length, type: 'SCALAR' },
    ],
  });
  const jsonBytes = new TextEncoder().encode(json + ' '.repeat((4 - (json.length % 4)) % 4));
  const total = 12 + 8 + jsonBytes.length + 8 + bin.length;
  const glb = new Uint8Array(total);
  const dv = new DataView(glb.buffer);
  dv.setUint32(0, 0x46546c67, true); dv.setUint32(4, 2, true); dv.setUint32(8, total, true);
  dv.setUint32(12, jsonBytes.length, true); dv.setUint32(16, 0x4e4f534a, true); glb.set(jsonBytes, 20);
  const b0 = 20 + jsonBytes.length;
  dv.setUint32(b0, bin.length, true); dv.setUint32(b0 + 4, 0x004e4942, true); glb.set(bin, b0 + 8);
  return glb;
}
