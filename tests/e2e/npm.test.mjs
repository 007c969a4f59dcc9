// The npm package (`make npm`): its package.json fields and files, then the packed tarball
// installed into a scratch page outside the repository, where the widget renders and detonates.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile, writeFile, mkdtemp, readdir } from 'node:fs/promises';
import { execFileSync } from 'node:child_process';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { serve, launch } from './browser.mjs';

const NPM = resolve(process.env.BLASTFIELD_NPM_DIR || join(process.env.CARGO_TARGET_DIR || 'target', 'npm'));
let scratch, srv, ctx;

before(async () => {
  const tarball = (await readdir(NPM).catch(() => [])).find((f) => /^blastfield-.*\.tgz$/.test(f));
  if (!tarball) throw new Error(`no packed tarball in ${NPM}: run \`make npm\` first`);
  scratch = await mkdtemp(join(tmpdir(), 'blastfield-npm-'));
  await writeFile(join(scratch, 'package.json'), JSON.stringify({ name: 'scratch', private: true, type: 'module' }));
  execFileSync('npm', ['install', '--no-audit', '--no-fund', '--prefer-offline', join(NPM, tarball)], { cwd: scratch, stdio: 'pipe' });
  await writeFile(join(scratch, 'index.html'), `<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,">
<script type="module" src="./node_modules/blastfield/blast-view.js"></script>
<blast-view id="w" pieces="20" backend="webgl" style="height:240px"></blast-view>`);
  srv = await serve(scratch);
  ctx = await launch();
});
after(async () => { await ctx?.close(); await srv?.close(); });

test('package.json points at the module, the types and the widget', async () => {
  const dir = join(scratch, 'node_modules', 'blastfield');
  const pkg = JSON.parse(await readFile(join(dir, 'package.json'), 'utf8'));
  assert.equal(pkg.name, 'blastfield');
  assert.match(pkg.version, /^\d+\.\d+\.\d+/);
  assert.equal(pkg.module, 'blastfield.js');
  assert.equal(pkg.types, 'blastfield.d.ts');
  assert.equal(pkg.license, 'MIT OR Apache-2.0');
  for (const f of ['blastfield.js', 'blastfield_bg.wasm', 'blastfield.d.ts', 'blast-view.js', 'README.md']) {
    assert.ok(pkg.files.includes(f), `files lacks ${f}`);
    await readFile(join(dir, f));
  }
  const dts = await readFile(join(dir, 'blastfield.d.ts'), 'utf8');
  assert.match(dts, /export class BlastView/);
  assert.match(dts, /detonate\(\): void/);
});

test('the installed widget renders and detonates in a page outside the repository', async () => {
  const p = await ctx.newPage();
  const problems = [];
  p.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  p.on('pageerror', (e) => problems.push(e.message));
  await p.goto(srv.url);
  await p.waitForFunction(() => document.getElementById('w').view?.stats().fragments >= 20, null, { timeout: 90_000 });
  await p.evaluate(() => document.getElementById('w').detonate());
  await p.waitForFunction(() => document.getElementById('w').view.stats().time > 0.1, null, { timeout: 60_000 });
  const s = await p.evaluate(() => document.getElementById('w').view.stats());
  assert.ok(s.moving + s.resting > 0, JSON.stringify(s));
  assert.deepEqual(problems, []);
  await p.close();
});
