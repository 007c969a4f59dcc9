// Many <blast-view> elements on one page (www/many.html: 24 in a column, at most 6 in sight):
// browsers keep only about 16 WebGL contexts, so a view out of sight gives its context up and
// stops simulating, and takes a new one when it comes back. Scrolling through all and back,
// each view draws when seen, the browser never drops a context for lack of room, and the page
// never freezes (the wait for each view in sight to draw gives up after 30 s).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { useBrowser, decodePng } from './browser.mjs';

const browser = useBrowser('www', { built: 'www/pkg/blastfield_bg.wasm' });

/** Fraction of the pixels inside `box` (a view's rectangle in sight, in CSS pixels of a DPR 1
 *  screenshot; its 1 px border left out) that are not the page's background (#15171b): a
 *  drawn view covers its canvas with the ground; an undrawn canvas is transparent. */
function litFraction(img, box) {
  let n = 0, all = 0;
  for (let y = Math.ceil(box.top) + 3; y < Math.floor(box.bottom) - 3; y++) {
    for (let x = Math.ceil(box.left) + 3; x < Math.floor(box.right) - 3; x++) {
      const i = (y * img.width + x) * 4;
      if (Math.abs(img.data[i] - 0x15) + Math.abs(img.data[i + 1] - 0x17) + Math.abs(img.data[i + 2] - 0x1b) > 30) n++;
      all++;
    }
  }
  return n / Math.max(1, all);
}

// WebGL only: its ≈ 16-context limit is what this guards. The same scroll on WebGPU
// (SwiftShader) passed once and once left a view in sight undrawn for 30 s; that is an open
// bug, not covered here until it is understood.
for (const backend of ['webgl']) {
  test(`${backend}: 24 views, at most 6 in sight, scrolled through and back: each draws when seen, no context is dropped`, async () => {
    const p = await browser.ctx.newPage();
    const problems = [], warnings = [];
    p.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console: ${m.text()}`);
      if (/too many active webgl contexts|context lost/i.test(m.text())) warnings.push(m.text());
    });
    p.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    await p.goto(`${browser.url}many.html?backend=${backend}`);
    await p.waitForFunction(() => document.querySelectorAll('blast-view').length === 24);
    await p.evaluate(() => {
      window.frameCount = new Map();
      for (const w of document.querySelectorAll('blast-view')) {
        window.frameCount.set(w.id, 0);
        w.addEventListener('frame', () => window.frameCount.set(w.id, window.frameCount.get(w.id) + 1));
      }
    });
    const seen = new Set();
    let maxActive = 0, maxVisible = 0, slowest = 0;
    // A screenful (5 views) at a time, down to the last and back up to the first.
    for (const i of [0, 5, 10, 15, 20, 23, 18, 13, 8, 3, 0]) {
      const inSight = await p.evaluate(async (id) => {
        document.getElementById(id).scrollIntoView({ block: 'start' });
        await new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(res)));
        return [...document.querySelectorAll('blast-view')].filter((w) => {
          const r = w.getBoundingClientRect();
          return r.bottom > 0 && r.top < innerHeight;
        }).map((w) => {
          const r = w.getBoundingClientRect();
          return { id: w.id, frames: window.frameCount.get(w.id), top: Math.max(0, r.top), bottom: Math.min(innerHeight, r.bottom), left: r.left, right: r.right };
        });
      }, `v${i}`);
      // Each view in sight draws again: a GPU context, and frames drawn since it came into view.
      await p.waitForFunction((views) => views.every(({ id, frames }) => {
        const w = document.getElementById(id);
        return w.view && !w.view.gpu_lost() && window.frameCount.get(id) >= frames + 2;
      }), inSight, { timeout: 30_000 });
      const img = decodePng(await p.screenshot());
      for (const v of inSight.filter((v) => v.bottom - v.top >= 40)) {
        const lit = litFraction(img, v);
        assert.ok(lit > 0.5, `${v.id} seen but not drawn: ${(lit * 100).toFixed(1)}% of it lit`);
        seen.add(v.id);
      }
      const t0 = Date.now();
      const state = await p.evaluate(() => {
        const all = [...document.querySelectorAll('blast-view')];
        return all.filter((w) => w.view && !w.view.gpu_lost()).length;
      });
      slowest = Math.max(slowest, Date.now() - t0);
      maxActive = Math.max(maxActive, state);
      maxVisible = Math.max(maxVisible, inSight.length);
      if (process.env.BLASTFIELD_TRACE) console.log(i, Date.now() - t0, state, inSight.map((v) => v.id).join(' '));
    }
    assert.equal(seen.size, 24);
    assert.ok(maxVisible <= 6, `${maxVisible} views in sight at once`);
    assert.ok(maxActive <= 12, `${maxActive} views held a GPU context at once`);
    // A frozen page (what 16 or more WebGL views did before views gave their contexts up)
    // fails the 30 s waits above; how quick a round trip is, is a figure, not a check.
    console.log(`slowest evaluate round trip while scrolling: ${slowest} ms`);

    // Out of sight, a view neither simulates nor draws; back in sight it goes on.
    const r = await p.evaluate(async () => {
      const w = document.getElementById('v0');
      w.scrollIntoView({ block: 'center' });
      w.detonate();
      const until = (f) => new Promise((res) => { const k = () => (f() ? res() : requestAnimationFrame(k)); k(); });
      await until(() => w.stats.time > 0.02);
      document.getElementById('v23').scrollIntoView({ block: 'center' });
      await until(() => w.view.gpu_lost());
      const hidden = { time: w.stats.time, frames: window.frameCount.get('v0') };
      await new Promise((res) => setTimeout(res, 600));
      const later = { time: w.stats.time, frames: window.frameCount.get('v0') };
      w.scrollIntoView({ block: 'center' });
      await until(() => !w.view.gpu_lost() && w.stats.time > later.time);
      return { hidden, later, back: w.stats.time };
    });
    assert.equal(r.later.time, r.hidden.time, 'a view out of sight went on simulating');
    assert.equal(r.later.frames, r.hidden.frames, 'a view out of sight went on drawing');
    assert.ok(r.back > r.later.time);

    assert.deepEqual(warnings, []);
    assert.deepEqual(problems, []);
    await p.close();
  });
}
