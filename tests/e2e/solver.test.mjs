// The GPU solver in headless Chromium (WebGPU on SwiftShader): the default on WebGPU, the
// same blast as the CPU's (picture and state), a switch mid-blast that keeps the time, the
// CPU on WebGL2 whatever is asked, and the page's control and stats.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import { useBrowser, decodePng, changedFraction, widgetPage, openPage } from './browser.mjs';

before(() => mkdir('target/artifacts', { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg-webgpu/blastfield_bg.wasm' });

test('webgpu: the blast runs in compute shaders by default and is the CPU solver\'s blast', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  const r = await p.evaluate(async () => {
    // topple=0: whether a piece at rest stands is a discrete test that the GPU's twin takes
    // apart from the CPU's now and then (tests/compute_sim.rs measures it); the pictures are
    // compared over the rest of the step.
    // The smoke hidden: the two solvers give it off alike but not the same (the GPU raises no
    // strike dust; tests/compute_particles.rs compares their laws), and the pieces are compared.
    const show = 'cracks ground flash';
    const gpu = await makeWidget({ id: 'gpu', backend: 'webgpu', pieces: '40', params: 'topple=0', show });
    const cpu = await makeWidget({ id: 'cpu', backend: 'webgpu', pieces: '40', solver: 'cpu', params: 'topple=0', show });
    const solvers = [gpu.stats.solver, cpu.stats.solver];
    // The same 45 steps on each (the GPU solver runs them at its next frame, in one go).
    for (let i = 0; i < 45; i++) { gpu.step(); cpu.step(); }
    await frames(gpu, 3);
    await frames(cpu, 3);
    // The GPU's state comes back once its clock stops (paused by step()).
    await until(() => gpu.stats.stateTime === gpu.stats.time);
    const [g, c] = [gpu.stats, cpu.stats];
    return { solvers, g, c };
  });
  assert.deepEqual(r.solvers, ['gpu', 'cpu']);
  assert.equal(r.g.time, r.c.time, 'the same simulated time');
  assert.ok(r.g.moving + r.g.resting > 0, 'nothing moved');
  assert.equal(r.g.moving, r.c.moving);
  assert.equal(r.g.resting, r.c.resting);
  const [a, b] = [await p.locator('#gpu').screenshot(), await p.locator('#cpu').screenshot()];
  await writeFile('target/artifacts/e2e-webgpu-gpu-solver.png', a);
  await writeFile('target/artifacts/e2e-webgpu-cpu-solver.png', b);
  const differ = changedFraction(decodePng(a), decodePng(b));
  assert.ok(differ < 0.005, `${(differ * 100).toFixed(2)}% of the GPU solver's picture differs from the CPU's`);
  assert.deepEqual(problems, []);
});

test('webgpu: the blast moves on screen with the GPU solver, and a switch to the CPU keeps its time', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  const shot = async () => decodePng(await p.locator('#w').screenshot());
  await p.evaluate(() => makeWidget({ id: 'w', backend: 'webgpu', pieces: '30' }));
  const still = await shot();
  const during = await p.evaluate(async () => {
    const w = document.getElementById('w');
    w.detonate();
    await until(() => w.stats.time > 0.15);
    w.pause();
    await until(() => w.stats.stateTime === w.stats.time);
    return w.stats;
  });
  assert.equal(during.solver, 'gpu');
  assert.ok(during.moving + during.resting > 0, 'the read-back shows nothing moved');
  const moved = changedFraction(still, await shot());
  assert.ok(moved > 0.02, `the blast changed ${(moved * 100).toFixed(2)}% of the view`);
  const switched = await p.evaluate(async () => {
    const w = document.getElementById('w');
    w.play();
    await until(() => w.stats.time > 0.3);
    // While it plays, its last read-back behind: the switch replays on the CPU up to the
    // GPU's step (and the steps asked for and not yet run).
    const t = w.stats.time;
    w.solver = 'cpu';
    const s = w.stats;
    await until(() => w.stats.time > s.time + 0.05);
    return { before: t, after: s.time, stateTime: s.stateTime, solver: s.solver, moving: s.moving + s.resting, later: w.stats.solver };
  });
  assert.equal(switched.solver, 'cpu');
  assert.ok(switched.after >= switched.before, `the switch went back from ${switched.before} s to ${switched.after} s`);
  assert.equal(switched.stateTime, switched.after, 'the CPU was not brought to the GPU\'s step');
  assert.ok(switched.moving > 0);
  assert.equal(switched.later, 'cpu');
  assert.deepEqual(problems, []);
});

test('webgl: the CPU steps the blast whatever the solver attribute says', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ id: 'w', backend: 'webgl', solver: 'gpu' });
    w.detonate();
    await until(() => w.stats.time > 0.05);
    let error = null;
    try { w.view.set_solver('quantum'); } catch (e) { error = e.message ?? String(e); }
    return { solver: w.stats.solver, error };
  });
  assert.equal(r.solver, 'cpu');
  assert.match(r.error, /solver `quantum`: use auto, cpu or gpu/);
  assert.deepEqual(problems, []);
});

test('the page shows the solver and its control switches it', async () => {
  const { p, problems } = await openPage(browser.ctx, `${browser.url}index.html?backend=webgpu`);
  await p.waitForFunction(() => window.blastfield?.stats?.solver, null, { timeout: 60_000 });
  assert.equal(await p.evaluate(() => window.blastfield.stats.solver), 'gpu');
  assert.match(await p.locator('#stats').innerText(), /solver\s+GPU \(compute shaders\)/);
  await p.selectOption('#solver', 'cpu');
  await p.waitForFunction(() => window.blastfield.stats.solver === 'cpu', null, { timeout: 20_000 });
  assert.match(await p.locator('#stats').innerText(), /solver\s+CPU/);
  assert.match(p.url(), /solver=cpu/);
  assert.deepEqual(problems, []);
});

test('webgpu: a device lost before its state came back resumes the same blast as the CPU solver\'s', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  const r = await p.evaluate(async () => {
    customElements.get('blast-view').gpuRetryMs = 3_600_000;
    // topple=0: whether a piece at rest stands is a discrete test that the GPU's twin takes
    // apart from the CPU's now and then (tests/compute_sim.rs measures it); the pictures are
    // compared over the rest of the step.
    // The smoke hidden: the two solvers give it off alike but not the same (the GPU raises no
    // strike dust; tests/compute_particles.rs compares their laws), and the pieces are compared.
    const show = 'cracks ground flash';
    const gpu = await makeWidget({ id: 'gpu', backend: 'webgpu', pieces: '40', params: 'topple=0', show });
    const cpu = await makeWidget({ id: 'cpu', backend: 'webgpu', pieces: '40', solver: 'cpu', params: 'topple=0', show });
    for (let i = 0; i < 25; i++) { gpu.step(); cpu.step(); }
    await frames(gpu, 1); // the GPU ran them; its read-back has just been asked for
    const asOf = gpu.stats.stateTime;
    const lost = await loseGpu(gpu); // the CPU replays from the last read-back
    for (let i = 0; i < 20; i++) { gpu.step(); cpu.step(); }
    await frames(gpu, 3);
    await frames(cpu, 3);
    await until(() => gpu.stats.stateTime === gpu.stats.time);
    return { asOf, events: lost.events.map((e) => e[0]), g: gpu.stats, c: cpu.stats };
  });
  assert.deepEqual(r.events, ['gpu-lost', 'gpu-restored']);
  assert.ok(r.asOf < 0.25, `the state had come back before the loss (${r.asOf} s): nothing was replayed`);
  assert.equal(r.g.solver, 'gpu');
  assert.equal(r.g.time, r.c.time);
  assert.equal(r.g.moving, r.c.moving);
  assert.equal(r.g.resting, r.c.resting);
  const [a, b] = [await p.locator('#gpu').screenshot(), await p.locator('#cpu').screenshot()];
  await writeFile('target/artifacts/e2e-webgpu-gpu-solver-after-loss.png', a);
  const differ = changedFraction(decodePng(a), decodePng(b));
  assert.ok(differ < 0.005, `${(differ * 100).toFixed(2)}% of the resumed GPU blast differs from the CPU's`);
  assert.deepEqual(problems, []);
});
