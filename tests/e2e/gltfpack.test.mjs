// Files that gltfpack (meshoptimizer's glTF packer, the `gltfpack` npm package) writes in this
// run, with the flag sets web-optimised models are made with, load in the command line as their
// sources do: the same triangles, materials and (where a texture reads them) texture
// coordinates, bounds within the quantisation, no warnings, and a cut. Two sources: tests/data/gltfpack/sphere.glb (normals,
// texture coordinates, an embedded PNG) and a scene made here in centimetres (a root node scaled
// 0.01, rotated and non-uniformly scaled children, one mesh used twice, two materials), whose
// world bounds are computed here from its vertices and node transforms.
// The CLI is taken from BLASTFIELD_BIN, else $CARGO_TARGET_DIR/release/blastfield, else
// target/release/blastfield.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pack } from 'gltfpack';
import { glb, pad4 } from './browser.mjs';

const bin =
  process.env.BLASTFIELD_BIN ||
  join(process.env.CARGO_TARGET_DIR || 'target', 'release', 'blastfield');

// ---- The centimetre scene ------------------------------------------------------------------

/** A unit cube centred on the origin, each face a 4 × 4 grid: positions, normals, uvs, indices. */
function gridBox(n = 4) {
  const positions = [], normals = [], uvs = [], indices = [];
  for (let axis = 0; axis < 3; axis++) {
    for (const side of [-1, 1]) {
      const [u, v] = [(axis + 1) % 3, (axis + 2) % 3], base = positions.length / 3;
      for (let i = 0; i <= n; i++) {
        for (let j = 0; j <= n; j++) {
          const p = [0, 0, 0], nrm = [0, 0, 0];
          p[axis] = 0.5 * side; p[u] = i / n - 0.5; p[v] = j / n - 0.5; nrm[axis] = side;
          positions.push(...p); normals.push(...nrm); uvs.push(i / n, j / n);
        }
      }
      for (let i = 0; i < n; i++) {
        for (let j = 0; j < n; j++) {
          const a = base + i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
          indices.push(...(side > 0 ? [a, c, b, b, c, d] : [a, b, c, b, d, c]));
        }
      }
    }
  }
  return { positions, normals, uvs, indices };
}

/** An open tube of radius 0.5 and height 1 along y: 32 segments × 8 rings. */
function tube(segments = 32, rings = 8) {
  const positions = [], normals = [], uvs = [], indices = [];
  for (let r = 0; r <= rings; r++) {
    for (let s = 0; s <= segments; s++) {
      const phi = (2 * Math.PI * s) / segments, c = Math.cos(phi), sn = Math.sin(phi);
      positions.push(0.5 * c, r / rings - 0.5, 0.5 * sn); normals.push(c, 0, sn); uvs.push(s / segments, r / rings);
    }
  }
  for (let r = 0; r < rings; r++) {
    for (let s = 0; s < segments; s++) {
      const a = r * (segments + 1) + s, b = a + 1, c = a + segments + 1, d = c + 1;
      indices.push(a, c, b, b, c, d);
    }
  }
  return { positions, normals, uvs, indices };
}

const axisAngle = (axis, degrees) => {
  const l = Math.hypot(...axis), h = (degrees * Math.PI) / 360;
  return [...axis.map((a) => (a / l) * Math.sin(h)), Math.cos(h)];
};

/** The column-major 4 × 4 matrix of a glTF node's translation, rotation and scale. */
function trs({ translation = [0, 0, 0], rotation = [0, 0, 0, 1], scale = [1, 1, 1] }) {
  const [x, y, z, w] = rotation;
  const r = [
    [1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)],
    [2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w)],
    [2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)],
  ];
  return [...r[0].map((v) => v * scale[0]), 0, ...r[1].map((v) => v * scale[1]), 0, ...r[2].map((v) => v * scale[2]), 0, ...translation, 1];
}

const mul = (a, b) => Array.from({ length: 16 }, (_, k) => {
  const col = Math.floor(k / 4), row = k % 4;
  return [0, 1, 2, 3].reduce((s, i) => s + a[i * 4 + row] * b[col * 4 + i], 0);
});

const apply = (m, [x, y, z]) => [0, 1, 2].map((r) => m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r]);

/** The scene as a .glb, with its triangle count and world bounds in metres. */
function centimetreScene() {
  const meshes = [gridBox(), tube()];
  const nodes = [
    { name: 'root', translation: [10, 0, -3], scale: [0.01, 0.01, 0.01], children: [1, 2, 3] },
    { name: 'slab', mesh: 0, translation: [0, 50, 0], rotation: axisAngle([1, 1, 0], 40), scale: [100, 30, 60] },
    { name: 'pipe', mesh: 1, translation: [-80, 20, 40], rotation: axisAngle([0, 0, 1], 90), scale: [40, 120, 40] },
    { name: 'slab again', mesh: 0, translation: [120, 0, 0], rotation: axisAngle([0, 1, 0], 25), scale: [20, 20, 50] },
  ];
  const arrays = [], accessors = [], views = [];
  const add = (typed, extra) => {
    const bytes = pad4(Buffer.from(typed.buffer));
    const byteOffset = arrays.reduce((s, b) => s + b.length, 0);
    views.push({ buffer: 0, byteOffset, byteLength: typed.byteLength, ...(extra.type === 'SCALAR' ? { target: 34963 } : { target: 34962 }) });
    arrays.push(bytes);
    accessors.push({ bufferView: views.length - 1, ...extra });
    return accessors.length - 1;
  };
  const gltfMeshes = meshes.map((m, k) => {
    const min = [0, 1, 2].map((c) => Math.min(...m.positions.filter((_, i) => i % 3 === c)));
    const max = [0, 1, 2].map((c) => Math.max(...m.positions.filter((_, i) => i % 3 === c)));
    const count = m.positions.length / 3;
    const attributes = {
      POSITION: add(Float32Array.from(m.positions), { componentType: 5126, count, type: 'VEC3', min, max }),
      NORMAL: add(Float32Array.from(m.normals), { componentType: 5126, count, type: 'VEC3' }),
      TEXCOORD_0: add(Float32Array.from(m.uvs), { componentType: 5126, count: m.uvs.length / 2, type: 'VEC2' }),
    };
    const indices = add(Uint16Array.from(m.indices), { componentType: 5123, count: m.indices.length, type: 'SCALAR' });
    return { name: `mesh ${k}`, primitives: [{ attributes, indices, material: k }] };
  });
  const body = Buffer.concat(arrays);
  const json = {
    asset: { version: '2.0', generator: 'blastfield tests' }, scene: 0, scenes: [{ nodes: [0] }], nodes, meshes: gltfMeshes,
    materials: [
      { name: 'concrete', pbrMetallicRoughness: { baseColorFactor: [0.6, 0.58, 0.55, 1] } },
      { name: 'copper', pbrMetallicRoughness: { baseColorFactor: [0.8, 0.45, 0.2, 1], metallicFactor: 1 } },
    ],
    buffers: [{ byteLength: body.length }], bufferViews: views, accessors,
  };
  const world = (i) => (i === 0 ? trs(nodes[0]) : mul(world(0), trs(nodes[i])));
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  let triangles = 0;
  for (const i of [1, 2, 3]) {
    const m = meshes[nodes[i].mesh];
    triangles += m.indices.length / 3;
    for (let v = 0; v < m.positions.length; v += 3) {
      apply(world(i), m.positions.slice(v, v + 3)).forEach((c, k) => { min[k] = Math.min(min[k], c); max[k] = Math.max(max[k], c); });
    }
  }
  return { bytes: glb(json, body), triangles, min, max };
}

// ---- gltfpack and the command line ----------------------------------------------------------

/** gltfpack run on `input` bytes with `flags` (its own virtual file system: nothing on disk). */
async function gltfpack(input, flags) {
  const files = { 'in.glb': input };
  const log = await pack(['-i', 'in.glb', '-o', 'out.glb', ...flags], {
    read: (path) => files[path] ?? (() => { throw new Error(`gltfpack asked for ${path}`); })(),
    write: (path, data) => { files[path] = Buffer.from(data); },
  });
  assert.ok(files['out.glb'], `gltfpack ${flags.join(' ')} wrote nothing: ${log}`);
  return files['out.glb'];
}

/** The JSON chunk of a .glb. */
const glbJson = (bytes) => JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString('utf8'));

let dir;
before(() => {
  assert.ok(existsSync(bin), `no blastfield binary at ${bin} (cargo build --release, or set BLASTFIELD_BIN)`);
  dir = mkdtempSync(join(tmpdir(), 'blastfield-gltfpack-'));
});
after(() => rmSync(dir, { recursive: true, force: true }));

/** `blastfield inspect` of `bytes`, parsed: triangles, bounds, uvs, materials, warnings, cut. */
function inspect(name, bytes) {
  const path = join(dir, name);
  writeFileSync(path, bytes);
  const out = execFileSync(bin, ['inspect', path, '--pieces', '12'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  const line = (key) => out.split('\n').find((l) => l.startsWith(key)) ?? '';
  const numbers = (s) => (s.match(/-?\d+(\.\d+)?(e-?\d+)?/g) ?? []).map(Number);
  const bounds = numbers(line('bounds'));
  return {
    out,
    triangles: numbers(line('triangles'))[0],
    min: bounds.slice(0, 3),
    max: bounds.slice(3, 6),
    uvs: line('uvs/colours').includes('true/'),
    materials: out.split('\n').filter((l) => l.startsWith('material ')).map((l) => ({
      colour: numbers(l.slice(l.indexOf('base colour'))), textured: l.endsWith(', textured'),
    })),
    warnings: out.split('\n').filter((l) => l.startsWith('warning')),
    fragments: numbers(line('fracture').split('→')[1] ?? '')[0],
  };
}

// The flag sets, and the extensions each output must declare so the decoders are exercised.
const FLAGS = [
  { flags: [], uses: ['KHR_mesh_quantization'] },
  { flags: ['-vpn', '-vt', '10'], uses: ['KHR_mesh_quantization'] },
  { flags: ['-vp', '16', '-vn', '8', '-vpi'], uses: ['KHR_mesh_quantization'] },
  { flags: ['-c'], uses: ['KHR_mesh_quantization', 'EXT_meshopt_compression'] },
  { flags: ['-cc', '-vpf', '-vn', '12'], uses: ['EXT_meshopt_compression'] },
  { flags: ['-cz'], uses: ['KHR_meshopt_compression'] },
  { flags: ['-c', '-kn', '-km'], uses: ['KHR_mesh_quantization', 'EXT_meshopt_compression'] },
];

const SOURCES = {
  sphere: () => ({ bytes: readFileSync('tests/data/gltfpack/sphere.glb') }),
  'centimetre scene': centimetreScene,
};

for (const [name, make] of Object.entries(SOURCES)) {
  test(`gltfpack's output of the ${name} loads and cuts as its source does, with every flag set`, async () => {
    const source = make();
    const plain = inspect(`${name}.glb`, source.bytes);
    assert.deepEqual(plain.warnings, [], plain.out);
    if (source.min) {
      // The loader's node transforms against the ones computed here.
      const tol = 1e-4 * Math.hypot(...source.max.map((v, k) => v - source.min[k]));
      assert.equal(plain.triangles, source.triangles);
      plain.min.forEach((v, k) => assert.ok(Math.abs(v - source.min[k]) < Math.max(tol, 1e-4), `min ${plain.min} against ${source.min}`));
      plain.max.forEach((v, k) => assert.ok(Math.abs(v - source.max[k]) < Math.max(tol, 1e-4), `max ${plain.max} against ${source.max}`));
    }
    const diagonal = Math.hypot(...plain.max.map((v, k) => v - plain.min[k]));
    const magnitude = Math.max(...plain.min.map(Math.abs), ...plain.max.map(Math.abs));
    for (const { flags, uses } of FLAGS) {
      const what = `gltfpack ${flags.join(' ') || '(defaults)'} on the ${name}`;
      const packed = await gltfpack(source.bytes, flags);
      const declared = glbJson(packed).extensionsUsed ?? [];
      for (const e of uses) assert.ok(declared.includes(e), `${what} declares ${declared}, not ${e}`);
      console.log(`${what}: ${packed.length} bytes (source ${source.bytes.length}), ${declared.join(' ')}`);
      const got = inspect(`${name} ${flags.join('')}.glb`, packed);
      assert.deepEqual(got.warnings, [], `${what}:\n${got.out}`);
      assert.equal(got.triangles, plain.triangles, `${what}: triangles`);
      // gltfpack drops texture coordinates no texture reads.
      if (plain.materials.some((m) => m.textured)) assert.equal(got.uvs, plain.uvs, `${what}: texture coordinates`);
      assert.deepEqual(got.materials.map((m) => m.textured).sort(), plain.materials.map((m) => m.textured).sort(), `${what}: textures`);
      const colours = (r) => r.materials.map((m) => m.colour.map((c) => c.toFixed(2)).join(' ')).sort();
      assert.deepEqual([...new Set(colours(got))], [...new Set(colours(plain))], `${what}: base colours`);
      // Integer positions keep ≥ 14 bits of the extent, floating ones (-vpf) a 14-bit mantissa of
      // each coordinate; inspect prints 4 decimals.
      const tol = diagonal * 2 ** -13 + magnitude * 2 ** -13 + 1e-4;
      for (const [a, b, end] of [[got.min, plain.min, 'min'], [got.max, plain.max, 'max']]) {
        a.forEach((v, k) => assert.ok(Math.abs(v - b[k]) <= tol, `${what}: bounds ${end} ${a} against ${b} (tolerance ${tol})`));
      }
      assert.ok(got.fragments >= 6, `${what}: cut into ${got.fragments} fragments\n${got.out}`);
    }
  });
}
