// End-to-end tests of the demo page in headless Chromium, on both backends. Screenshots go to
// target/artifacts/. Requires the built page (`make web`); `make test` builds it first.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import { useBrowser, decodePng, changedFraction, octahedronGlb } from './browser.mjs';

const ART = 'target/artifacts';
before(() => mkdir(ART, { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

async function open(backend, query = '') {
  const page = await browser.ctx.newPage();
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await page.goto(`${browser.url}?backend=${backend}${query}`);
  await page.waitForFunction(() => window.blastfield.ready || !document.getElementById('error').hidden, null, { timeout: 90_000 });
  const error = await page.locator('#error').textContent();
  assert.equal(await page.locator('#error').isHidden(), true, `the page shows an error: ${error}`);
  return { page, problems };
}

const shot = async (page, name) => {
  const png = await page.locator('#view').screenshot();
  await writeFile(`${ART}/e2e-${name}.png`, png);
  return decodePng(png);
};
const frames = (page) => page.evaluate(() => window.blastfield.frames);
// The counts describe `stateTime` (with the GPU solver, its last read-back): tests that check
// them wait on it.
const stats = (page) => page.evaluate(() => window.blastfield.view.stats());

// The wasm each page fetched, by path.
const fetchedWasm = (page) => page.evaluate(() => performance.getEntriesByType('resource')
  .map((e) => new URL(e.name).pathname).filter((p) => p.endsWith('.wasm')));

test('auto draws with the WebGPU-only build and never fetches the WebGL2 one; ?backend=webgl fetches only the fallback', async () => {
  for (const [backend, drawn, wasm] of [['auto', 'webgpu', '/pkg-webgpu/blastfield_bg.wasm'], ['webgl', 'webgl', '/pkg/blastfield_bg.wasm']]) {
    const { page, problems } = await open(backend);
    assert.equal((await stats(page)).backend, drawn);
    await page.click('#detonate');
    await page.waitForFunction(() => window.blastfield.view.stats().stateTime > 0.05, null, { timeout: 60_000 });
    assert.deepEqual(await fetchedWasm(page), [wasm], backend);
    // The widget's performance marks, in order, name the backend drawn with.
    const marks = await page.evaluate(() => performance.getEntriesByType('mark')
      .filter((m) => m.name.startsWith('blast-view:')).map((m) => [m.name, m.detail.backend]));
    // The teapot is drawn whole first, and ready once its cut is in.
    assert.deepEqual(marks, ['wasm', 'context', 'model', 'first-frame', 'ready'].map((k) => [`blast-view:${k}`, drawn]), backend);
    assert.deepEqual(problems, []);
    await page.close();
  }
});

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: teapot loads, reports its backend, and detonation moves fragments`, async () => {
    const { page, problems } = await open(backend);
    const s0 = await stats(page);
    assert.equal(s0.backend, backend);
    assert.match(await page.locator('#status').textContent(), new RegExp(backend, 'i'));
    assert.ok(s0.fragments >= 86, `fragments ${s0.fragments}`);
    assert.equal(s0.moving, 0);
    await page.waitForTimeout(300);
    const beforeImg = await shot(page, `${backend}-before`);
    await page.click('#detonate');
    // At least 1 s of wall time, and enough simulated time even on a slow software rasteriser.
    await page.waitForTimeout(1000);
    await page.waitForFunction(() => window.blastfield.view.stats().stateTime > 0.25, null, { timeout: 60_000 });
    const afterImg = await shot(page, `${backend}-after`);
    const s1 = await stats(page);
    assert.ok(s1.moving + s1.resting > 0.5 * s1.fragments, `moving ${s1.moving}, resting ${s1.resting}`);
    assert.ok(s1.time > 0.2, `simulated time ${s1.time}`);
    const changed = changedFraction(beforeImg, afterImg);
    assert.ok(changed > 0.01, `only ${(changed * 100).toFixed(2)}% of the canvas changed`);
    assert.deepEqual(problems, []);
    await page.close();
  });

  test(`${backend}: a .glb from the file input loads; a corrupt file shows an error and the scene keeps running`, async () => {
    const { page, problems } = await open(backend);
    await page.setInputFiles('#file', { name: 'octahedron.glb', mimeType: 'model/gltf-binary', buffer: octahedronGlb() });
    await page.waitForFunction(() => window.blastfield.model?.name === 'octahedron.glb', null, { timeout: 60_000 });
    const info = await page.evaluate(() => window.blastfield.model);
    assert.equal(info.triangles, 8);
    assert.ok(info.fragments >= 8, `fragments ${info.fragments}`);
    assert.equal(await page.locator('#error').isHidden(), true);
    await shot(page, `${backend}-glb`);

    const text = await page.locator('#model-info').textContent();
    await page.setInputFiles('#file', { name: 'broken.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from('glTF\x02\x00\x00\x00garbage, not a model') });
    await page.waitForSelector('#error:not([hidden])', { timeout: 30_000 });
    const msg = await page.locator('#error').textContent();
    assert.match(msg, /broken\.glb/);
    assert.equal(await page.locator('#model-info').textContent(), text, 'the previous model stays');
    const f0 = await frames(page);
    await page.waitForTimeout(500);
    assert.ok((await frames(page)) > f0, 'the render loop stopped after the bad file');
    await shot(page, `${backend}-corrupt`);
    assert.deepEqual(problems, []);
    await page.close();
  });
}

test('an invalid parameter shows the validation message and is not applied', async () => {
  const { page, problems } = await open('webgl');
  const input = page.locator('#p-tau');
  await input.fill('-1');
  await input.dispatchEvent('change');
  const msg = await page.locator('#p-tau ~ .msg').textContent();
  assert.match(msg, /tau/);
  assert.ok(Math.abs((await page.evaluate(() => window.blastfield.view.param('tau'))) - 0.01) < 1e-7, 'tau unchanged');
  await input.fill('0.005');
  await input.dispatchEvent('change');
  assert.equal(await page.locator('#p-tau ~ .msg').textContent(), '');
  assert.ok(Math.abs((await page.evaluate(() => window.blastfield.view.param('tau'))) - 0.005) < 1e-7);
  assert.match(page.url(), /p\.tau=0\.005/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('?autoplay=1 detonates by itself and the URL state is applied', async () => {
  const { page, problems } = await open('webgl', '&autoplay=1&pieces=40&seed=7');
  await page.waitForFunction(() => window.blastfield.view.stats().stateTime > 0.05, null, { timeout: 60_000 });
  const s = await stats(page);
  assert.equal(s.detonated, true);
  assert.ok(s.fragments >= 40 && s.fragments < 86, `fragments ${s.fragments}`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('Download .glb bakes the current blast into a binary glTF', async () => {
  const { page, problems } = await open('webgl', '&pieces=20');
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 120_000 }), page.click('#bake')]);
  assert.equal(download.suggestedFilename(), 'blast.glb');
  const path = await download.path();
  const bytes = await (await import('node:fs/promises')).readFile(path);
  assert.equal(bytes.toString('ascii', 0, 4), 'glTF');
  assert.equal(bytes.readUInt32LE(8), bytes.length, 'the GLB header length matches the file');
  assert.deepEqual(problems, []);
  await page.close();
});

test('a 1 cm model plays in slow motion at the teapot\'s pace, real time is one click away, and units rescale it', async () => {
  const { page, problems } = await open('webgl');
  // An octahedron 1 cm across: its blast takes √(L / L_ref) of the teapot's time.
  await page.setInputFiles('#file', { name: 'tiny.glb', mimeType: 'model/gltf-binary', buffer: octahedronGlb(0.025) });
  await page.waitForFunction(() => window.blastfield.model?.name === 'tiny.glb', null, { timeout: 60_000 });
  const s = await stats(page);
  assert.ok(s.diagonal > 0.009 && s.diagonal < 0.02, `diagonal ${s.diagonal}`);
  assert.ok(Math.abs(s.modelTimeScale - Math.sqrt(s.diagonal / 0.41024327)) < 1e-3, `time scale ${s.modelTimeScale}`);
  assert.ok(Math.abs(s.timeScale - s.modelTimeScale) < 1e-6, 'plays at the model time scale');
  const label = await page.locator('#time-scale-out').textContent();
  const factor = Number(label.match(/slow motion × ([\d.]+)/)?.[1]);
  assert.ok(Math.abs(factor - 1 / s.modelTimeScale) < 0.05 * factor, `label "${label}"`);
  // The effective values are shown next to the teapot-size ones: tau here is √λ × 10 ms.
  const tauShown = await page.locator('#e-tau').textContent();
  assert.match(tauShown, /→ 0\.00[0-9]+ s/);
  // Detonating moves it at this pace: no NaN, pieces fly.
  await page.click('#detonate');
  await page.waitForFunction(() => window.blastfield.view.stats().stateTime > 0.05, null, { timeout: 60_000 });
  const s1 = await stats(page);
  assert.ok(s1.moving + s1.resting > 0, 'the tiny model did not react');
  await page.check('#real-time');
  assert.equal((await stats(page)).timeScale, 1);
  assert.equal(await page.locator('#time-scale-out').textContent(), 'real time');
  assert.match(page.url(), /realtime=1/);
  // Declared in millimetres it is a thousandth of the size.
  await page.selectOption('#units', 'mm');
  await page.waitForFunction(() => window.blastfield.view.stats().units === 'mm', null, { timeout: 60_000 });
  const s2 = await stats(page);
  assert.ok(Math.abs(s2.diagonal - s.diagonal / 1000) < 1e-3 * s.diagonal, `mm diagonal ${s2.diagonal}`);
  // The re-cut runs in the loading worker; the URL follows once it is drawn.
  await page.waitForURL(/units=mm/, { timeout: 60_000 });
  // Absolute mode keeps the blast: the values shown become the effective SI ones.
  const tauRel = await page.evaluate(() => window.blastfield.view.effective_param('tau'));
  await page.selectOption('#mode', 'absolute');
  const tauAbs = await page.evaluate(() => window.blastfield.view.param('tau'));
  assert.ok(Math.abs(tauAbs - tauRel) < 1e-6 * Math.max(1, tauRel), `${tauAbs} vs ${tauRel}`);
  assert.match(page.url(), /mode=absolute/);
  assert.equal(await page.locator('#error').isHidden(), true, await page.locator('#error').textContent());
  assert.deepEqual(problems, []);
  await page.close();
});

test('a panic shows its message with a Restart button; the view is rebuilt with the panel\'s settings and goes on', async () => {
  const { page, problems } = await open('webgl', '&pieces=40&seed=7');
  await page.evaluate(() => customElements.get('blast-view').selfTestPanic('page panic 7'));
  await page.waitForSelector('#crash:not([hidden])', { timeout: 30_000 });
  assert.match(await page.locator('#crash-text').textContent(), /page panic 7/);
  const s = await stats(page);
  assert.ok(s.fragments >= 40 && s.fragments < 86, `rebuilt with ${s.fragments} fragments`);
  await page.click('#restart');
  await page.waitForSelector('#crash', { state: 'hidden', timeout: 60_000 });
  await page.click('#detonate');
  await page.waitForFunction(() => window.blastfield.view.stats().stateTime > 0.1, null, { timeout: 60_000 });
  assert.ok((await stats(page)).moving > 0);
  assert.equal(await page.locator('#error').isHidden(), true, await page.locator('#error').textContent());
  // The panic hook's own report is the only console error.
  assert.deepEqual(problems.filter((x) => !/blastfield panicked: .*page panic 7/s.test(x)), []);
  await page.close();
});
