// The <blast-view> widget in headless Chromium: the example page with two widgets, the
// add/detonate/remove lifecycle (more cycles than the browser allows live WebGL contexts, so a
// leak fails), attribute changes, and the error event.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile, access } from 'node:fs/promises';
import { serve, launch, octahedronGlb } from './browser.mjs';

let srv, ctx;
before(async () => {
  await access('www/pkg/blastfield_bg.wasm').catch(() => { throw new Error('www/pkg is missing: run `make web` first'); });
  await mkdir('target/artifacts', { recursive: true });
  srv = await serve('www');
  ctx = await launch();
});
after(async () => { await ctx?.close(); await srv?.close(); });

async function page(path) {
  const p = await ctx.newPage();
  const problems = [];
  p.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  p.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await p.goto(srv.url + path);
  return { p, problems };
}

test('embed.html: two widgets side by side load, detonate and render', async () => {
  const { p, problems } = await page('embed.html');
  await p.waitForFunction(() => [...document.querySelectorAll('blast-view')].every((w) => w.view), null, { timeout: 90_000 });
  await p.waitForFunction(() => document.getElementById('log').textContent.includes('right: loaded'), null, { timeout: 60_000 });
  await p.click('#go');
  // Wait on the simulation, not the clock: two software-rendered widgets can be slow.
  await p.waitForFunction(() => [...document.querySelectorAll('blast-view')].every((w) => w.view.stats().time > 0.1), null, { timeout: 60_000 });
  const s = await p.evaluate(() => [...document.querySelectorAll('blast-view')].map((w) => w.view.stats()));
  assert.equal(s.length, 2);
  assert.ok(s.every((x) => x.detonated && x.moving + x.resting > 0), JSON.stringify(s.map((x) => [x.moving, x.resting])));
  assert.equal(s[1].backend, 'webgl');
  assert.ok(s[1].fragments >= 40 && s[1].fragments < 86, `right has ${s[1].fragments} fragments`);
  const log = await p.locator('#log').textContent();
  assert.match(log, /left: detonate/);
  assert.match(log, /right: detonate/);
  await writeFile('target/artifacts/e2e-embed.png', await p.screenshot());
  assert.deepEqual(problems, []);
  await p.close();
});

test('lifecycle: 20 add/detonate/remove cycles leak no contexts, listeners or loops', async () => {
  const { p, problems } = await page('embed.html');
  await p.evaluate(() => document.querySelectorAll('blast-view').forEach((w) => w.remove()));
  const result = await p.evaluate(async () => {
    const El = customElements.get('blast-view');
    const loaded = (w) => new Promise((res, rej) => {
      w.addEventListener('load', () => res(), { once: true });
      w.addEventListener('error', (e) => rej(new Error(e.detail.message)), { once: true });
    });
    for (let i = 0; i < 20; i++) {
      const w = document.createElement('blast-view');
      w.setAttribute('backend', 'webgl');
      w.setAttribute('pieces', '12');
      const ok = loaded(w);
      document.body.append(w);
      await ok;
      w.detonate();
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      w.remove();
    }
    const liveAfter = El.live;
    const w = document.createElement('blast-view');
    w.setAttribute('backend', 'webgl');
    const ok = loaded(w);
    document.body.append(w);
    await ok;
    await new Promise((r) => setTimeout(r, 300));
    return { liveAfter, liveNow: El.live, fps: w.view.stats().fps };
  });
  assert.equal(result.liveAfter, 0, 'views left alive after removal');
  assert.equal(result.liveNow, 1);
  assert.ok(result.fps > 0, 'the widget added after 20 cycles does not render');
  assert.deepEqual(problems, []);
  await p.close();
});

test('attribute changes take effect and a bad src fires the error event', async () => {
  const { p, problems } = await page('embed.html');
  await p.waitForFunction(() => document.getElementById('right').view, null, { timeout: 90_000 });
  await p.waitForFunction(() => document.getElementById('log').textContent.includes('right: loaded'), null, { timeout: 60_000 });
  const r = await p.evaluate(async () => {
    const w = document.getElementById('right');
    w.setAttribute('pieces', '20');
    const fragments = w.view.stats().fragments;
    w.setAttribute('params', 'u=200');
    const u = w.params.u;
    const err = new Promise((res) => w.addEventListener('error', (e) => res(e.detail.message), { once: true }));
    w.setAttribute('src', 'no-such-model.glb');
    const message = await err;
    let threw = '';
    try { w.params = { tau: -1 }; } catch (e) { threw = e.message; }
    return { fragments, u, message, threw, stillRunning: w.view.stats().fragments };
  });
  assert.ok(r.fragments >= 20 && r.fragments < 40, `fragments ${r.fragments}`);
  assert.equal(r.u, 200);
  assert.match(r.message, /no-such-model\.glb.*404/);
  assert.match(r.threw, /tau/);
  assert.equal(r.stillRunning, r.fragments, 'the previous model stays after a failed load');
  // The 404 of the missing model is the only console error allowed.
  assert.deepEqual(problems.filter((x) => !/404/.test(x)), []);
  await p.close();
});

test('a widget plays any model at the teapot\'s pace, says so, and time-scale / units / mode work', async () => {
  const { p, problems } = await page('embed.html');
  await p.evaluate(() => document.querySelectorAll('blast-view').forEach((w) => w.remove()));
  const tiny = [...octahedronGlb(0.025)];
  const r = await p.evaluate(async (bytes) => {
    const w = document.createElement('blast-view');
    w.setAttribute('backend', 'webgl');
    w.setAttribute('controls', '');
    w.style.height = '200px';
    document.body.append(w);
    await w.ready;
    await w.load(new Uint8Array(bytes));
    const pace = () => w.shadowRoot.querySelector('.pace').textContent;
    const out = { model: w.view.model_time_scale(), rate: w.view.time_scale(), label: pace() };
    w.setAttribute('time-scale', 'real');
    out.real = [w.view.time_scale(), pace()];
    w.setAttribute('time-scale', '0.25');
    out.quarter = w.view.time_scale();
    w.removeAttribute('time-scale');
    out.back = w.view.time_scale();
    w.setAttribute('units', 'cm');
    out.cm = w.view.stats().diagonal;
    w.setAttribute('mode', 'absolute');
    out.mode = w.view.mode();
    w.detonate();
    await new Promise((res) => setTimeout(res, 500));
    out.time = w.view.stats().time;
    out.finite = [...Array(w.view.stats().fragments).keys()].length > 0;
    w.remove();
    return out;
  }, tiny);
  assert.ok(r.model > 0.1 && r.model < 0.25, JSON.stringify(r));
  assert.ok(Math.abs(r.rate - r.model) < 1e-6, JSON.stringify(r));
  assert.match(r.label, /slow motion × [\d.]+/);
  assert.deepEqual(r.real, [1, '']);
  assert.equal(r.quarter, 0.25);
  assert.ok(Math.abs(r.back - r.model) < 1e-6);
  assert.ok(r.cm > 0 && r.cm < 0.001, `cm diagonal ${r.cm}`);
  assert.equal(r.mode, 'absolute');
  assert.ok(r.time > 0, JSON.stringify(r));
  assert.deepEqual(problems, []);
  await p.close();
});
