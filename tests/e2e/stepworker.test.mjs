// The CPU solver in a worker (stepper.js, step-worker.js): on WebGL2 the page's thread runs no
// simulation step during a default blast, sees no long task, and draws the blast the page
// would have stepped itself; the same with the page cross-origin isolated (COOP/COEP); where
// no worker may run (a Content-Security-Policy without worker-src) the blast is stepped on
// the page's thread, and a worker that fails mid-blast hands the blast back to it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { access } from 'node:fs/promises';
import { serve } from './lib/server.mjs';
import { launch, widgetPage, decodePng, changedFraction } from './browser.mjs';

const ISOLATED = { 'cross-origin-opener-policy': 'same-origin', 'cross-origin-embedder-policy': 'require-corp' };
const NO_WORKERS = { 'content-security-policy': "worker-src 'none'" };
let ctx;
const servers = {};
before(async () => {
  await access('www/pkg/blastfield_bg.wasm').catch(() => { throw new Error('www/pkg is missing: run `make web` first'); });
  for (const [name, headers] of [['plain', {}], ['isolated', ISOLATED], ['noWorkers', NO_WORKERS]]) servers[name] = await serve('www', { headers });
  ctx = await launch();
});
after(async () => { await ctx?.close(); for (const s of Object.values(servers)) await s.close(); });

/** A default teapot blast on WebGL2 with a long-task observer on the page: the stats once
 *  half a second of simulated time has run, and the long tasks seen while it ran. */
async function blast(p) {
  return p.evaluate(async () => {
    const w = await makeWidget({ id: 'w', pieces: '86' });
    await frames(w, 10);
    const longTasks = [];
    const seen = new PerformanceObserver((list) => { for (const e of list.getEntries()) longTasks.push(Math.round(e.duration)); });
    seen.observe({ type: 'longtask' });
    w.detonate();
    await until(() => w.stats.time > 0.3, 30_000);
    await frames(w, 5);
    seen.disconnect();
    const during = w.stats;
    w.pause();
    await frames(w, 10);
    return { isolated: self.crossOriginIsolated, during, after: w.stats, longTasks };
  });
}

for (const name of ['plain', 'isolated']) {
  test(`webgl2 (${name}): a worker steps the default blast; the page runs no step and sees no long task`, async () => {
    const { p, problems } = await widgetPage(ctx, servers[name].url);
    const r = await blast(p);
    assert.equal(r.isolated, name === 'isolated');
    assert.equal(r.during.backend, 'webgl');
    assert.equal(r.during.solver, 'cpu');
    assert.equal(r.during.solverThread, 'worker');
    assert.equal(r.after.stepsHere, 0, 'the page thread took simulation steps');
    assert.ok(r.during.moving + r.during.resting > 20, `only ${r.during.moving} pieces moved`);
    assert.ok(r.during.stepMs > 0, 'the worker\'s step time is reported');
    assert.deepEqual(r.longTasks, [], `long tasks on the page during the blast: ${r.longTasks} ms`);
    // The observer does see a long task here: a 120 ms one made on purpose.
    const seen = await p.evaluate(() => new Promise((res) => {
      const o = new PerformanceObserver((list) => { o.disconnect(); res(list.getEntries().map((e) => e.duration)); });
      o.observe({ type: 'longtask' });
      setTimeout(() => { const t0 = performance.now(); while (performance.now() - t0 < 120); }, 0);
    }));
    assert.ok(seen.some((d) => d >= 100), `the observer saw ${seen}`);
    assert.deepEqual(problems, []);
  });
}

test('webgl2: the worker\'s blast is the one the page steps itself, and a lost worker hands it back', async () => {
  const { p, problems } = await widgetPage(ctx, servers.plain.url);
  const threads = await p.evaluate(async () => {
    const a = await makeWidget({ id: 'a', pieces: '40' });
    const b = await makeWidget({ id: 'b', pieces: '40' });
    await frames(a, 5);
    // b's worker goes away: the blast comes back to the page before it starts.
    b._stepper.worker.terminate();
    b._stepper._fail('terminated by the test');
    return [a.stats.solverThread, b.stats.solverThread];
  });
  const shot = async (id) => decodePng(await p.locator(`#${id}`).screenshot());
  const still = await shot('a');
  const r = await p.evaluate(async () => {
    const [a, b] = [document.getElementById('a'), document.getElementById('b')];
    // The same 60 steps on each, then the state once every reply is in.
    for (let i = 0; i < 60; i++) { a.step(); b.step(); }
    await until(() => a.stats.stateTime === a.stats.time);
    await frames(a, 3);
    await frames(b, 3);
    return { a: a.stats, b: b.stats };
  });
  assert.deepEqual(threads, ['worker', 'page']);
  assert.equal(r.a.time, r.b.time);
  assert.equal(r.a.stepsHere, 0);
  assert.equal(r.b.stepsHere, 60);
  assert.ok(r.a.moving + r.a.resting > 10, `only ${r.a.moving} pieces moved`);
  assert.equal(r.a.moving, r.b.moving);
  assert.equal(r.a.resting, r.b.resting);
  assert.equal(r.a.airborne, r.b.airborne);
  // And the same picture, a blast's: the worker's state is what the page draws.
  const [a, b] = [await shot('a'), await shot('b')];
  const moved = changedFraction(still, a);
  assert.ok(moved > 0.02, `the blast changed ${(moved * 100).toFixed(2)}% of the view`);
  const differ = changedFraction(a, b);
  assert.ok(differ < 0.005, `${(differ * 100).toFixed(2)}% of the worker's picture differs from the page's`);
  assert.deepEqual(problems.filter((m) => !/terminated by the test/.test(m)), []);
});

test('webgl2: where no worker may run (worker-src \'none\'), the page steps the blast', async () => {
  const { p, problems } = await widgetPage(ctx, servers.noWorkers.url);
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ id: 'w', pieces: '30' });
    w.detonate();
    await until(() => w.stats.time > 0.1, 30_000);
    await frames(w, 3);
    return w.stats;
  });
  assert.equal(r.solverThread, 'page');
  assert.ok(r.stepsHere > 0);
  assert.ok(r.moving + r.resting > 0);
  // The loading worker is refused too; what the page says about either is a warning.
  assert.ok(problems.every((m) => /worker/i.test(m)), problems.join('\n'));
});
