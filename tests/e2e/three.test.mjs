// The baked blast in the client most web pages will play it with: three.js from npm
// (GLTFLoader with its MeshoptDecoder) in headless Chromium loads the compact .glb that
// `blastfield bake` writes (KHR_mesh_quantization + EXT_meshopt_compression), plays its
// animation and draws it; at t = 1.5 s every fragment node is where the simulation has the
// fragment's centre (`blastfield simulate --positions`), within 1e-3 of the model's diagonal.
// The CLI is taken from BLASTFIELD_BIN, else $CARGO_TARGET_DIR/release/blastfield.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { mkdir, writeFile } from 'node:fs/promises';
import { join } from 'node:path';
import { useBrowser, openPage, decodePng } from './browser.mjs';

const target = process.env.CARGO_TARGET_DIR || 'target';
const bin = process.env.BLASTFIELD_BIN || join(target, 'release', 'blastfield');
const ART = 'target/artifacts';
const PIECES = '30';
const T = 1.5;

before(async () => {
  assert.ok(existsSync(bin), `no blastfield binary at ${bin} (cargo build --release, or set BLASTFIELD_BIN)`);
  assert.ok(existsSync('node_modules/three/build/three.module.js'), 'three is a devDependency (package.json): run npm install');
  await mkdir(ART, { recursive: true });
});
const browser = useBrowser('.'); // the repository: node_modules/three and the baked file

// A page that imports three.js as an application would (an import map onto the npm package).
const PAGE = `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,">
<canvas id="c" width="480" height="320" style="width:480px;height:320px"></canvas>
<script type="importmap">{"imports": {"three": "/node_modules/three/build/three.module.js",
  "three/addons/": "/node_modules/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
window.play = async (url, t) => {
  const gltf = await new GLTFLoader().setMeshoptDecoder(MeshoptDecoder).loadAsync(url);
  const rest = {};
  gltf.scene.traverse((o) => { if (/^fragment_\\d+$/.test(o.name)) rest[o.name] = o.position.toArray(); });
  const mixer = new THREE.AnimationMixer(gltf.scene);
  for (const clip of gltf.animations) mixer.clipAction(clip).play();
  mixer.setTime(t);
  gltf.scene.updateMatrixWorld(true);
  const positions = {};
  let meshes = 0, vertices = 0;
  gltf.scene.traverse((o) => {
    if (/^fragment_\\d+$/.test(o.name)) positions[o.name] = o.getWorldPosition(new THREE.Vector3()).toArray();
    if (o.isMesh) { meshes++; vertices += o.geometry.attributes.position.count; }
  });
  // Drawn from the front, framing what is in the scene at t.
  const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('c'), antialias: false });
  renderer.setClearColor(0x15171b);
  const scene = new THREE.Scene();
  scene.add(gltf.scene, new THREE.HemisphereLight(0xffffff, 0x404040, 3));
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const centre = box.getCenter(new THREE.Vector3()), radius = box.getSize(new THREE.Vector3()).length() / 2;
  const camera = new THREE.PerspectiveCamera(45, 480 / 320, radius / 100, radius * 100);
  camera.position.copy(centre).add(new THREE.Vector3(0, radius * 0.6, radius * 2.6));
  camera.lookAt(centre);
  renderer.render(scene, camera);
  return {
    positions, rest, meshes, vertices,
    clips: gltf.animations.map((c) => ({ name: c.name, duration: c.duration, tracks: c.tracks.length })),
    extensions: gltf.parser.json.extensionsUsed ?? [],
  };
};
window.ready = true;
</script>`;

test('three.js (GLTFLoader + MeshoptDecoder) plays the compact bake, and at 1.5 s every fragment is where the simulation has it', async () => {
  const glb = join(ART, 'three-bake.glb');
  execFileSync(bin, ['bake', 'teapot', '--pieces', PIECES, '--seconds', '3', '--fps', '30', '--out', glb], { stdio: ['ignore', 'pipe', 'inherit'] });
  const sim = JSON.parse(execFileSync(bin, ['simulate', 'teapot', '--pieces', PIECES, '--seconds', String(T), '--positions'], { encoding: 'utf8' }));
  assert.ok(Math.abs(sim.time - T) < 1e-4, `simulated to ${sim.time} s`);

  await browser.ctx.route(`${browser.url}three.html`, (r) => r.fulfill({ contentType: 'text/html', body: PAGE }));
  const { p, problems } = await openPage(browser.ctx, `${browser.url}three.html`);
  await p.waitForFunction(() => window.ready, null, { timeout: 60_000 });
  const r = await p.evaluate(([url, t]) => window.play(url, t), [`/${glb}`, T]);

  assert.deepEqual([...r.extensions].sort(), ['EXT_meshopt_compression', 'KHR_mesh_quantization']);
  assert.equal(r.clips.length, 1);
  assert.ok(Math.abs(r.clips[0].duration - 3) < 1e-3, `the clip lasts ${r.clips[0].duration} s`);
  assert.ok(r.clips[0].tracks > 0);
  const names = Object.keys(r.positions);
  assert.equal(names.length, sim.positions.length, 'one node per fragment');
  assert.ok(r.meshes >= sim.positions.length * 0.9 && r.vertices > 1000, `${r.meshes} meshes, ${r.vertices} vertices`);

  // The model's diagonal, as the CLI's report gives it.
  const { diagonal } = JSON.parse(execFileSync(bin, ['simulate', 'teapot', '--pieces', PIECES, '--report', '0.01'], { encoding: 'utf8' }));
  const tolerance = 1e-3 * diagonal;
  let worst = 0, moved = 0;
  sim.positions.forEach((s, i) => {
    const b = r.positions[`fragment_${i}`];
    assert.ok(b, `no node fragment_${i}`);
    worst = Math.max(worst, ...s.map((x, k) => Math.abs(x - b[k])));
    if (Math.hypot(...s.map((x, k) => x - r.rest[`fragment_${i}`][k])) > 0.01) moved++;
  });
  console.log(`three.js ${r.clips[0].tracks} tracks, ${r.meshes} meshes, ${r.vertices} vertices; worst ${worst.toExponential(2)} m of ${tolerance.toExponential(2)}; ${moved}/${sim.positions.length} moved`);
  assert.ok(worst <= tolerance, `a fragment is ${worst.toExponential(2)} m from the simulation (tolerance ${tolerance.toExponential(2)} m)`);
  assert.ok(moved * 2 > sim.positions.length, `only ${moved} fragments moved by 1.5 s`);

  // Drawn: the pieces cover part of the frame in the model's colours.
  const png = await p.locator('#c').screenshot();
  await writeFile(join(ART, 'e2e-three-1.5s.png'), png);
  const img = decodePng(png);
  let lit = 0;
  for (let i = 0; i < img.data.length; i += 4) {
    if (Math.abs(img.data[i] - 0x15) + Math.abs(img.data[i + 1] - 0x17) + Math.abs(img.data[i + 2] - 0x1b) > 30) lit++;
  }
  // The camera frames every fragment at 1.5 s; the debris is spread over a box about twice
  // the model's size, so the pieces cover well under 1 % of the picture: 0.3 % says it drew
  // them (1 109 px measured; the positions above are the real check).
  assert.ok(lit > 0.003 * img.width * img.height, `three.js drew ${lit} px`);
  assert.deepEqual(problems, []);
  await p.close();
});
