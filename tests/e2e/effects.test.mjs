// The blast itself on screen, on both backends: 0.02 s (× the model's time scale) after the
// detonation the flash raises the luminance round the model by at least 20 % against the same
// moment with `flash` off; at 0.1 s the fireball draws where the model was; two seconds on
// nothing of either is drawn; and a user who prefers reduced motion gets no flash.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import { useBrowser, decodePng, widgetPage } from './browser.mjs';

before(() => mkdir('target/artifacts', { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

const M = 4; // the element's border and rounded corners, left out

/** The box (x0, y0, x1, y1) of the pixels of `img` off its top row's colour, grown by 20 %. */
function modelBox(img) {
  const i0 = (M * img.width + M) * 4;
  const bg = [img.data[i0], img.data[i0 + 1], img.data[i0 + 2]];
  let [x0, y0, x1, y1] = [img.width, img.height, 0, 0];
  for (let y = M; y < img.height - M; y++) {
    for (let x = M; x < img.width - M; x++) {
      const i = (y * img.width + x) * 4;
      if (Math.abs(img.data[i] - bg[0]) + Math.abs(img.data[i + 1] - bg[1]) + Math.abs(img.data[i + 2] - bg[2]) > 60) {
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    }
  }
  const [gx, gy] = [0.2 * (x1 - x0), 0.2 * (y1 - y0)];
  return [Math.max(M, x0 - gx), Math.max(M, y0 - gy), Math.min(img.width - M, x1 + gx), Math.min(img.height - M, y1 + gy)].map(Math.round);
}

/** Mean luminance (0–255) of `img` in `box`. */
function luminance(img, [x0, y0, x1, y1]) {
  let sum = 0;
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * img.width + x) * 4;
      sum += 0.2126 * img.data[i] + 0.7152 * img.data[i + 1] + 0.0722 * img.data[i + 2];
    }
  }
  return sum / ((x1 - x0) * (y1 - y0));
}

/** The share of the pixels in `box` that differ between `a` and `b` by more than 24 per channel. */
function changed(a, b, [x0, y0, x1, y1]) {
  let n = 0;
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * a.width + x) * 4;
      if ([0, 1, 2].some((c) => Math.abs(a.data[i + c] - b.data[i + c]) > 24)) n++;
    }
  }
  return n / ((x1 - x0) * (y1 - y0));
}

/** Runs the widget's blast to `t` s (× its time scale) in fixed steps from the detonation. */
const runTo = (p, t) => p.evaluate(async (t) => {
  const w = document.getElementById('w');
  w.reset();
  w.detonate();
  w.pause();
  const steps = Math.round(t * w.stats.modelTimeScale / w.effectiveParams.tau);
  for (let i = 0; i < steps; i++) w.step();
  await until(() => Math.abs(w.stats.stateTime - w.stats.time) < 1e-6, 30_000);
  await frames(w, 3);
  return w.stats.time;
}, t);

/** A screenshot of the widget with `show` set to `show`. */
async function shot(p, show) {
  await p.evaluate(async (show) => { const w = document.getElementById('w'); w.show = show; await frames(w, 3); }, show);
  return p.locator('#w').screenshot();
}

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: the flash lights the model at 0.02 s, the fireball shows at 0.1 s, nothing of them at 2 s`, async () => {
    const { p, problems } = await widgetPage(browser.ctx, browser.url);
    const { shown, drawn } = await p.evaluate(async (b) => {
      const w = await makeWidget({ id: 'w', backend: b, pieces: '86', follow: 'off' });
      return { shown: w.show, drawn: w.stats.backend };
    }, backend);
    assert.match(shown, /\bflash\b/, 'flash is shown by default');
    assert.equal(drawn, backend);
    const box = modelBox(decodePng(await shot(p, 'cracks ground')));
    await runTo(p, 0.02);
    const [lit, dark] = [await shot(p, 'cracks ground flash'), await shot(p, 'cracks ground')];
    await writeFile(`target/artifacts/e2e-flash-${backend}.png`, lit);
    const [a, b] = [luminance(decodePng(dark), box), luminance(decodePng(lit), box)];
    console.log(`${backend}: luminance round the model at 0.02 s: ${a.toFixed(1)} without the flash, ${b.toFixed(1)} with`);
    assert.ok(b >= 1.2 * a, `the flash raised the luminance from ${a.toFixed(1)} to ${b.toFixed(1)} only`);

    await runTo(p, 0.1);
    const [fire, none] = [await shot(p, 'cracks ground flash'), await shot(p, 'cracks ground')];
    await writeFile(`target/artifacts/e2e-fireball-${backend}.png`, fire);
    const share = changed(decodePng(fire), decodePng(none), box);
    console.log(`${backend}: the fireball changed ${(100 * share).toFixed(1)} % of the model's box at 0.1 s`);
    assert.ok(share > 0.05, `the fireball changed ${(100 * share).toFixed(1)} % of the box only`);

    await runTo(p, 2);
    const [later, without] = [await shot(p, 'cracks ground flash'), await shot(p, 'cracks ground')];
    assert.ok(later.equals(without), 'something of the flash or fireball is drawn at 2 s');
    assert.deepEqual(problems, []);
    await p.close();
  });
}

test('a user who prefers reduced motion gets no flash', async () => {
  const { p, problems } = await widgetPage(browser.ctx, browser.url);
  await p.emulateMedia({ reducedMotion: 'reduce' });
  await p.evaluate(() => makeWidget({ id: 'w', backend: 'webgl', pieces: '86', follow: 'off' }));
  await runTo(p, 0.02);
  const [asked, without] = [await shot(p, 'cracks ground flash'), await shot(p, 'cracks ground')];
  assert.ok(asked.equals(without), 'a flash was drawn for a user who prefers reduced motion');
  // The user changes the setting while the page is open: the view follows at once, `show`
  // untouched.
  await shot(p, 'cracks ground flash');
  await p.emulateMedia({ reducedMotion: 'no-preference' });
  await p.evaluate(() => frames(document.getElementById('w'), 3));
  const lit = await p.locator('#w').screenshot();
  assert.ok(!lit.equals(without), 'no flash after the user allowed motion again');
  await p.emulateMedia({ reducedMotion: 'reduce' });
  await p.evaluate(() => frames(document.getElementById('w'), 3));
  const calm = await p.locator('#w').screenshot();
  assert.ok(calm.equals(without), 'the flash stayed after the user asked for reduced motion again');
  assert.deepEqual(problems, []);
  await p.close();
});

/** The share of the pixels of `a` above row `top` (left and right margins out) that differ
 *  from `b`'s by more than 24 in a channel. */
const changedAbove = (a, b, top) => changed(a, b, [M, M, a.width - M, Math.max(M + 1, top)]);

/** The intact model's top row in `img`: the top of `modelBox`, less the 20 % it was grown by. */
function topRow(img) {
  const [, y0, , y1] = modelBox(img);
  return y0 + Math.round((0.2 / 1.4) * (y1 - y0));
}

// The CPU solver steps the smoke in the view's step worker (both backends), the GPU solver in
// a compute pass (WebGPU's default).
for (const [backend, solver] of [['webgl', 'cpu'], ['webgpu', 'cpu'], ['webgpu', 'gpu']]) {
  test(`${backend}, ${solver} solver: smoke and dust rise above the model at 0.3 s and 1 s, and nothing of the effects is drawn with both off`, async () => {
    const { p, problems } = await widgetPage(browser.ctx, browser.url);
    const drawn = await p.evaluate(async ([b, s]) => {
      const w = await makeWidget({ id: 'w', backend: b, solver: s, pieces: '86', follow: 'off' });
      return [w.stats.backend, w.stats.solver];
    }, [backend, solver]);
    assert.deepEqual(drawn, [backend, solver]);
    const intact = decodePng(await shot(p, 'cracks ground'));
    const top = topRow(intact);
    for (const t of [0.3, 1]) {
      await p.evaluate(() => { document.getElementById('w').show = 'cracks ground smoke'; });
      await runTo(p, t);
      const counted = await p.evaluate(() => document.getElementById('w').stats.particles);
      const withSmoke = await shot(p, 'cracks ground smoke');
      const without = await shot(p, 'cracks ground'); // hidden: the same state, none drawn
      await writeFile(`target/artifacts/e2e-smoke-${backend}-${solver}-${t}s.png`, withSmoke);
      const share = changedAbove(decodePng(withSmoke), decodePng(without), top);
      console.log(`${backend}, ${solver}: ${counted} particles at ${t} s changed ${(100 * share).toFixed(1)} % of the pixels above the model's top row (${top})`);
      // The GPU's are counted on the GPU only.
      if (solver === 'cpu') assert.ok(counted > 0, `no particles at ${t} s`);
      assert.ok(share >= 0.05, `the smoke changed ${(100 * share).toFixed(1)} % of the pixels above the model at ${t} s only`);
    }
    // With both off, the frame is the one a view that never records the effects draws.
    await runTo(p, 0.1);
    const off = await shot(p, 'cracks ground');
    await p.evaluate(async () => { const w = document.getElementById('w'); w._view.record_effects(false); await frames(w, 3); });
    const never = await p.locator('#w').screenshot();
    assert.ok(off.equals(never), 'something of the effects is drawn with flash and smoke off');
    assert.deepEqual(problems, []);
    await p.close();
  });
}
