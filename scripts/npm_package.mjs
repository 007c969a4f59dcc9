// Completes the npm package that `wasm-pack build --target web` wrote into DIR: adds the
// <blast-view> widget module and its TypeScript declarations (both importing the generated
// bindings beside them), the WebGPU-only build the widget prefers (webgpu/, from www/pkg-webgpu),
// the loading worker with the core build it runs (cutter.js, cut-worker.js, cut-job.js, core/, from
// www/pkg-core), the Draco decoding module and Google's decoder it loads on demand (draco.js,
// draco/, from `make web`'s www/draco), and the package.json fields a consumer needs.
// Usage: node scripts/npm_package.mjs DIR
import { readFile, writeFile, mkdir, copyFile } from 'node:fs/promises';
import { join } from 'node:path';

const WEBGPU_FILES = ['blastfield.js', 'blastfield_bg.wasm', 'blastfield.d.ts', 'blastfield_bg.wasm.d.ts'];
const CORE_FILES = WEBGPU_FILES;
const DRACO_FILES = ['draco.js', 'draco/draco_decoder.js', 'draco/draco_decoder.wasm'];
const dir = process.argv[2];
if (!dir) throw new Error('usage: node scripts/npm_package.mjs DIR');
const widget = await readFile('www/blast-view.js', 'utf8');
for (const build of ["'./pkg/blastfield.js'", "'./pkg-webgpu/blastfield.js'"]) {
  if (!widget.includes(build)) throw new Error(`www/blast-view.js no longer loads ${build}`);
}
await writeFile(join(dir, 'blast-view.js'), widget.replaceAll("'./pkg/blastfield.js'", "'./blastfield.js'").replaceAll("'./pkg-webgpu/blastfield.js'", "'./webgpu/blastfield.js'"));
// The WebGPU-only build (`make web`'s www/pkg-webgpu), which the widget loads where WebGPU works.
await mkdir(join(dir, 'webgpu'), { recursive: true });
for (const f of WEBGPU_FILES) await copyFile(join('www/pkg-webgpu', f), join(dir, 'webgpu', f));
// The loading worker: blast-view.js imports ./cutter.js, which starts ./cut-worker.js, which
// imports the core build (www/pkg-core → core/).
if (!widget.includes("from './cutter.js'")) throw new Error('www/blast-view.js no longer imports ./cutter.js');
// Both run their jobs through ./cut-job.js, which loads the core build (also on the page's
// thread, where no worker can run).
const job = await readFile('www/cut-job.js', 'utf8');
if (!job.includes("'./pkg-core/blastfield.js'")) throw new Error('www/cut-job.js no longer loads ./pkg-core/blastfield.js');
await writeFile(join(dir, 'cut-job.js'), job.replaceAll("'./pkg-core/blastfield.js'", "'./core/blastfield.js'"));
for (const f of ['cutter.js', 'cut-worker.js']) {
  if (!(await readFile(join('www', f), 'utf8')).includes("'./cut-job.js'")) throw new Error(`www/${f} no longer imports ./cut-job.js`);
  await copyFile(join('www', f), join(dir, f));
}
await mkdir(join(dir, 'core'), { recursive: true });
for (const f of CORE_FILES) await copyFile(join('www/pkg-core', f), join(dir, 'core', f));
// KHR_draco_mesh_compression: the loading worker (or the page's thread, where no worker runs)
// imports ./draco.js for such files, which loads the decoder from ./draco/ beside it.
if (!job.includes("import('./draco.js')")) throw new Error('www/cut-job.js no longer imports ./draco.js');
await mkdir(join(dir, 'draco'), { recursive: true });
for (const f of DRACO_FILES) await copyFile(join('www', f), join(dir, f));
const types = await readFile('www/blast-view.d.ts', 'utf8');
if (!types.includes("'./pkg/blastfield.js'")) throw new Error('www/blast-view.d.ts no longer imports ./pkg/blastfield.js');
await writeFile(join(dir, 'blast-view.d.ts'), types.replaceAll("'./pkg/blastfield.js'", "'./blastfield.js'"));

const pkgPath = join(dir, 'package.json');
const pkg = JSON.parse(await readFile(pkgPath, 'utf8'));
pkg.description = 'Explosion fragmentation driven by a diffusion flow field: WebAssembly core, wgpu renderer (WebGPU/WebGL2) and a <blast-view> web component';
pkg.license = 'MIT OR Apache-2.0';
pkg.type = 'module';
pkg.module = 'blastfield.js';
pkg.types = 'blastfield.d.ts';
pkg.files = [...new Set([...(pkg.files || []), 'blastfield.js', 'blastfield_bg.wasm', 'blastfield.d.ts', 'blastfield_bg.wasm.d.ts', 'blast-view.js', 'blast-view.d.ts', 'cutter.js', 'cut-worker.js', 'cut-job.js', 'README.md', ...CORE_FILES.map((f) => `core/${f}`), ...WEBGPU_FILES.map((f) => `webgpu/${f}`), ...DRACO_FILES])];
pkg.exports = {
  '.': { types: './blastfield.d.ts', default: './blastfield.js' },
  './blast-view.js': { types: './blast-view.d.ts', default: './blast-view.js' },
  './blastfield_bg.wasm': './blastfield_bg.wasm',
  './webgpu/blastfield.js': { types: './webgpu/blastfield.d.ts', default: './webgpu/blastfield.js' },
  './webgpu/blastfield_bg.wasm': './webgpu/blastfield_bg.wasm',
};
pkg.sideEffects = ['./blast-view.js', './snippets/*'];
pkg.keywords = ['explosion', 'fracture', 'webgpu', 'webgl2', 'wasm', 'gltf', 'web-component'];
await writeFile(pkgPath, JSON.stringify(pkg, null, 2) + '\n');
console.log(`${pkg.name}@${pkg.version}: ${pkg.files.join(', ')}`);
