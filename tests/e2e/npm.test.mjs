// The npm package (`make npm`): its package.json fields and files, then the packed tarball
// installed into a scratch page outside the repository, where the widget renders and detonates.
// The widget's declarations (blast-view.d.ts) are compared with the element the browser
// defines, and type-checked with a small consumer when the TypeScript compiler can be
// required (a devDependency, installed by `make node-deps`).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile, writeFile, mkdtemp, readdir } from 'node:fs/promises';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { useBrowser } from './browser.mjs';

const typescript = (() => {
  try { return createRequire(import.meta.url)('typescript'); } catch { return null; }
})();

const NPM = resolve(process.env.BLASTFIELD_NPM_DIR || join(process.env.CARGO_TARGET_DIR || 'target', 'npm'));
let scratch;

/** The served folder: a scratch folder outside the repository with the packed tarball
 *  installed in it and a page of two widgets from it. */
async function installScratch() {
  const tarball = (await readdir(NPM).catch(() => [])).find((f) => /^blastfield-.*\.tgz$/.test(f));
  if (!tarball) throw new Error(`no packed tarball in ${NPM}: run \`make npm\` first`);
  scratch = await mkdtemp(join(tmpdir(), 'blastfield-npm-'));
  await writeFile(join(scratch, 'package.json'), JSON.stringify({ name: 'scratch', private: true, type: 'module' }));
  execFileSync('npm', ['install', '--no-audit', '--no-fund', '--prefer-offline', join(NPM, tarball)], { cwd: scratch, stdio: 'pipe' });
  await writeFile(join(scratch, 'index.html'), `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,">
<script type="module" src="./node_modules/blastfield/blast-view.js"></script>
<blast-view id="w" pieces="20" backend="webgl" style="height:240px"></blast-view>
<blast-view id="g" pieces="20" style="height:240px"></blast-view>`);
  return scratch;
}
const browser = useBrowser(installScratch);

test('package.json points at the module, the types and the widget', async () => {
  const dir = join(scratch, 'node_modules', 'blastfield');
  const pkg = JSON.parse(await readFile(join(dir, 'package.json'), 'utf8'));
  assert.equal(pkg.name, 'blastfield');
  assert.match(pkg.version, /^\d+\.\d+\.\d+/);
  assert.equal(pkg.module, 'blastfield.js');
  assert.equal(pkg.types, 'blastfield.d.ts');
  assert.equal(pkg.license, 'MIT OR Apache-2.0');
  for (const f of ['blastfield.js', 'blastfield_bg.wasm', 'blastfield.d.ts', 'blast-view.js', 'blast-view.d.ts', 'README.md', 'webgpu/blastfield.js', 'webgpu/blastfield_bg.wasm',
    'blast-view/base.js', 'blast-view/attributes.js', 'blast-view/wasm.js', 'util.js', 'cutter.js', 'cut-worker.js', 'cut-job.js', 'step-worker.js', 'blast-view/stepper.js', 'core/blastfield.js', 'core/blastfield_bg.wasm',
    'draco.js', 'draco-decoder.js', 'draco/draco_decoder.js', 'draco/draco_decoder.wasm']) {
    assert.ok(pkg.files.includes(f), `files lacks ${f}`);
    await readFile(join(dir, f));
  }
  const dts = await readFile(join(dir, 'blastfield.d.ts'), 'utf8');
  assert.match(dts, /export class BlastView/);
  assert.match(dts, /detonate\(\): void/);
  assert.deepEqual(pkg.exports['./blast-view.js'], { types: './blast-view.d.ts', default: './blast-view.js' });
  const widgetDts = await readFile(join(dir, 'blast-view.d.ts'), 'utf8');
  assert.match(widgetDts, /from '\.\/blastfield\.js'/, 'the declarations import the bindings beside them');
  assert.match(widgetDts, /export declare class BlastViewElement extends HTMLElement/);
  assert.match(widgetDts, /declare global \{\s*interface HTMLElementTagNameMap \{\s*'blast-view': BlastViewElement;/);
});

// The consumer a TypeScript user writes; every `@ts-expect-error` must meet an error, so the
// check fails if the declarations became too loose as well as when they do not compile.
const CONSUMER = `import 'blastfield/blast-view.js';
import type { BlastViewElement, BlastViewModelInfo, BlastViewStats } from 'blastfield/blast-view.js';
import type { BlastView } from 'blastfield';
const el = document.createElement('blast-view');
const same: BlastViewElement = el;
const found: BlastViewElement | null = document.querySelector('blast-view');
el.pieces = 20; el.seed = 7; el.parts = false; el.mode = 'absolute'; el.units = 'cm'; el.timeScale = 'real';
el.speed = 0.5; el.show = 'cracks front'; el.backend = 'webgl'; el.alt = 'A teapot'; el.src = null; el.blast = '0,0.2,0';
el.autoplay = true; el.controls = true; el.placeOnClick = true; el.dropFiles = true;
el.params = { u: 120, a: '0.3' }; el.params = 'u=120; a=0.3';
const u: number = el.params.u;
el.addEventListener('load', (e) => { const n: number = e.detail.fragments; const w: string[] = e.detail.warnings; });
el.addEventListener('error', (e) => { e.preventDefault(); const m: string = e.detail.message; });
el.addEventListener('blast-change', (e) => { const [x, y, z]: number[] = e.detail.point; const r: 'load' | 'pick' | 'attribute' | 'units' = e.detail.reason; });
el.addEventListener('frame', (e) => { const t: number = e.detail.time; });
el.addEventListener('click', (e) => { const b: number = e.button; });
const s: BlastViewStats | null = el.stats;
const v: BlastView | null = el.view;
const p: [number, number, number] | null = el.blastPoint;
async function run(file: File, files: FileList): Promise<void> {
  const info: BlastViewModelInfo = await el.load('model.glb');
  await el.load(file); await el.load(files); await el.load(new Uint8Array(4)); await el.load(null);
  const blob: Blob = await el.bake(3, 30);
  const recut: BlastViewModelInfo | null = await el.recut({ pieces: 40, seed: 1 });
  el.cancelLoad();
  el.addEventListener('progress', (e) => { const f: number = e.detail.fraction; });
  el.detonate(); el.pause(); el.play(); el.step(); el.reset(); el.frameModel();
  const profile = el.speedProfile(96);
  const speeds: Float32Array | undefined = profile?.speeds;
  found?.detonate();
}
// @ts-expect-error pieces is a number
el.pieces = 'many';
// @ts-expect-error not a mode
el.mode = 'sideways';
// @ts-expect-error read-only
el.stats = null;
// @ts-expect-error no such method
el.explode();
// @ts-expect-error the load event carries model info, not a message
el.addEventListener('load', (e) => { const m: string = e.detail.message; });
export { same, u, s, v, p, run };
`;

test('blast-view.d.ts type-checks for a consumer of the installed package', async () => {
  assert.ok(typescript, 'typescript is a devDependency (package.json): run npm install');
  const file = join(scratch, 'consumer.ts');
  await writeFile(file, CONSUMER);
  const ts = typescript;
  const program = ts.createProgram([file], {
    strict: true, noEmit: true, target: ts.ScriptTarget.ES2022, module: ts.ModuleKind.ESNext,
    moduleResolution: ts.ModuleResolutionKind.Bundler, lib: ['lib.es2022.d.ts', 'lib.dom.d.ts', 'lib.esnext.disposable.d.ts'],
    types: [], skipLibCheck: false,
  });
  const diagnostics = ts.getPreEmitDiagnostics(program).map((d) => {
    const where = d.file ? `${d.file.fileName.replace(scratch, '')}:${d.file.getLineAndCharacterOfPosition(d.start).line + 1}: ` : '';
    return where + ts.flattenDiagnosticMessageText(d.messageText, '\n');
  });
  assert.deepEqual(diagnostics, [], `TypeScript ${ts.version}`);
  assert.ok(program.getSourceFiles().some((f) => f.fileName.endsWith('blastfield/blast-view.d.ts')), 'the declarations were not resolved from the package');
});

test('the installed widget renders and detonates in a page outside the repository, on either build', async () => {
  const p = await browser.ctx.newPage();
  const problems = [];
  p.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  p.on('pageerror', (e) => problems.push(e.message));
  await p.goto(browser.url);
  for (const id of ['w', 'g']) {
    await p.waitForFunction((id) => document.getElementById(id).view?.stats().fragments >= 20, id, { timeout: 90_000 });
    await p.evaluate((id) => document.getElementById(id).detonate(), id);
    // The counts describe stateTime: with the GPU solver (WebGPU) its last read-back.
    await p.waitForFunction((id) => document.getElementById(id).view.stats().stateTime > 0.1, id, { timeout: 60_000 });
    const s = await p.evaluate((id) => document.getElementById(id).view.stats(), id);
    assert.ok(s.moving + s.resting > 0, JSON.stringify(s));
    assert.equal(s.backend, id === 'w' ? 'webgl' : 'webgpu');
  }
  // backend="webgl" takes the package's main build, "auto" the WebGPU-only one beside it.
  const wasm = await p.evaluate(() => performance.getEntriesByType('resource').map((e) => new URL(e.name).pathname).filter((x) => x.endsWith('.wasm')).sort());
  assert.deepEqual(wasm, ['/node_modules/blastfield/blastfield_bg.wasm', '/node_modules/blastfield/webgpu/blastfield_bg.wasm']);
  assert.deepEqual(problems, []);
  await p.close();
});

test('blast-view.d.ts declares what the installed element has: attributes, properties, methods, events', async () => {
  const p = await browser.ctx.newPage();
  await p.goto(browser.url);
  const api = await p.evaluate(async () => {
    await customElements.whenDefined('blast-view');
    const El = customElements.get('blast-view');
    // The element is a base and feature mixins: its members are on every prototype up to
    // HTMLElement's, its static members on every constructor up to HTMLElement.
    const members = new Set(), statics = new Set();
    for (let c = El; c && c !== HTMLElement; c = Object.getPrototypeOf(c)) {
      for (const n of Object.getOwnPropertyNames(c.prototype)) if (n !== 'constructor' && !n.startsWith('_') && !/Callback$/.test(n)) members.add(n);
      for (const n of Object.getOwnPropertyNames(c)) if (!['length', 'name', 'prototype'].includes(n) && !n.startsWith('_')) statics.add(n);
    }
    const el = document.getElementById('w');
    const reflected = El.observedAttributes.map((a) => {
      const prop = a.replace(/-([a-z])/g, (_, c) => c.toUpperCase());
      return [a, prop, prop in el];
    });
    return { attributes: El.observedAttributes, members: [...members], reflected, statics: [...statics] };
  });
  await p.close();
  const dir = join(scratch, 'node_modules', 'blastfield');
  const pkg = JSON.parse(await readFile(join(dir, 'package.json'), 'utf8'));
  // The events the installed modules fire, from their source (every module the package ships).
  const sources = await Promise.all(pkg.files.filter((f) => f.endsWith('.js')).map((f) => readFile(join(dir, f), 'utf8')));
  const events = [...new Set(sources.flatMap((source) => [...source.matchAll(/new CustomEvent\('([^']+)'/g)].map((m) => m[1])))];
  for (const s of ['live', 'gpuRetryMs', 'dracoDecoderUrl', 'observedAttributes', 'restart', 'selfTestPanic']) assert.ok(api.statics.includes(s), `the element has no static ${s}`);
  const dts = await readFile(join(dir, 'blast-view.d.ts'), 'utf8');
  const declared = (name) => new RegExp(`^\\s*(?:readonly |static |static readonly |get |set )?${name}\\??[(:]`, 'm').test(dts);
  for (const [attr, prop, present] of api.reflected) {
    assert.ok(present, `the element has no property for attribute ${attr}`);
    assert.ok(declared(prop), `blast-view.d.ts does not declare ${prop} (attribute ${attr})`);
  }
  for (const m of [...api.members, ...api.statics]) assert.ok(declared(m), `blast-view.d.ts does not declare ${m}`);
  const map = dts.slice(dts.indexOf('interface BlastViewEventMap'), dts.indexOf('export declare class'));
  for (const e of events) assert.match(map, new RegExp(`^\\s*'?${e}'?: CustomEvent<`, 'm'), `BlastViewEventMap lacks ${e}`);
  assert.ok(events.length >= 9, events.join(' '));
});
