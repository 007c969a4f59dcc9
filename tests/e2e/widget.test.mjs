// The <blast-view> widget in headless Chromium: the example page with two widgets, the
// add/detonate/remove lifecycle (more cycles than the browser allows live WebGL contexts, so a
// leak fails), attribute changes, and the error event.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import zlib from 'node:zlib';
import { useBrowser, octahedronGlb, glb, decodePng, changedFraction, openPage, widgetPage } from './browser.mjs';

before(() => mkdir('target/artifacts', { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

const page = (path) => openPage(browser.ctx, browser.url + path);

test('embed.html: two widgets side by side load, detonate and render', async () => {
  const { p, problems } = await page('embed.html');
  await p.waitForFunction(() => [...document.querySelectorAll('blast-view')].every((w) => w.view), null, { timeout: 90_000 });
  await p.waitForFunction(() => document.getElementById('log').textContent.includes('right: loaded'), null, { timeout: 60_000 });
  await p.click('#go');
  // Wait on the simulation, not the clock: two software-rendered widgets can be slow. The
  // counts describe stateTime (with the GPU solver, its last read-back).
  await p.waitForFunction(() => [...document.querySelectorAll('blast-view')].every((w) => w.view.stats().stateTime > 0.1), null, { timeout: 60_000 });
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

test('the teapot is drawn whole first and cut before ready; a load asked for meanwhile supersedes that cut', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  const bytes = [...octahedronGlb()];
  const r = await p.evaluate(async (bytes) => {
    const make = () => {
      const w = document.createElement('blast-view');
      w.setAttribute('backend', 'webgl');
      w.style.width = '400px'; w.style.height = '300px';
      document.body.prepend(w);
      return w;
    };
    // A plain start: whole at its first frame, cut at ready.
    const w = make();
    let wholeAtFirstFrame = null;
    w.addEventListener('frame', () => { wholeAtFirstFrame ??= w.view.is_whole(); });
    const info = await w.ready;
    const plain = { wholeAtFirstFrame, wholeAtReady: w.view.is_whole(), fragments: info.fragments };
    w.remove();
    // A load at the first frame, before the teapot's cut began.
    const v = make();
    const errors = [];
    v.addEventListener('error', (e) => errors.push(e.detail.message));
    const loaded = new Promise((res, rej) => v.addEventListener('frame', () => v.load(new Uint8Array(bytes)).then(res, rej), { once: true }));
    const [ready, load] = await Promise.all([v.ready, loaded]);
    return {
      plain, errors, readyName: ready?.name, loadName: load.name, src: v.getAttribute('src'),
      whole: v.view.is_whole(), shown: v.modelInfo.name,
    };
  }, bytes);
  assert.equal(r.plain.wholeAtFirstFrame, true, 'the first frame shows the teapot whole');
  assert.equal(r.plain.wholeAtReady, false, 'ready once it is cut');
  assert.ok(r.plain.fragments >= 40, `${r.plain.fragments} fragments at ready`);
  assert.deepEqual(r.errors, [], 'a superseded start cut is no error');
  assert.equal(r.loadName, 'model.glb');
  assert.equal(r.readyName, 'model.glb', 'ready follows the load that superseded the cut');
  assert.equal(r.shown, 'model.glb');
  assert.equal(r.src, null, 'the src attribute is left alone');
  assert.equal(r.whole, false);
  assert.deepEqual(problems, []);
  await p.close();
});

test('attribute changes take effect and a bad src fires the error event', async () => {
  const { p, problems } = await page('embed.html');
  await p.waitForFunction(() => document.getElementById('right').view, null, { timeout: 90_000 });
  await p.waitForFunction(() => document.getElementById('log').textContent.includes('right: loaded'), null, { timeout: 60_000 });
  const r = await p.evaluate(async () => {
    const w = document.getElementById('right');
    const recut = new Promise((res) => w.addEventListener('load', res, { once: true }));
    w.setAttribute('pieces', '20'); // re-cut in the loading worker
    await recut;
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
    const inCm = new Promise((res) => w.addEventListener('load', res, { once: true }));
    w.setAttribute('units', 'cm'); // re-cut in the loading worker
    await inCm;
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

// ---- The element's conventions and its public API ---------------------------------------

/** embed.html without its two widgets, with the page helpers of lib/in-page.mjs. */
const bare = () => widgetPage(browser.ctx, browser.url);

test('backend="auto" falls back to the WebGL2 build when WebGPU has an adapter but refuses a device', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    GPUAdapter.prototype.requestDevice = async () => { throw new Error('no device in this test'); };
    const w = await makeWidget({ backend: 'auto' });
    w.detonate();
    await until(() => w.stats.time > 0.05);
    return { backend: w.stats.backend, error: !w.shadowRoot.querySelector('[part=error]').hidden };
  });
  assert.deepEqual(r, { backend: 'webgl', error: false });
  assert.deepEqual(problems, []);
  await p.close();
});

test('a view draws only when its picture changes: untouched, paused or settled it draws nothing, and every change is drawn', async () => {
  const { p, problems } = await bare();
  const shotOf = async () => decodePng(await p.locator('blast-view').screenshot());
  await p.evaluate(() => makeWidget({ speed: '8' }));
  const count = (n) => p.evaluate(async (n) => {
    const w = document.querySelector('blast-view');
    const before = w.stats.framesDrawn;
    await frames(w, n);
    return w.stats.framesDrawn - before;
  }, n);
  const idle = await count(10);
  // The blast's first picture comes a frame or two after the detonation (the step worker's
  // first reply); from then on, frames are drawn as its replies come.
  const firstDrawnAfter = await p.evaluate(async () => {
    const w = document.querySelector('blast-view');
    const before = w.stats.framesDrawn;
    w.detonate();
    for (let k = 1; k <= 30; k++) { await frames(w, 1); if (w.stats.framesDrawn > before) return k; }
    return Infinity;
  });
  const exploding = await count(10);
  await p.evaluate(() => document.querySelector('blast-view').pause());
  await count(2);
  const paused = await count(10);
  const still = await shotOf();
  // `f` makes the change on the element, in the page; the frames drawn from just before it
  // until 4 frames after are counted (a paused view draws nothing of its own meanwhile).
  const change = async (f) => {
    const w = p.locator('blast-view');
    const before = await w.evaluate((w) => w.stats.framesDrawn);
    await w.evaluate(f);
    return w.evaluate(async (w, before) => {
      await frames(w, 4);
      return w.stats.framesDrawn - before;
    }, before);
  };
  const orbit = await change((w) => w.view.orbit(60, 0));
  const turned = await shotOf();
  const front = await change((w) => { w.show = 'front ground'; });
  const resized = await change((w) => { w.style.width = '320px'; });
  const small = await shotOf();
  await p.evaluate(async () => {
    const w = document.querySelector('blast-view');
    const settled = new Promise((res) => w.addEventListener('settled', res, { once: true }));
    w.show = 'cracks ground'; // the growing shell would be a change to draw
    w.play();
    await within(settled, 120_000, 'settled');
    await frames(w, 3);
  });
  const settled = await count(10);
  assert.equal(idle, 0, 'an untouched view drew');
  assert.equal(settled, 0, 'a settled blast drew');
  assert.ok(firstDrawnAfter <= 6, `the blast was first drawn ${firstDrawnAfter} frames after the detonation`);
  assert.ok(exploding >= 5, `a blast in flight drew ${exploding} of 10 frames`);
  assert.equal(paused, 0, 'a paused view drew');
  for (const [what, n] of [['orbit', orbit], ['show', front], ['resize', resized]]) assert.ok(n >= 1 && n <= 2, `${what}: ${n} frames drawn`);
  assert.ok(changedFraction(still, turned) > 0.02, 'the orbit is not shown');
  assert.equal(small.width < still.width, true);
  let lit = 0;
  for (let i = 0; i < small.data.length; i += 4) if (small.data[i] + small.data[i + 1] + small.data[i + 2] > 120) lit++;
  assert.ok(lit > 0.02 * small.width * small.height, 'the resized view is not drawn');
  assert.deepEqual(problems, []);
  await p.close();
});

test('src = a .gltf URL: its percent-escaped buffer in a subfolder is fetched by the name the loader asks for', async () => {
  // The octahedron as a .gltf whose buffer URI is escaped as the glTF spec allows.
  const glb = octahedronGlb();
  const jsonLength = glb.readUInt32LE(12);
  const json = JSON.parse(glb.subarray(20, 20 + jsonLength).toString());
  const bin = glb.subarray(20 + jsonLength + 8);
  json.buffers[0].uri = 'parts/Unicode%20❤♻ Binary%23.bin';
  const asked = [];
  await browser.ctx.route(`${browser.url}models/**`, (r) => {
    const path = decodeURIComponent(new URL(r.request().url()).pathname);
    asked.push(path);
    if (path === '/models/oct.gltf') return r.fulfill({ contentType: 'model/gltf+json', body: JSON.stringify(json) });
    if (path === '/models/parts/Unicode ❤♻ Binary#.bin') return r.fulfill({ contentType: 'application/octet-stream', body: bin });
    return r.fulfill({ status: 404, body: 'not found' });
  });
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = await makeWidget({});
    const info = await w.load('models/oct.gltf');
    return { name: info.name, triangles: info.triangles };
  });
  assert.deepEqual(r, { name: 'oct.gltf', triangles: 8 });
  assert.deepEqual(asked, ['/models/oct.gltf', '/models/parts/Unicode ❤♻ Binary#.bin']);
  assert.deepEqual(problems, []);
  await browser.ctx.unroute(`${browser.url}models/**`);
  await p.close();
});

test('every attribute reflects to its property and back, params included, and properties set before the upgrade are kept', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const out = {};
    const w = document.createElement('blast-view');
    // Property → attribute.
    w.src = 'model.glb'; w.pieces = 12; w.seed = 5; w.parts = true; w.blast = '0,0.2,0'; w.mode = 'absolute';
    w.units = 'cm'; w.timeScale = 'real'; w.speed = 0.5; w.show = 'front'; w.backend = 'webgl'; w.alt = 'A pot';
    w.autoplay = true; w.controls = true; w.placeOnClick = true; w.dropFiles = true; w.params = { u: 150 };
    out.attrs = Object.fromEntries([...w.attributes].map((a) => [a.name, a.value]));
    // Attribute → property.
    const v = document.createElement('blast-view');
    for (const [k, val] of Object.entries(out.attrs)) v.setAttribute(k, val);
    out.props = {
      src: v.src, pieces: v.pieces, seed: v.seed, parts: v.parts, blast: v.blast, mode: v.mode, units: v.units, timeScale: v.timeScale,
      speed: v.speed, show: v.show, backend: v.backend, alt: v.alt, autoplay: v.autoplay, controls: v.controls,
      placeOnClick: v.placeOnClick, dropFiles: v.dropFiles, params: v.params,
    };
    w.controls = false; w.src = null;
    out.removed = [w.hasAttribute('controls'), w.hasAttribute('src')];
    const d = document.createElement('blast-view');
    out.defaults = [d.src, d.pieces, d.seed, d.parts, d.mode, d.units, d.timeScale, d.speed, d.show, d.backend, d.alt];
    // An element made where <blast-view> is not defined keeps the properties set on it then.
    const inert = document.implementation.createHTMLDocument('').createElement('blast-view');
    inert.pieces = 14; inert.params = 'a=0.3';
    document.body.append(inert);
    out.upgraded = [inert instanceof customElements.get('blast-view'), inert.getAttribute('pieces'), inert.getAttribute('params')];
    inert.remove();
    // On a running widget the params attribute and the params property follow each other.
    const x = await makeWidget({ params: 'u=150' });
    out.u = x.params.u;
    x.setAttribute('params', 'u=160');
    out.u2 = [x.params.u, x.view.param('u')];
    x.params = { a: 0.4 };
    out.merged = [x.getAttribute('params'), x.view.param('a')];
    x.params = 'u=170';
    out.merged2 = x.getAttribute('params');
    let threw = '';
    try { x.params = { u: 180, tau: -1 }; } catch (e) { threw = e.message; }
    out.rejected = [threw, x.view.param('u'), x.getAttribute('params')];
    x.mode = 'absolute';
    out.absolute = [x.getAttribute('params'), x.view.param('u')];
    await x.load(null);
    out.srcAfterTeapot = x.hasAttribute('src');
    x.remove();
    return out;
  });
  assert.deepEqual(r.attrs, {
    src: 'model.glb', pieces: '12', seed: '5', parts: '', blast: '0,0.2,0', mode: 'absolute', units: 'cm', 'time-scale': 'real',
    speed: '0.5', show: 'front', backend: 'webgl', alt: 'A pot', 'aria-label': 'A pot', autoplay: '', controls: '', 'place-on-click': '', 'drop-files': '', params: 'u=150',
  });
  assert.deepEqual(r.props, {
    src: 'model.glb', pieces: 12, seed: 5, parts: true, blast: '0,0.2,0', mode: 'absolute', units: 'cm', timeScale: 'real',
    speed: 0.5, show: 'front', backend: 'webgl', alt: 'A pot', autoplay: true, controls: true, placeOnClick: true, dropFiles: true, params: { u: 150 },
  });
  assert.deepEqual(r.removed, [false, false]);
  assert.deepEqual(r.defaults, [null, 86, 1, false, 'relative', 'm', 'model', 1, 'cracks ground flash smoke', 'auto', null]);
  assert.deepEqual(r.upgraded, [true, '14', 'a=0.3']);
  assert.equal(r.u, 150);
  assert.deepEqual(r.u2, [160, 160]);
  assert.equal(r.merged[0], 'u=160; a=0.4');
  assert.ok(Math.abs(r.merged[1] - 0.4) < 1e-6, `a = ${r.merged[1]}`);
  assert.equal(r.merged2, 'u=170; a=0.4');
  assert.match(r.rejected[0], /tau/);
  assert.equal(r.rejected[1], 170, 'a rejected set leaves the earlier values of the same set unapplied');
  assert.equal(r.rejected[2], 'u=170; a=0.4');
  assert.match(r.absolute[0], /^u=[\d.]+; a=[\d.]+$/);
  assert.ok(Math.abs(Number(r.absolute[0].match(/u=([\d.]+)/)[1]) - r.absolute[1]) < 1e-4 * r.absolute[1], 'the attribute holds the converted value');
  assert.equal(r.srcAfterTeapot, false);
  assert.deepEqual(problems, []);
  await p.close();
});

test('controls set before the view starts show at once; role="img", alt as the label, the error box an alert', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = document.createElement('blast-view');
    w.setAttribute('backend', 'webgl');
    document.body.prepend(w);
    const bar = () => !w.shadowRoot.querySelector('[part=controls]').hidden;
    const out = { startedEarly: w.view !== null, before: bar() };
    w.controls = true;
    out.set = bar();
    await w.ready;
    out.afterStart = bar();
    w.controls = false;
    out.cleared = bar();
    out.role = w.getAttribute('role');
    out.defaultLabel = w.getAttribute('aria-label');
    w.alt = 'A teapot on a table';
    out.label = w.getAttribute('aria-label');
    out.alert = w.shadowRoot.querySelector('[part=error]').getAttribute('role');
    const own = document.createElement('blast-view');
    own.setAttribute('role', 'group'); own.setAttribute('aria-label', 'Mine'); own.setAttribute('backend', 'webgl');
    document.body.append(own);
    out.own = [own.getAttribute('role'), own.getAttribute('aria-label')];
    own.remove();
    // The error box: shown by default, kept hidden by a listener's preventDefault().
    const shownAfter = async (prevent) => {
      const h = (e) => { if (prevent) e.preventDefault(); };
      w.addEventListener('error', h);
      w.setAttribute('show', 'nonsense');
      w.removeEventListener('error', h);
      w.removeAttribute('show');
      const box = w.shadowRoot.querySelector('[part=error]');
      const shown = !box.hidden;
      box.hidden = true;
      return shown;
    };
    out.errorBox = [await shownAfter(false), await shownAfter(true)];
    w.remove();
    return out;
  });
  assert.equal(r.startedEarly, false, 'the view was already there: the check is not before the start');
  assert.deepEqual([r.before, r.set, r.afterStart, r.cleared], [false, true, true, false]);
  assert.equal(r.role, 'img');
  assert.match(r.defaultLabel, /3-D/);
  assert.equal(r.label, 'A teapot on a table');
  assert.equal(r.alert, 'alert');
  assert.deepEqual(r.own, ['group', 'Mine']);
  assert.deepEqual(r.errorBox, [true, false]);
  assert.deepEqual(problems, []);
  await p.close();
});

test('pointercancel ends a drag; a click with place-on-click places the blast and fires blast-change', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = await makeWidget();
    let orbits = 0;
    const orbit = w.view.orbit.bind(w.view);
    w.view.orbit = (dx, dy) => { orbits++; orbit(dx, dy); };
    const moves = [];
    w.addEventListener('blast-change', (e) => moves.push(e.detail));
    const out = {};
    pointer(w, 'pointerdown', 0.5, 0.4);
    pointer(w, 'pointermove', 0.6, 0.4);
    out.dragged = orbits;
    pointer(w, 'pointercancel', 0.6, 0.4);
    pointer(w, 'pointermove', 0.7, 0.4);
    pointer(w, 'pointerup', 0.7, 0.4);
    out.afterCancel = orbits;
    const start = w.blastPoint;
    // Without place-on-click a click only orbits nothing.
    pointer(w, 'pointerdown', 0.5, 0.4); pointer(w, 'pointerup', 0.5, 0.4);
    out.plainClick = moves.length;
    w.placeOnClick = true;
    // A drag is not a click.
    pointer(w, 'pointerdown', 0.5, 0.4); pointer(w, 'pointermove', 0.55, 0.4); pointer(w, 'pointerup', 0.55, 0.4);
    out.dragClick = moves.length;
    w.frameModel();
    pointer(w, 'pointerdown', 0.5, 0.4); pointer(w, 'pointerup', 0.5, 0.4);
    out.moves = moves;
    out.start = start;
    out.now = w.blastPoint;
    w.remove();
    return out;
  });
  assert.equal(r.dragged, 1);
  assert.equal(r.afterCancel, 1, 'the pointer still orbited after pointercancel');
  assert.equal(r.plainClick, 0);
  assert.equal(r.dragClick, 0);
  assert.equal(r.moves.length, 1, JSON.stringify(r.moves));
  assert.equal(r.moves[0].reason, 'pick');
  assert.deepEqual(r.moves[0].point, r.now);
  assert.notDeepEqual(r.now, r.start);
  assert.deepEqual(problems, []);
  await p.close();
});

test('autoplay waits for the user when the system asks for reduced motion', async () => {
  const { p, problems } = await bare();
  await p.emulateMedia({ reducedMotion: 'reduce' });
  const reduced = await p.evaluate(async () => {
    let detonations = 0;
    const w = document.createElement('blast-view');
    w.addEventListener('detonate', () => detonations++);
    w.setAttribute('backend', 'webgl'); w.setAttribute('pieces', '20'); w.setAttribute('autoplay', '');
    document.body.prepend(w);
    await w.ready;
    await frames(w, 5);
    const out = { matches: matchMedia('(prefers-reduced-motion: reduce)').matches, detonations, detonated: w.stats.detonated };
    w.detonate();
    out.byHand = w.stats.detonated;
    w.remove();
    return out;
  });
  assert.deepEqual(reduced, { matches: true, detonations: 0, detonated: false, byHand: true });
  await p.emulateMedia({ reducedMotion: 'no-preference' });
  const normal = await p.evaluate(async () => {
    const w = await makeWidget({ autoplay: '' });
    const out = w.stats.detonated;
    w.remove();
    return out;
  });
  assert.equal(normal, true);
  assert.deepEqual(problems, []);
  await p.close();
});

test('methods and events: frame, detonate, pause / play / step, reset, recut, speedProfile, bake, frameModel', async () => {
  const { p, problems } = await bare();
  const r = await p.evaluate(async () => {
    const w = await makeWidget({ id: 'w' });
    const seen = [];
    for (const type of ['detonate', 'reset', 'play', 'pause', 'load', 'settled']) w.addEventListener(type, () => seen.push(type));
    const out = {};
    let frameCount = 0, lastTime = 0;
    w.addEventListener('frame', (e) => { frameCount++; lastTime = e.detail.time; });
    await frames(w, 3);
    out.frames = [frameCount >= 3, lastTime > 0];
    out.stats = Object.keys(w.stats).sort();
    out.info = w.modelInfo.fragments;
    w.detonate();
    await frames(w, 2);
    w.pause();
    out.paused = w.paused;
    const t0 = w.stats.time;
    await frames(w, 3);
    out.frozen = w.stats.time === t0;
    w.step();
    out.stepped = w.stats.time > t0;
    const profile = w.speedProfile(32);
    out.profile = [profile.speeds.length, profile.extent > 0, Math.max(...profile.speeds) > 0];
    w.play();
    out.playing = !w.paused;
    w.pause();
    w.detonate(); // from the start, and the clock runs again
    out.detonatedPlaying = !w.paused;
    w.reset();
    out.reset = w.stats.detonated;
    out.sequence = seen.filter((x) => x !== 'settled');
    seen.length = 0;
    const info = await w.recut({ pieces: 30, seed: 3 });
    out.recut = [info.fragments, w.getAttribute('pieces'), w.getAttribute('seed'), seen.filter((x) => x === 'load').length];
    const blob = await w.bake(0.5, 10);
    const bytes = new Uint8Array(await blob.arrayBuffer());
    out.bake = [blob.type, String.fromCharCode(...bytes.slice(0, 4)), new DataView(bytes.buffer).getUint32(8, true) === bytes.length];
    return out;
  });
  assert.deepEqual(r.frames, [true, true]);
  for (const k of ['adapter', 'backend', 'detonated', 'diagonal', 'fps', 'fragments', 'modelTimeScale', 'moving', 'resting', 'settled', 'time', 'timeScale']) {
    assert.ok(r.stats.includes(k), `stats lacks ${k}`);
  }
  assert.ok(r.info >= 20, `fragments ${r.info}`);
  assert.equal(r.paused, true);
  assert.equal(r.frozen, true, 'the simulation ran while paused');
  assert.equal(r.stepped, true, 'step() did not advance');
  assert.deepEqual(r.profile, [32, true, true]);
  assert.equal(r.playing, true);
  assert.equal(r.detonatedPlaying, true);
  assert.equal(r.reset, false);
  assert.deepEqual(r.sequence, ['detonate', 'pause', 'play', 'pause', 'detonate', 'play', 'reset']);
  assert.ok(r.recut[0] >= 30 && r.recut[0] < 60, `recut fragments ${r.recut[0]}`);
  assert.deepEqual(r.recut.slice(1), ['30', '3', 1], 'recut() sets the attributes and cuts once');
  assert.deepEqual(r.bake, ['model/gltf-binary', 'glTF', true]);

  // frameModel(): after an orbit, the camera comes back to the start view.
  const w = p.locator('#w');
  const still = async () => { await p.evaluate(() => frames(document.getElementById('w'), 3)); return decodePng(await w.screenshot()); };
  const start = await still();
  await p.evaluate(() => { const x = document.getElementById('w'); pointer(x, 'pointerdown', 0.5, 0.5); pointer(x, 'pointermove', 0.9, 0.6); pointer(x, 'pointerup', 0.9, 0.6); });
  const orbited = await still();
  await p.evaluate(() => document.getElementById('w').frameModel());
  const framed = await still();
  assert.ok(changedFraction(start, orbited) > 0.01, 'the drag did not move the camera');
  assert.ok(changedFraction(start, framed) < 0.005, `frameModel left ${(changedFraction(start, framed) * 100).toFixed(2)}% changed`);
  assert.deepEqual(problems, []);
  await p.close();
});

/** A `w × h` RGBA PNG whose pixel (x, y) is `rgba(x, y)`. */
function png(w, h, rgba) {
  const chunk = (type, body) => {
    const len = Buffer.alloc(4); len.writeUInt32BE(body.length);
    const crc = Buffer.alloc(4); crc.writeUInt32BE(zlib.crc32(Buffer.concat([Buffer.from(type), body])));
    return Buffer.concat([len, Buffer.from(type), body, crc]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0); ihdr.writeUInt32BE(h, 4); ihdr[8] = 8; ihdr[9] = 6;
  const rows = Buffer.from(Array.from({ length: h }, (_, y) => [0, ...Array.from({ length: w }, (_, x) => rgba(x, y)).flat()]).flat());
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', zlib.deflateSync(rows)), chunk('IEND', Buffer.alloc(0))]);
}

/** A 2 × 2 RGBA PNG (red, green / blue, white). */
const tinyPng = () => png(2, 2, (x, y) => [[[255, 0, 0, 255], [0, 255, 0, 255]], [[0, 0, 255, 255], [255, 255, 255, 255]]][y][x]);

/** An octahedron per image, side by side along x, each with UVs and its own material whose
 *  base-colour texture is that image, as a .glb. */
function texturedGlb(...images) {
  const n = images.length;
  const octahedron = (k) => [1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1]
    .map((v, i) => (i % 3 === 1 ? v * 0.2 + 0.25 : v * 0.2 + (i % 3 === 0 ? (k - (n - 1) / 2) * 0.5 : 0)));
  const uv = [1, 0.5, 0, 0.5, 0.5, 0, 0.5, 1, 0.5, 0.5, 0.5, 0.5];
  const idx = [0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0, 4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5];
  const pad = (b) => Buffer.concat([b, Buffer.alloc((4 - (b.length % 4)) % 4)]);
  const positions = images.map((_, k) => Buffer.from(Float32Array.from(octahedron(k)).buffer));
  const parts = [Buffer.from(Float32Array.from(uv).buffer), Buffer.from(Uint16Array.from(idx).buffer), ...positions, ...images.map(pad)];
  const lengths = [uv.length * 4, idx.length * 2, ...positions.map((b) => b.length), ...images.map((b) => b.length)];
  let off = 0;
  const views = parts.map((b, i) => { const v = { buffer: 0, byteOffset: off, byteLength: lengths[i] }; off += b.length; return v; });
  const bin = Buffer.concat(parts);
  const bounds = (k) => { const p = octahedron(k); return [0, 1, 2].map((c) => p.filter((_, i) => i % 3 === c)); };
  const json = {
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
    meshes: [{ primitives: images.map((_, k) => ({ attributes: { POSITION: 2 + k, TEXCOORD_0: 0 }, indices: 1, material: k })) }],
    materials: images.map((_, k) => ({ pbrMetallicRoughness: { baseColorTexture: { index: k } } })),
    textures: images.map((_, k) => ({ source: k })), images: images.map((_, k) => ({ bufferView: 2 + n + k, mimeType: 'image/png' })),
    buffers: [{ byteLength: bin.length }], bufferViews: views,
    accessors: [
      { bufferView: 0, componentType: 5126, count: 6, type: 'VEC2' },
      { bufferView: 1, componentType: 5123, count: 24, type: 'SCALAR' },
      ...images.map((_, k) => ({ bufferView: 2 + k, componentType: 5126, count: 6, type: 'VEC3', min: bounds(k).map((c) => Math.min(...c)), max: bounds(k).map((c) => Math.max(...c)) })),
    ],
  };
  return glb(json, bin);
}

for (const backend of ['webgpu', 'webgl']) {
  test(`${backend}: every material draws its own texture (images of different sizes, one broken)`, async () => {
    const { p, problems } = await bare();
    const solid = (w, h, c) => png(w, h, () => c);
    const red = solid(2, 2, [230, 20, 20, 255]), blue = solid(8, 4, [20, 20, 230, 255]);
    const broken = Buffer.concat([red.subarray(0, 8), Buffer.from('a PNG signature, then garbage')]);
    const shot = async (label) => {
      await p.evaluate(async () => {
        const w = document.querySelector('blast-view');
        w.shadowRoot.querySelector('[part=error]').hidden = true; // only the model's pixels
        await frames(w, 3);
      });
      const png = await p.locator('blast-view').screenshot();
      await writeFile(`target/artifacts/e2e-textures-${label}-${backend}.png`, png);
      const img = decodePng(png);
      let r = 0, b = 0;
      for (let i = 0; i < img.data.length; i += 4) {
        if (img.data[i] > img.data[i + 2] + 60) r += 1;
        else if (img.data[i + 2] > img.data[i] + 60) b += 1;
      }
      return { r, b };
    };
    const load = (glb) => p.evaluate(async ([glb, backend]) => {
      const w = document.querySelector('blast-view') ?? await makeWidget({ backend, pieces: '1' });
      const errors = [];
      w.addEventListener('error', (e) => errors.push(e.detail.message));
      const info = await w.load(new Uint8Array(glb));
      return { textures: info.textures, texture: info.texture, errors, backend: w.stats.backend };
    }, [[...glb], backend]);
    const both = await load(texturedGlb(red, blue));
    const twoShot = await shot('both');
    const one = await load(texturedGlb(broken, blue));
    const oneShot = await shot('one-broken');
    assert.deepEqual([both.backend, both.textures, both.errors], [backend, 2, []]);
    assert.ok(twoShot.r > 200 && twoShot.b > 200, `red and blue pixels: ${JSON.stringify(twoShot)}`);
    assert.equal(one.textures, 2);
    assert.equal(one.errors.length, 1);
    assert.match(one.errors[0], /texture image 1 of 2 could not be decoded.*its material is drawn without it/);
    assert.ok(oneShot.r < 20 && oneShot.b > 200, `the broken one drawn in its base colour: ${JSON.stringify(oneShot)}`);
    assert.deepEqual(problems.filter((m) => !/could not be decoded/.test(m)), []);
    await p.close();
  });
}

test('drop-files loads dropped files; the widget decodes a model\'s texture and reports a broken one without failing the load', async () => {
  const { p, problems } = await bare();
  const glb = [...octahedronGlb()], textured = [...texturedGlb(tinyPng())], broken = [...texturedGlb(Buffer.concat([tinyPng().subarray(0, 8), Buffer.from('a PNG signature, then garbage')]))];
  const r = await p.evaluate(async ([glb, textured, broken]) => {
    const w = await makeWidget();
    const drop = (type, files) => {
      const dt = new DataTransfer();
      for (const [name, bytes] of files) dt.items.add(new File([new Uint8Array(bytes)], name));
      const e = new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true });
      w.dispatchEvent(e);
      return e.defaultPrevented;
    };
    const loaded = () => new Promise((res) => w.addEventListener('load', (e) => res(e.detail), { once: true }));
    const out = {};
    out.ignored = drop('drop', [['octahedron.glb', glb]]);
    w.dropFiles = true;
    out.over = [drop('dragover', [['octahedron.glb', glb]]), !w.shadowRoot.querySelector('[part=drop-hint]').hidden];
    const next = loaded();
    out.accepted = drop('drop', [['octahedron.glb', glb]]);
    out.hintAfter = w.shadowRoot.querySelector('[part=drop-hint]').hidden;
    out.dropped = (await next).name;
    const errors = [];
    w.addEventListener('error', (e) => errors.push(e.detail.message));
    out.textured = (await w.load(new Uint8Array(textured))).texture;
    out.texturedErrors = errors.length;
    const info = await w.load(new File([new Uint8Array(broken)], 'broken-texture.glb'));
    out.broken = [info.name, errors.join(' | '), w.modelInfo.name];
    w.remove();
    return out;
  }, [glb, textured, broken]);
  assert.equal(r.ignored, false, 'a drop was taken without drop-files');
  assert.deepEqual(r.over, [true, true]);
  assert.equal(r.accepted, true);
  assert.equal(r.hintAfter, true);
  assert.equal(r.dropped, 'octahedron.glb');
  assert.equal(r.textured, true);
  assert.equal(r.texturedErrors, 0);
  assert.equal(r.broken[0], 'broken-texture.glb');
  assert.match(r.broken[1], /texture image 1 of 1 could not be decoded/);
  assert.equal(r.broken[2], 'broken-texture.glb');
  assert.deepEqual(problems, []);
  await p.close();
});
