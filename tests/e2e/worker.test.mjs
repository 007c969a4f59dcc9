// Loading and cutting off the main thread, in headless Chromium: a million-triangle model is
// parsed and cut in the loading worker while the old scene keeps drawing, with a progress bar;
// Cancel (and a failed load) leave the old scene untouched; a re-cut works after the worker was
// restarted (it is sent the model); where no worker can run, the same actions run in place.
// A bake is made there too, from the scene the view packs, while the view keeps drawing: the
// same bytes as `blastfield bake` of the same cut (the CLI from BLASTFIELD_BIN, else
// $CARGO_TARGET_DIR/release/blastfield).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile, mkdtemp, rm } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { execFileSync } from 'node:child_process';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { useBrowser, widgetPage, defineFromModule } from './browser.mjs';

const browser = useBrowser('www', { built: 'www/pkg-core/blastfield_bg.wasm' });

/** The widget page, with gridGlb(n) (lib/grid-glb.mjs: an n × n vertex grid, 2 (n − 1)²
 *  triangles, as a .glb) and watch(w) (long tasks, frames and progress events from now on). */
async function page() {
  const out = await widgetPage(browser.ctx, browser.url);
  await defineFromModule(out.p, 'grid-glb.mjs', 'gridGlb');
  await out.p.evaluate(() => {
    window.watch = (w) => {
      const seen = { tasks: [], frames: 0, progress: [], barShown: false, barText: '' };
      const obs = new PerformanceObserver((list) => { for (const e of list.getEntries()) seen.tasks.push([e.startTime, Math.round(e.duration)]); });
      obs.observe({ type: 'longtask' });
      const frame = () => { seen.frames++; };
      const bar = w.shadowRoot.querySelector('[part=progress]');
      const progress = (e) => { seen.progress.push(e.detail.fraction); };
      // The bar is watched for itself: a progress event can come before the bar shows.
      const shown = new MutationObserver(() => { if (!bar.hidden) { seen.barShown = true; seen.barText = bar.textContent; } });
      shown.observe(bar, { attributes: true, attributeFilter: ['hidden'] });
      w.addEventListener('frame', frame);
      w.addEventListener('progress', progress);
      seen.stop = () => { obs.disconnect(); shown.disconnect(); w.removeEventListener('frame', frame); w.removeEventListener('progress', progress); };
      return seen;
    };
  });
  return out;
}

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: a million-triangle model loads and cuts in the worker while the old scene keeps drawing`, async () => {
    const { p, problems } = await page();
    const r = await p.evaluate(async (backend) => {
      const w = await makeWidget({ id: 'w', backend, pieces: '86' });
      const glb = gridGlb(708);
      w.detonate(); // the old scene moves while the new one is made
      await frames(w, 3);
      const seen = watch(w);
      const t0 = performance.now();
      const info = await w.load(glb); // resolves once the model is uploaded, before it is drawn
      const t1 = performance.now();
      await new Promise((res) => setTimeout(res, 100)); // the observer's last entries
      seen.stop();
      // Then SwiftShader draws a million triangles in software, which holds the page for the
      // GPU process: not the load's work, so only tasks begun before the load resolved count.
      await frames(w, 3);
      return {
        ms: t1 - t0, info, tasks: seen.tasks.filter(([at]) => at < t1).map(([, d]) => d), frames: seen.frames, progress: seen.progress, barShown: seen.barShown, barText: seen.barText,
        barAfter: w.shadowRoot.querySelector('[part=progress]').hidden, drawn: w.stats.fragments, worker: customElements.get('blast-view').workerMemoryBytes,
      };
    }, backend);
    console.log(`${backend}: load ${Math.round(r.ms)} ms, ${r.frames} frames during it, long tasks ${JSON.stringify(r.tasks)}, ${r.progress.length} progress events, worker memory ${(r.worker / 2 ** 20).toFixed(1)} MiB`);
    assert.equal(r.info.triangles, 2 * 707 * 707);
    assert.ok(r.info.fragments >= 40, `fragments ${r.info.fragments}`);
    assert.equal(r.drawn, r.info.fragments);
    assert.ok(r.worker > 0, 'the worker reported its memory');
    // The cut ran elsewhere: progress came, the bar showed it, and the old scene kept drawing.
    assert.ok(r.progress.length >= 5, `progress events ${r.progress.length}`);
    assert.ok(r.progress.every((f, i) => f >= 0 && f <= 1 && (i === 0 || f >= r.progress[i - 1])), `progress ${r.progress}`);
    assert.equal(r.progress.at(-1), 1);
    assert.ok(r.barShown && /\d+ %/.test(r.barText), `the progress bar: ${r.barText}`);
    assert.equal(r.barAfter, true, 'the bar hides once the model is in');
    assert.ok(r.frames >= 10, `only ${r.frames} frames drawn while the model loaded`);
    // No freeze (it was one 2.3 s task): every task of the page's thread stays short. The
    // 50 ms target is the benchmark's worker_load_1m_tris_longest_task_ms (BENCHMARKS.md): on
    // this machine one task, the check of the fragments, takes 50–70 ms.
    assert.deepEqual(r.tasks.filter((d) => d > 250), [], `main-thread tasks while the model loaded: ${r.tasks}`);
    assert.deepEqual(problems, []);
  });
}

test('Cancel, a newer load and a failed load leave the scene as it was; a re-cut after the worker was restarted sends it the model', async () => {
  const { p, problems } = await page();
  const r = await p.evaluate(async () => {
    const out = {};
    const w = await makeWidget({ id: 'w', pieces: '20' });
    const events = [];
    w.addEventListener('cancel', (e) => events.push(['cancel', e.detail.message]));
    w.addEventListener('error', (e) => events.push(['error', e.detail.message]));
    const before = w.modelInfo;
    const glb = gridGlb(708);
    // Cancel (the button in the progress bar) while the worker cuts.
    const loading = w.load(glb);
    const bar = w.shadowRoot.querySelector('[part=progress]');
    // Watched by a MutationObserver: polling each frame could miss it on a machine whose
    // few cores the worker and the GPU process keep busy.
    await within(new Promise((res) => {
      const obs = new MutationObserver(() => { if (!bar.hidden) { obs.disconnect(); res(); } });
      obs.observe(bar, { attributes: true, attributeFilter: ['hidden'] });
    }), 60_000, 'the progress bar');
    out.barText = bar.textContent;
    w.shadowRoot.querySelector('[part=cancel]').click();
    out.cancelled = await loading.then(() => null, (e) => [e.name, e.message]);
    out.same = JSON.stringify(w.modelInfo) === JSON.stringify(before);
    out.barAfter = bar.hidden;
    w.detonate();
    const t0 = w.stats.time;
    await frames(w, 5);
    out.running = w.stats.time > t0;
    w.reset();
    // The worker that was cutting was ended: the re-cut goes to a fresh one, which is sent the
    // model it does not hold.
    const recut = await w.recut({ pieces: 30, seed: 2 });
    out.recut = [recut.fragments, recut.name, w.stats.fragments];
    // A newer load supersedes one still running.
    const first = w.load(glb);
    const second = w.load(null);
    out.superseded = await first.then(() => null, (e) => [e.name, e.message]);
    out.second = (await second).name;
    // A file the loader rejects: the error, and the scene as it was.
    const shown = w.modelInfo;
    out.bad = await w.load(new Uint8Array([1, 2, 3, 4, 5, 6, 7, 8])).then(() => null, (e) => e.message);
    out.sameAfterBad = JSON.stringify(w.modelInfo) === JSON.stringify(shown);
    out.events = events;
    return out;
  });
  assert.match(r.barText, /Loading… \d+ %Cancel/);
  assert.deepEqual(r.cancelled, ['AbortError', 'the load was cancelled']);
  assert.equal(r.same, true, 'the cancelled load changed the scene');
  assert.equal(r.barAfter, true);
  assert.equal(r.running, true, 'the old scene no longer runs');
  assert.ok(r.recut[0] >= 30 && r.recut[0] < 60, `re-cut into ${r.recut[0]}`);
  assert.equal(r.recut[2], r.recut[0]);
  assert.deepEqual(r.superseded, ['AbortError', 'superseded by a newer load']);
  assert.equal(r.second, 'Utah teapot (built in)');
  assert.match(r.bad, /glTF|glb|magic|JSON/i);
  assert.equal(r.sameAfterBad, true);
  // A cancel is no error; the bad file is one.
  assert.deepEqual(r.events.map(([k]) => k), ['cancel', 'cancel', 'error']);
  assert.deepEqual(problems, []);
});

test('a new shell thickness is cut in the worker: the slider\'s last value wins, a parameter set meanwhile stays, a bad value throws at once', async () => {
  const { p, problems } = await page();
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ id: 'w', pieces: '30' });
    const loads = [], progress = [];
    w.addEventListener('load', (e) => loads.push(e.detail.fragments));
    w.addEventListener('progress', (e) => progress.push(e.detail.action));
    const loaded = new Promise((res) => w.addEventListener('load', res, { once: true }));
    const before = w.params.thickness;
    // A slider dragged through three values in one task, then another parameter.
    for (const t of [0.006, 0.008, 0.011]) w.params = { thickness: t };
    w.params = { u: 90 };
    const meanwhile = { thickness: w.params.thickness, u: w.params.u };
    await loaded;
    await frames(w, 2);
    let bad = null;
    try { w.params = { thickness: -1 }; } catch (e) { bad = e.message; }
    // A cancelled thickness leaves the view's value, and the attribute says so.
    const held = w.params.thickness;
    const cancelled = new Promise((res) => w.addEventListener('cancel', res, { once: true }));
    w.params = { thickness: 0.017 };
    w.cancelLoad();
    await cancelled;
    const afterCancel = [w.params.thickness === held, w.getAttribute('params')];
    // The attribute's thickness at the start is cut before `ready`.
    const started = await makeWidget({ id: 'v', params: 'thickness=0.013' });
    const atReady = started.params.thickness;
    return { before, meanwhile, after: w.params, loads, progress, bad, fragments: w.stats.fragments, attr: w.getAttribute('params'), atReady, afterCancel };
  });
  assert.ok(Math.abs(r.atReady - 0.013) < 1e-7, `thickness at ready ${r.atReady}`);
  assert.equal(r.afterCancel[0], true, 'a cancelled thickness was applied');
  assert.match(r.afterCancel[1], /thickness=0\.011/, `the attribute after the cancel: ${r.afterCancel[1]}`);
  assert.equal(r.meanwhile.thickness, r.before, 'the thickness changed before its cut arrived');
  assert.equal(r.meanwhile.u, 90, 'a parameter that does not re-cut applies at once');
  assert.ok(Math.abs(r.after.thickness - 0.011) < 1e-7, `thickness ${r.after.thickness}`);
  assert.equal(r.after.u, 90, 'the cut put back a parameter set while it ran');
  assert.equal(r.loads.length, 1, `one cut for the three values: ${r.loads}`);
  assert.ok(r.progress.length > 0 && r.progress.every((a) => a === 'param'), `progress ${r.progress}`);
  assert.ok(r.fragments >= 30);
  assert.match(r.bad ?? '', /thickness/);
  assert.match(r.attr, /thickness=0\.011/);
  assert.deepEqual(problems, []);
});

test('where no worker can run, loads, re-cuts and unit changes run in place', async () => {
  await browser.ctx.route('**/cut-worker.js', (route) => route.fulfill({ status: 404, body: 'not here' }));
  try {
    const { p } = await page();
    const r = await p.evaluate(async () => {
      const w = await makeWidget({ id: 'w', pieces: '20' });
      const recut = await w.recut({ pieces: 25 });
      const loaded = await w.load(gridGlb(40));
      const units = new Promise((res) => w.addEventListener('load', (e) => res(e.detail), { once: true }));
      w.units = 'cm';
      const inCm = await units;
      const thick = new Promise((res) => w.addEventListener('load', res, { once: true }));
      w.params = { thickness: 0.009 };
      await thick;
      return { recut: recut.fragments, loaded: [loaded.triangles, loaded.fragments], cm: [w.stats.units, inCm.diagonal < loaded.diagonal], thickness: w.params.thickness, worker: customElements.get('blast-view').workerMemoryBytes };
    });
    assert.ok(Math.abs(r.thickness - 0.009) < 1e-7, `thickness ${r.thickness}`);
    assert.ok(r.recut >= 25, `re-cut into ${r.recut}`);
    assert.deepEqual(r.loaded, [2 * 39 * 39, r.loaded[1]]);
    assert.ok(r.loaded[1] >= 10);
    assert.deepEqual(r.cm, ['cm', true]);
    assert.equal(r.worker, 0, 'a worker ran');
  } finally {
    await browser.ctx.unroute('**/cut-worker.js');
  }
});

const bin = process.env.BLASTFIELD_BIN || join(process.env.CARGO_TARGET_DIR || 'target', 'release', 'blastfield');

/** `blastfield bake teapot` of `pieces` / `seed`, `seconds` at `fps`: its bytes. */
async function cliBake(pieces, seed, seconds, fps) {
  assert.ok(existsSync(bin), `no blastfield binary at ${bin} (cargo build --release, or set BLASTFIELD_BIN)`);
  const dir = await mkdtemp(join(tmpdir(), 'blastfield-bake-'));
  try {
    const out = join(dir, 'blast.glb');
    execFileSync(bin, ['bake', 'teapot', '--pieces', String(pieces), '--seed', String(seed), '--seconds', String(seconds), '--fps', String(fps), '--out', out], { stdio: ['ignore', 'ignore', 'inherit'] });
    return [...await readFile(out)];
  } finally {
    await rm(dir, { recursive: true, force: true });
  }
}

/** Bakes the teapot cut into 24 pieces with seed 5 (seconds at fps) in a widget whose blast
 *  runs meanwhile, watching the page's long tasks; then asks for a bake out of range. */
async function widgetBake(p, backend, seconds, fps) {
  return p.evaluate(async ({ backend, seconds, fps }) => {
    const w = await makeWidget({ id: 'w', backend, pieces: '24', seed: '5' });
    w.detonate();
    await frames(w, 3);
    const seen = watch(w);
    const t0 = w.stats.time;
    const since = performance.now();
    const blob = await w.bake(seconds, fps);
    const until = performance.now();
    await new Promise((res) => setTimeout(res, 100)); // the observer's last entries
    seen.stop();
    await frames(w, 2);
    const bad = await w.bake(-1, 30).then(() => 'baked', (e) => e.message);
    return {
      bytes: [...new Uint8Array(await blob.arrayBuffer())], ms: until - since, frames: seen.frames,
      tasks: seen.tasks.filter(([at]) => at >= since && at < until).map(([, d]) => d),
      ran: w.stats.time > t0, detonated: w.stats.detonated, bad, worker: customElements.get('blast-view').workerMemoryBytes,
    };
  }, { backend, seconds, fps });
}

/** Whether two byte arrays are equal. */
const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: a bake is made in the loading worker while the view keeps drawing, byte for byte the CLI's`, async () => {
    const { p, problems } = await page();
    const r = await widgetBake(p, backend, 3, 30);
    const cli = await cliBake(24, 5, 3, 30);
    console.log(`${backend}: bake of 3 s at 30 fps in ${Math.round(r.ms)} ms, ${r.frames} frames meanwhile, long tasks ${JSON.stringify(r.tasks)}, ${r.bytes.length} bytes`);
    assert.equal(r.bytes.length, cli.length, 'the bake\'s size');
    assert.ok(same(r.bytes, cli), 'the bake differs from the CLI\'s');
    // Baked in the page's thread it was one task as long as the bake; each task stays short.
    assert.deepEqual(r.tasks.filter((d) => d > 250), [], `main-thread tasks while baking: ${r.tasks}`);
    assert.ok(r.ran && r.detonated, 'the view\'s blast stopped or was reset by the bake');
    assert.match(r.bad, /seconds|duration|-1/i);
    assert.ok(r.worker > 0, 'no worker ran');
    assert.deepEqual(problems, []);
  });
}

test('where no worker can run, a bake is made on the page\'s thread by the core build', async () => {
  await browser.ctx.route('**/cut-worker.js', (route) => route.fulfill({ status: 404, body: 'not here' }));
  try {
    const { p } = await page();
    const r = await widgetBake(p, 'webgl', 3, 30);
    const cli = await cliBake(24, 5, 3, 30);
    console.log(`on the page's thread: bake in ${Math.round(r.ms)} ms, long tasks ${JSON.stringify(r.tasks)}`);
    assert.ok(same(r.bytes, cli), 'the bake differs from the CLI\'s');
    assert.equal(r.worker, 0, 'a worker ran');
  } finally {
    await browser.ctx.unroute('**/cut-worker.js');
  }
});
