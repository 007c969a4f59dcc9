// Writes the npm package into DIR (empty or missing) from `make web`'s builds: the WebGL2 build
// at the package's root (www/pkg: the bindings, their .d.ts and the wasm), the crate's
// README.md, name, version and licence (Cargo.toml), the <blast-view> widget (blast-view.js and every module it reaches: blast-view/, the shared
// util.js, the loading worker cutter.js, cut-worker.js and cut-job.js, the Draco modules
// draco.js and draco-decoder.js) and its TypeScript declarations, the WebGPU-only build the
// widget prefers (webgpu/, from www/pkg-webgpu), the core build the loading worker runs (core/,
// from www/pkg-core), Google's Draco decoder loaded on demand (draco/, from `make web`'s
// www/draco), and the package.json fields a consumer needs.
//
// The modules are found by following the relative imports (static, dynamic and `new URL(…,
// import.meta.url)`) from www/blast-view.js, keeping their folders; every specifier must name a
// file or folder that is there, or the script fails. A specifier that names one of the builds
// (www/pkg, www/pkg-webgpu, www/pkg-core) is rewritten to where the package holds it: the
// package's own bindings, webgpu/ or core/.
// Usage: node scripts/npm_package.mjs DIR
import { readFile, writeFile, mkdir, copyFile, stat } from 'node:fs/promises';
import { join, posix } from 'node:path';

const WWW = 'www';
const BUILD_FILES = ['blastfield.js', 'blastfield_bg.wasm', 'blastfield.d.ts', 'blastfield_bg.wasm.d.ts'];
const DECODER_FILES = ['draco/draco_decoder.js', 'draco/draco_decoder.wasm'];
// www/ folder → the package's folder for the same build ('' : the package's root, for the
// WebGL2 build that www/pkg holds).
const BUILDS = { pkg: '', 'pkg-webgpu': 'webgpu', 'pkg-core': 'core' };

const dir = process.argv[2];
if (!dir) throw new Error('usage: node scripts/npm_package.mjs DIR');

const SPECIFIER = /(\bfrom\s*|\bimport\(\s*|\bnew URL\(\s*)(['"])(\.{1,2}\/[^'"]*)\2/g;
const exists = (path) => stat(join(WWW, path)).then(() => true, () => false);

/** The crate's name, version and licence from Cargo.toml's [package] table (plain `key = "value"` lines). */
function crate(toml) {
  const table = toml.split(/^\[/m).find((t) => t.startsWith('package]'));
  const field = (key) => {
    const m = table?.match(new RegExp(`^${key}\\s*=\\s*"([^"]*)"`, 'm'));
    if (!m) throw new Error(`Cargo.toml: no ${key} in [package]`);
    return m[1];
  };
  return { name: field('name'), version: field('version'), license: field('license') };
}

/** A path under www/ as the package holds it. */
function packaged(path) {
  const [top, ...rest] = path.split('/');
  return top in BUILDS ? posix.join(BUILDS[top], ...rest) : path;
}

// The widget's modules, from blast-view.js along their relative specifiers; the builds each
// one names (www/ folder → the module that named it first).
const modules = new Map(); // www path → source
const buildsUsed = new Map();
const queue = ['blast-view.js'];
while (queue.length) {
  const path = queue.shift();
  if (modules.has(path)) continue;
  const source = await readFile(join(WWW, path), 'utf8');
  modules.set(path, source);
  for (const [, , , spec] of source.matchAll(SPECIFIER)) {
    const target = posix.normalize(posix.join(posix.dirname(path), spec));
    if (target.startsWith('..')) throw new Error(`www/${path}: ${spec} is outside www/`);
    if (!(await exists(target))) throw new Error(`www/${path}: ${spec} names www/${target}, which does not exist`);
    const top = target.split('/')[0];
    if (top in BUILDS) { if (!buildsUsed.has(top)) buildsUsed.set(top, path); }
    else if (target.endsWith('.js')) queue.push(target);
  }
}
for (const [top, module] of [['pkg', 'the widget'], ['pkg-webgpu', 'the widget'], ['pkg-core', 'the loading worker']]) {
  if (!buildsUsed.has(top)) throw new Error(`${module} no longer loads www/${top}/blastfield.js: the package would ship a build nothing loads`);
}
for (const needed of ['cutter.js', 'cut-worker.js', 'cut-job.js', 'step-worker.js', 'draco.js']) {
  if (!modules.has(needed)) throw new Error(`www/blast-view.js no longer reaches www/${needed}`);
}

/** `source` of www module `path` with each specifier of a build rewritten for the package. */
function rewrite(path, source) {
  return source.replace(SPECIFIER, (whole, lead, quote, spec) => {
    const target = posix.normalize(posix.join(posix.dirname(path), spec));
    const inPackage = packaged(target);
    if (inPackage === target) return whole;
    let rel = posix.relative(posix.dirname(path), inPackage);
    if (!rel.startsWith('.')) rel = `./${rel}`;
    return `${lead}${quote}${rel}${quote}`;
  });
}

for (const [path, source] of modules) {
  await mkdir(join(dir, posix.dirname(path)), { recursive: true });
  await writeFile(join(dir, path), rewrite(path, source));
}
// The builds: WebGL2 at the root (the bindings the package's main module is), WebGPU-only
// (the widget's choice where WebGPU works) and the core build (the loading worker's, also run
// on the page's thread where no worker can run).
for (const top of ['pkg', 'pkg-webgpu', 'pkg-core']) {
  await mkdir(join(dir, BUILDS[top]), { recursive: true });
  for (const f of BUILD_FILES) await copyFile(join(WWW, top, f), join(dir, BUILDS[top], f));
}
// KHR_draco_mesh_compression: draco-decoder.js loads Google's decoder from ./draco/ beside it.
await mkdir(join(dir, 'draco'), { recursive: true });
for (const f of DECODER_FILES) await copyFile(join(WWW, f), join(dir, f));
const types = await readFile(join(WWW, 'blast-view.d.ts'), 'utf8');
if (!types.includes("'./pkg/blastfield.js'")) throw new Error('www/blast-view.d.ts no longer imports ./pkg/blastfield.js');
await writeFile(join(dir, 'blast-view.d.ts'), rewrite('blast-view.d.ts', types));

await copyFile('README.md', join(dir, 'README.md'));
const pkgPath = join(dir, 'package.json');
const pkg = crate(await readFile('Cargo.toml', 'utf8'));
pkg.description = 'Explosion fragmentation driven by a diffusion flow field: WebAssembly core, wgpu renderer (WebGPU/WebGL2) and a <blast-view> web component';
pkg.type = 'module';
pkg.module = 'blastfield.js';
pkg.types = 'blastfield.d.ts';
pkg.main = 'blastfield.js';
pkg.files = [...new Set([...BUILD_FILES, ...modules.keys(), 'blast-view.d.ts', 'README.md',
  ...BUILD_FILES.map((f) => `core/${f}`), ...BUILD_FILES.map((f) => `webgpu/${f}`), ...DECODER_FILES])];
pkg.exports = {
  '.': { types: './blastfield.d.ts', default: './blastfield.js' },
  './blast-view.js': { types: './blast-view.d.ts', default: './blast-view.js' },
  './blastfield_bg.wasm': './blastfield_bg.wasm',
  './webgpu/blastfield.js': { types: './webgpu/blastfield.d.ts', default: './webgpu/blastfield.js' },
  './webgpu/blastfield_bg.wasm': './webgpu/blastfield_bg.wasm',
};
pkg.sideEffects = ['./blast-view.js'];
pkg.keywords = ['explosion', 'fracture', 'webgpu', 'webgl2', 'wasm', 'gltf', 'web-component'];
await writeFile(pkgPath, JSON.stringify(pkg, null, 2) + '\n');
console.log(`${pkg.name}@${pkg.version}: ${pkg.files.join(', ')}`);
