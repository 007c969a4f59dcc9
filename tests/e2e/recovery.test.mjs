// Recovery in headless Chromium: a lost GPU context (WebGL: WEBGL_lose_context; WebGPU: the
// device destroyed as a driver reset would) is rebuilt and the same simulation goes on (how
// fast: the benchmark's gpu_restore_ms_*); a device that cannot be had is said in words and tried again on the user's next action;
// a panic fires `error` on every widget and rebuilds them all on a fresh module instance.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import { useBrowser, decodePng, changedFraction, octahedronGlb, widgetPage } from './browser.mjs';

before(() => mkdir('target/artifacts', { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

/** The widget page with its helpers (lib/in-page.mjs); only the user's click or the browser's
 *  restoration can rebuild a lost context in these tests: the retry timer is pushed out of
 *  reach, so that what is checked is the path taken, not how fast this machine is. (How long a
 *  restoration takes is the benchmark's `gpu_restore_ms_*`.) */
async function bare() {
  const page = await widgetPage(browser.ctx, browser.url);
  await page.p.evaluate(() => { customElements.get('blast-view').gpuRetryMs = 3_600_000; });
  return page;
}

/** Fraction of pixels that are not the page's background (#15171b). */
function litFraction(img) {
  let n = 0;
  for (let i = 0; i < img.data.length; i += 4) {
    if (Math.abs(img.data[i] - 0x15) + Math.abs(img.data[i + 1] - 0x17) + Math.abs(img.data[i + 2] - 0x1b) > 30) n++;
  }
  return n / (img.width * img.height);
}

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: a lost GPU context is rebuilt and the same simulation goes on`, async () => {
    const { p, problems } = await bare();
    const before = await p.evaluate(async (backend) => {
      // The GPU solver's smoke lives on the GPU only (its checkpoints carry the fragments and
      // fields): a lost device loses it, and the restored view gives off smoke from then on.
      // The CPU solver's (WebGL2) comes back with the view.
      const show = backend === 'webgpu' ? 'cracks ground flash' : 'cracks ground flash smoke';
      const w = await makeWidget({ id: 'w', backend, pieces: '20', show });
      w.detonate();
      await until(() => w.stats.time > 0.05);
      w.pause();
      w.view.orbit(40, 10); // a camera of its own, to be kept too
      await frames(w, 4);
      // With the GPU solver (WebGPU) the counts are those of its last read-back.
      await until(() => w.stats.stateTime === w.stats.time);
      const s = w.stats;
      return { backend: s.backend, time: s.time, fragments: s.fragments, moving: s.moving, point: w.blastPoint, paused: w.paused };
    }, backend);
    assert.equal(before.backend, backend);
    const w = p.locator('#w');
    const shot0 = decodePng(await w.screenshot());
    const r = await p.evaluate(async () => {
      const w = document.getElementById('w');
      const out = await loseGpu(w);
      await frames(w, 5);
      const s = w.stats;
      return { ...out, time: s.time, fragments: s.fragments, moving: s.moving, point: w.blastPoint, paused: w.paused, lost: w.view.gpu_lost() };
    });
    assert.deepEqual(r.events[0], ['gpu-lost', backend, false, 'GPU context lost — restoring…']);
    assert.deepEqual(r.events[1], ['gpu-restored', backend]);
    if (backend === 'webgl') assert.equal(r.whileLost, true);
    assert.equal(r.noticeAfter, true, 'the notice stays after the recovery');
    assert.equal(r.lost, false);
    assert.equal(r.time, before.time, 'the simulated time changed');
    assert.equal(r.fragments, before.fragments);
    assert.equal(r.moving, before.moving);
    assert.deepEqual(r.point, before.point);
    assert.equal(r.paused, true);
    const png = await w.screenshot();
    await writeFile(`target/artifacts/e2e-${backend}-restored.png`, png);
    const shot1 = decodePng(png);
    assert.ok(litFraction(shot1) > 0.5, `the canvas is not drawn again: ${(litFraction(shot1) * 100).toFixed(1)}% lit`);
    const changed = changedFraction(shot0, shot1);
    assert.ok(changed < 0.01, `${(changed * 100).toFixed(2)}% of the view differs from before the loss`);
    // It goes on: playing again moves the time forward.
    const after = await p.evaluate(async () => {
      const w = document.getElementById('w');
      const t = w.stats.time;
      w.play();
      await until(() => w.stats.time > t);
      return w.stats.time > t;
    });
    assert.equal(after, true);
    assert.deepEqual(problems, []);
    await p.close();
  });
}

test('webgpu: when no device can be had the notice says so, and the next click tries again', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ id: 'w', backend: 'webgpu', pieces: '20' });
    const notice = w.shadowRoot.querySelector('[part=notice]');
    const gpu = navigator.gpu, request = gpu.requestAdapter;
    gpu.requestAdapter = async () => null; // as a browser that has no adapter left
    const t = w.stats.time;
    w.view.lose_gpu_for_test();
    await until(() => /No GPU context could be had/.test(notice.textContent));
    const out = { text: notice.textContent, shown: !notice.hidden, lost: w.view.gpu_lost() };
    gpu.requestAdapter = request;
    const restored = new Promise((res) => w.addEventListener('gpu-restored', res, { once: true }));
    w.shadowRoot.querySelector('canvas').dispatchEvent(new PointerEvent('pointerdown', { bubbles: true, composed: true, pointerId: 1 }));
    w.shadowRoot.querySelector('canvas').dispatchEvent(new PointerEvent('pointerup', { bubbles: true, composed: true, pointerId: 1 }));
    await within(restored, 60_000, 'gpu-restored after the click');
    out.after = { hidden: notice.hidden, lost: w.view.gpu_lost(), time: w.stats.time === t };
    return out;
  });
  assert.match(r.text, /No GPU context could be had \(.+\)\. Trying again every few seconds — click or press a key here to try now\./);
  assert.equal(r.shown, true);
  assert.equal(r.lost, true);
  assert.deepEqual(r.after, { hidden: true, lost: false, time: true });
  assert.deepEqual(problems, []);
  await p.close();
});

test('a panic: every widget fires error with its message and is rebuilt on a fresh module instance', async () => {
  const { p, problems } = await bare();
  const glb = [...octahedronGlb()];
  const r = await p.evaluate(async (glb) => {
    const a = await makeWidget({ id: 'a', backend: 'webgl', pieces: '20' });
    // One view on each build: both instances are replaced.
    const b = await makeWidget({ id: 'b', backend: 'webgpu', pieces: '12', seed: '3', params: 'u=150' });
    await a.load(new File([new Uint8Array(glb)], 'octahedron.glb'));
    const El = customElements.get('blast-view');
    const errors = { a: [], b: [] };
    a.addEventListener('error', (e) => errors.a.push(e.detail));
    b.addEventListener('error', (e) => errors.b.push(e.detail));
    const views = [a.view, b.view];
    const rebuilt = await El.selfTestPanic('test panic 42');
    const out = { rebuilt, errors, fresh: a.view !== views[0] && b.view !== views[1] && !!a.view && !!b.view, live: El.live };
    out.kept = { a: a.modelInfo.name, b: [b.stats.fragments, b.params.u], backends: [a.stats.backend, b.stats.backend] };
    out.box = [!a.shadowRoot.querySelector('[part=error]').hidden, a.shadowRoot.querySelector('[part=error]').textContent];
    for (const w of [a, b]) w.detonate();
    await until(() => a.stats.time > 0.05 && b.stats.time > 0.05);
    out.times = [a.stats.time, b.stats.time];
    // A widget added afterwards starts on the new instance too.
    const c = await makeWidget({ id: 'c', backend: 'webgl', pieces: '12' });
    out.c = c.stats.fragments;
    return out;
  }, glb);
  assert.equal(r.rebuilt, true);
  for (const k of ['a', 'b']) {
    assert.equal(r.errors[k].length, 1, JSON.stringify(r.errors[k]));
    assert.match(r.errors[k][0].message, /test panic 42/);
    assert.equal(r.errors[k][0].panic, true);
  }
  assert.equal(r.fresh, true);
  assert.equal(r.live, 2);
  assert.equal(r.kept.a, 'octahedron.glb', 'the model loaded from bytes is loaded again');
  assert.ok(r.kept.b[0] >= 12 && r.kept.b[0] < 40, `b has ${r.kept.b[0]} fragments`);
  assert.equal(r.kept.b[1], 150);
  assert.deepEqual(r.kept.backends, ['webgl', 'webgpu']);
  assert.equal(r.box[0], true, 'the widget shows the message');
  assert.match(r.box[1], /test panic 42/);
  assert.ok(r.times.every((t) => t > 0.05));
  assert.ok(r.c >= 12);
  // The panic hook's own report is the only console error.
  assert.deepEqual(problems.filter((x) => !/blastfield panicked: .*test panic 42/s.test(x)), []);
  await p.close();
});
