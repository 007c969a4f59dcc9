// The look of the blast in the page: from a camera level with the intact model's mid-height
// (set through the camera's orbit, the widget's own view), a frame at 0.28 s shows debris
// above where the top of the intact model was drawn: the pieces fly, they do not slump. On
// both backends, with follow="off" so that the camera is the one set.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile } from 'node:fs/promises';
import { useBrowser, decodePng, widgetPage } from './browser.mjs';

before(() => mkdir('target/artifacts', { recursive: true }));
const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

// A margin of the screenshot left out (the element's border and rounded corners).
const M = 4;

/** The background: the most common colour of row M (sky, far above the model). */
function background(img) {
  const counts = new Map();
  for (let x = M; x < img.width - M; x++) {
    const i = (M * img.width + x) * 4;
    const key = `${img.data[i]},${img.data[i + 1]},${img.data[i + 2]}`;
    counts.set(key, (counts.get(key) ?? 0) + 1);
  }
  const [best] = [...counts.entries()].sort((a, b) => b[1] - a[1]);
  return best[0].split(',').map(Number);
}

/** The first row (from the top) with a pixel off the background `bg`, or `height`. */
function topRow(img, bg, tol = 24) {
  for (let y = M; y < img.height - M; y++) {
    for (let x = M; x < img.width - M; x++) {
      const i = (y * img.width + x) * 4;
      if (Math.abs(img.data[i] - bg[0]) > tol || Math.abs(img.data[i + 1] - bg[1]) > tol || Math.abs(img.data[i + 2] - bg[2]) > tol) return y;
    }
  }
  return img.height;
}

/** Pixels above row `row` off the background `bg`. */
function above(img, bg, row, tol = 24) {
  let n = 0;
  for (let y = M; y < row; y++) {
    for (let x = M; x < img.width - M; x++) {
      const i = (y * img.width + x) * 4;
      if (Math.abs(img.data[i] - bg[0]) > tol || Math.abs(img.data[i + 1] - bg[1]) > tol || Math.abs(img.data[i + 2] - bg[2]) > tol) n++;
    }
  }
  return n;
}

for (const backend of ['webgl', 'webgpu']) {
  test(`${backend}: seen level with the model, debris flies above the intact model's top at 0.28 s`, async () => {
    const { p, problems } = await widgetPage(browser.ctx, browser.url);
    const info = await p.evaluate(async (b) => {
      const w = await makeWidget({ id: 'w', backend: b, pieces: '86', show: 'cracks ground', follow: 'off' });
      const { boundsMin, boundsMax } = w.modelInfo;
      const c = w.view.camera();
      // The eye at the model's mid-height: target.y + distance · sin(pitch) = mid.
      const mid = 0.5 * (boundsMin[1] + boundsMax[1]);
      const pitch = Math.asin(Math.max(-1, Math.min(1, (mid - c.target[1]) / c.distance)));
      w.view.orbit(0, (pitch - c.pitch) / 0.008);
      await frames(w, 3);
      return { pitch, now: w.view.camera().pitch, scale: w.stats.modelTimeScale, following: w.stats.following };
    }, backend);
    assert.ok(Math.abs(info.now - info.pitch) < 1e-3, JSON.stringify(info));
    assert.equal(info.following, false);
    const w = p.locator('#w');
    const before = decodePng(await w.screenshot());
    const bg = background(before);
    await writeFile(`target/artifacts/e2e-look-${backend}-before.png`, await w.screenshot());
    const top = topRow(before, bg);
    assert.ok(top > 10 && top < before.height / 2, `the intact model's top is drawn at row ${top}`);
    // 0.28 s (× the model's time scale) in fixed steps, then a drawn frame.
    const reached = await p.evaluate(async (t) => {
      const w = document.getElementById('w');
      w.detonate();
      w.pause();
      const tau = w.effectiveParams.tau;
      for (let i = 0; i < Math.round(t / tau); i++) w.step();
      await until(() => Math.abs(w.stats.stateTime - w.stats.time) < 1e-6, 30_000);
      await frames(w, 3);
      return w.stats.time;
    }, 0.28 * info.scale);
    assert.ok(Math.abs(reached - 0.28 * info.scale) < 0.011 * info.scale, `reached ${reached}`);
    const after = decodePng(await w.screenshot());
    await writeFile(`target/artifacts/e2e-look-${backend}.png`, await w.screenshot());
    const flying = above(after, bg, top);
    assert.ok(flying > 50, `${flying} pixels above row ${top} at 0.28 s`);
    assert.deepEqual(problems, []);
    await p.close();
  });
}
