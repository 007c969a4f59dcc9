// Browser benchmark (`make bench`): sizes of the shipped wasm builds (www/pkg: WebGL2 only,
// which the `wasm_webgl_*` keys also name; www/pkg-webgpu: WebGPU only;
// www/pkg-core: the loading worker's),
// time to the first frame, and
// the core's workloads in wasm, in headless Chromium on this machine. Writes
// target/bench-browser.json, which scripts/bench_summary.py merges into the summary.
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import zlib, { gzipSync, brotliCompressSync } from 'node:zlib';
import { serve, launch, widgetPage, defineFromModule } from './browser.mjs';
import { traceMainThread, mainThreadTasks } from './lib/trace.mjs';

const wasm = await readFile('www/pkg/blastfield_bg.wasm');
const sizes = (bytes) => ({
  raw: bytes.length,
  gzip: gzipSync(bytes, { level: 9 }).length,
  brotli: brotliCompressSync(bytes, { params: { [zlib.constants.BROTLI_PARAM_QUALITY]: 11 } }).length,
});
const webgl = sizes(wasm);
const webgpu = sizes(await readFile('www/pkg-webgpu/blastfield_bg.wasm'));
const core = sizes(await readFile('www/pkg-core/blastfield_bg.wasm'));
const out = {
  wasm_bytes: webgl.raw, wasm_gzip_bytes: webgl.gzip, wasm_brotli_bytes: webgl.brotli,
  wasm_webgl_bytes: webgl.raw, wasm_webgl_gzip_bytes: webgl.gzip,
  wasm_webgpu_bytes: webgpu.raw, wasm_webgpu_gzip_bytes: webgpu.gzip, wasm_webgpu_brotli_bytes: webgpu.brotli,
  wasm_core_bytes: core.raw, wasm_core_gzip_bytes: core.gzip,
};
const srv = await serve('www');
const ctx = await launch();
try {
  // In a running browser: a blank page makes a WebGL2 context first, as any earlier page
  // would have (the WebGPU page below comes second, so it always met one; the first frame in
  // a browser just started is measured at the end).
  const blank = await ctx.newPage();
  await blank.evaluate(() => {
    const gl = document.createElement('canvas').getContext('webgl2');
    gl.clear(gl.COLOR_BUFFER_BIT);
    gl.finish();
  });
  await blank.close();
  const page = await ctx.newPage();
  await page.goto(`${srv.url}?backend=webgl`);
  await page.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
  Object.assign(out, await firstFrameParts(page, ''));
  // The same on the default URL, where WebGPU works: the WebGPU-only build.
  const auto = await ctx.newPage();
  await auto.goto(srv.url);
  await auto.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
  Object.assign(out, await firstFrameParts(auto, '_webgpu'));
  const drawn = await auto.evaluate(() => window.blastfield.view.stats().backend);
  if (drawn !== 'webgpu') throw new Error(`first_frame_ms_webgpu: the default page drew with ${drawn}`);
  await auto.close();
  out.wasm_memory_after_start_mb = await page.evaluate(async () =>
    +((await (await import('./pkg/blastfield.js')).default()).memory.buffer.byteLength / 1048576).toFixed(1));
  const r = await page.evaluate(async () => {
    // The benchmark build (`make web-bench`): the shipped one exports no benchmarks.
    const m = await import('./pkg-bench/blastfield.js');
    await m.default();
    const res = {};
    const median = (f, k) => { const xs = Array.from({ length: k }, f).sort((a, b) => a - b); return xs[k >> 1]; };
    // Each field figure the median of five rounds (three at 129³), each round a fresh warm
    // field, as the native criterion figures are taken warm: the first round can still run
    // before V8's optimising tier.
    res.wasm_douglas_step_ms_21 = median(() => m.bench_douglas(21, 200), 5);
    res.wasm_douglas_step_ms_65 = median(() => m.bench_douglas(65, 20), 5);
    res.wasm_douglas_step_ms_129 = median(() => m.bench_douglas(129, 4), 3);
    res.wasm_explicit_sweep_ms_65 = median(() => m.bench_explicit_sweep(65, 50), 5);
    res.wasm_paper_scene_step_ms = m.bench_paper_scene(200);
    // The first cut in the instance (its memory grown, V8's optimising tier not yet in), then
    // the median of five more (as the native criterion figure, warm).
    res.wasm_fracture_teapot_86_first_ms = m.bench_fracture_teapot(86);
    res.wasm_fracture_teapot_86_ms = median(() => m.bench_fracture_teapot(86), 5);
    res.wasm_fracture_teapot_1000_ms = median(() => m.bench_fracture_teapot(1000), 3);
    let best = 0;
    for (const n of [1000, 2000, 5000, 10000, 20000, 50000, 100000, 200000]) {
      const ms = m.bench_fragments_step(n);
      res[`wasm_fragments_step_ms_${n}`] = ms;
      if (ms <= 4) best = n; else break;
    }
    res.wasm_max_fragments_within_4ms = best;
    res.wasm_particles_step_ms_20000 = median(() => m.bench_particles_step(20000), 5);
    // The Douglas step in compute shaders on Chromium's WebGPU (SwiftShader here: recorded, not
    // judged), the read-back that waits for it included.
    for (const [n, steps] of [[65, 20], [129, 5]]) {
      const [ms, adapter] = await m.bench_gpu_douglas(n, steps);
      res[`wasm_gpu_douglas_step_ms_${n}`] = ms;
      res.wasm_gpu_adapter = adapter;
    }
    return res;
  });
  Object.assign(out, r);
  // The main thread's work per frame, the model still vs exploding (Chromium's trace), on
  // WebGL2 (the blast stepped in the step worker) and WebGPU (in compute shaders), the teapot
  // at the defaults and in 10,000 pieces.
  // Without the smoke and dust (`particles` 0: the flash and the fireball only), as these keys
  // were first measured; then as the page opens, with them (on WebGL2 stepped in the step
  // worker, their rows in each reply; on WebGPU in a compute pass beside the GPU solver's).
  Object.assign(out, await frameCost(ctx, '?backend=webgl&p.particles=0', '', 4));
  Object.assign(out, await frameCost(ctx, '?p.particles=0', '_webgpu', 4));
  Object.assign(out, await frameCost(ctx, '?backend=webgl&pieces=10000&p.particles=0', '_10000', 8));
  Object.assign(out, await frameCost(ctx, '?backend=webgl', '_effects', 4));
  Object.assign(out, await frameCost(ctx, '', '_effects_webgpu', 4));
  // The page stops drawing (paused, camera still) so that it does not share the GPU process
  // with what follows.
  await page.evaluate(() => window.blastfield.view.set_paused(true));
  Object.assign(out, await restoration(ctx));
  Object.assign(out, await workerRecuts(page));
  // The teapot replaced by a 1 M-triangle model in the worker (the old scene a teapot: a
  // million triangles drawn by SwiftShader hold the GPU process, and with it the page, for
  // seconds per frame), the teapot back, then the same model in place.
  Object.assign(out, await workerLoad(page));
  await page.evaluate(async () => { await document.querySelector('blast-view').load(null); window.blastfield.view.set_paused(true); });
  Object.assign(out, await workerBake(ctx, page));
  Object.assign(out, await memory(page));
} finally {
  await ctx.close();
}
// The first frame in a browser that has just started: its first WebGL2 context starts the GPU
// process's GL stack (ANGLE on SwiftShader here, 100–200 ms on this VM), which a page opened in
// a running browser does not pay.
try {
  const cold = await launch();
  try {
    const page = await cold.newPage();
    await page.goto(`${srv.url}?backend=webgl`);
    await page.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
    const parts = await firstFrameParts(page, '');
    out.first_frame_ms_cold_browser = parts.first_frame_ms;
    out.first_frame_context_ms_cold_browser = parts.first_frame_context_ms;
  } finally {
    await cold.close();
  }
} finally {
  await srv.close();
}
/**
 * The first frame (page load → the teapot drawn, whole) and `ready` (its cut in), and where
 * the time goes, from the widget's performance marks (ms): until its wasm build is
 * instantiated (the page, the scripts and the wasm fetched and compiled), then making the GPU
 * context (adapter, device, pipelines), building the teapot whole, drawing it, and the cut
 * (made on the page's thread after the first frame, then uploaded).
 */
async function firstFrameParts(page, suffix) {
  const at = await page.evaluate(() => Object.fromEntries(performance.getEntriesByType('mark')
    .filter((m) => m.name.startsWith('blast-view:')).map((m) => [m.name.slice('blast-view:'.length), m.startTime])));
  for (const k of ['wasm', 'context', 'model', 'first-frame', 'ready']) if (!(k in at)) throw new Error(`no blast-view:${k} mark`);
  return {
    [`first_frame_ms${suffix}`]: Math.round(at['first-frame']),
    [`ready_ms${suffix}`]: Math.round(at.ready),
    [`first_frame_wasm_ms${suffix}`]: Math.round(at.wasm),
    [`first_frame_context_ms${suffix}`]: Math.round(at.context - at.wasm),
    [`first_frame_model_ms${suffix}`]: Math.round(at.model - at.context),
    [`first_frame_draw_ms${suffix}`]: Math.round(at['first-frame'] - at.model),
  };
}

/**
 * What the page's main thread spends per frame on the demo page at `query` (ms), from
 * Chromium's trace of the renderer's main thread (every task, whatever ran it: the widget's
 * frame, the step worker's replies, the GC), not the widget's own timer: for `seconds` of the
 * unbroken model and while the blast runs (from the detonation until it settles, `seconds` at
 * most), the camera turning every frame in both, so that every frame is drawn; per frame and
 * as a share of the time. Also the longest task while the blast ran, and the delay of the
 * state the page holds: for each frame, how many frames later it reached the time that frame
 * asked for (the step worker's transforms are drawn from it; the GPU solver draws its own
 * buffers, and this is the lag of its read-back, which stats and picking use). (SwiftShader draws this VM's
 * frames: a few a second, a frame every few seconds in 10,000 pieces; BENCHMARKS.md.)
 */
async function frameCost(ctx, query, suffix, seconds) {
  const page = await ctx.newPage();
  try {
    await page.goto(`${srv.url}${query}`);
    await page.waitForFunction(() => window.blastfield.ready, null, { timeout: 120_000 });
    await page.evaluate(() => {
      const view = window.blastfield.view;
      const el = document.querySelector('blast-view');
      const b = (window.bench = { frames: 0, seen: [], blast: false, spinning: true });
      const spin = () => {
        if (!b.spinning) return;
        view.orbit(0.5, 0);
        b.frames++;
        const s = el.stats;
        if (b.blast) b.seen.push([s.time, s.stateTime]);
        requestAnimationFrame(spin);
      };
      requestAnimationFrame(spin);
    });
    const marked = (name, also) => page.evaluate(([name, also]) => {
      if (also === 'detonate') { window.bench.blast = true; window.blastfield.view.detonate(); }
      performance.mark(name);
      return window.bench.frames;
    }, [name, also]);
    const frames = {};
    const events = await traceMainThread(ctx, page, async () => {
      await page.waitForTimeout(500);
      frames.still = -(await marked('still-from'));
      await page.waitForTimeout(seconds * 1000);
      frames.still += await marked('still-to');
      frames.blast = -(await marked('blast-from', 'detonate'));
      await page.waitForFunction(([t0, ms]) => document.querySelector('blast-view').stats.settled || performance.now() - t0 > ms,
        [await page.evaluate(() => performance.now()), seconds * 1000], { polling: 100, timeout: 60_000 });
      frames.blast += await marked('blast-to');
    });
    const seen = await page.evaluate(() => { window.bench.spinning = false; return window.bench.seen; });
    const still = mainThreadTasks(events, 'still-from', 'still-to');
    const blast = mainThreadTasks(events, 'blast-from', 'blast-to');
    if (frames.still < 2 || frames.blast < 2) throw new Error(`frameCost${suffix}: ${frames.still} and ${frames.blast} frames`);
    const delays = [];
    for (let i = 0; i < seen.length; i++) {
      const j = seen.findIndex(([, drawn], k) => k >= i && drawn >= seen[i][0] - 1e-9);
      if (j >= 0) delays.push(j - i);
    }
    const perFrame = (w, n) => w.busyMs / n;
    const delay = delays.length ? {
      [`transform_delay_frames_max${suffix}`]: Math.max(...delays),
      [`transform_delay_frames_mean${suffix}`]: delays.reduce((x, y) => x + y, 0) / delays.length,
    } : {};
    return {
      ...delay,
      [`static_frame_busy_ms${suffix}`]: perFrame(still, frames.still),
      [`exploding_frame_busy_ms${suffix}`]: perFrame(blast, frames.blast),
      [`exploding_over_static_frame_ratio${suffix}`]: perFrame(blast, frames.blast) / perFrame(still, frames.still),
      [`longest_main_thread_task_ms_during_blast${suffix}`]: blast.longestMs,
      [`main_thread_busy_share_static${suffix}`]: still.busyMs / still.windowMs,
      [`main_thread_busy_share_during_blast${suffix}`]: blast.busyMs / blast.windowMs,
      [`blast_frames_per_s${suffix}`]: frames.blast / (blast.windowMs / 1000),
    };
  } finally {
    await page.close();
  }
}

/**
 * How long a widget takes from the loss of its GPU context (as recovery.test.mjs causes it) to
 * drawing the same paused blast again (gpu-restored): the median of 5 losses per backend, on a
 * 20-piece teapot after 0.05 s of blast. Target ≤ 2000 ms.
 */
async function restoration(ctx) {
  const res = {};
  for (const backend of ['webgl', 'webgpu']) {
    const { p, problems } = await widgetPage(ctx, srv.url);
    const ms = await p.evaluate(async (backend) => {
      const w = await makeWidget({ backend, pieces: '20' });
      w.detonate();
      await until(() => w.stats.time > 0.05, 60_000);
      w.pause();
      const xs = [];
      for (let i = 0; i < 5; i++) {
        xs.push((await loseGpu(w)).ms);
        await frames(w, 2);
      }
      return xs.sort((a, b) => a - b)[2];
    }, backend);
    if (problems.length) throw new Error(`restoring ${backend}: ${problems.join('; ')}`);
    res[`gpu_restore_ms_${backend}`] = Math.round(ms);
    await p.close();
  }
  return res;
}

/**
 * The page instance's wasm memory (it only grows, so each figure is also the peak so far; the
 * figure after start is taken when the page is ready): after 5, 50 and 150 re-cuts of the teapot at
 * 86 pieces, in place (the 1 M-triangle model's peak is taken by workerLoad, as the widget
 * loads it).
 */
async function memory(page) {
  return page.evaluate(async () => {
    const mb = (x) => +(x / 1048576).toFixed(1);
    const wasm = await (await import('./pkg/blastfield.js')).default();
    const now = () => wasm.memory.buffer.byteLength;
    const view = window.blastfield.view;
    const res = {};
    for (let i = 1; i <= 150; i++) {
      view.set_pieces(86, 1, false);
      if (i === 5) res.wasm_memory_after_5_recuts_mb = mb(now());
      if (i === 50) res.wasm_memory_after_50_recuts_mb = mb(now());
    }
    res.wasm_memory_after_150_recuts_mb = mb(now());
    res.wasm_memory_growth_50_to_150_recuts_mb = +(res.wasm_memory_after_150_recuts_mb - res.wasm_memory_after_50_recuts_mb).toFixed(1);
    res.wasm_memory_growth_5_to_50_recuts_mb = +(res.wasm_memory_after_50_recuts_mb - res.wasm_memory_after_5_recuts_mb).toFixed(1);
    return res;
  });
}

/**
 * 50 re-cuts of the page's teapot at 86 pieces as the widget does them: cut in the loading
 * worker, installed in the page's instance. The memory of each instance after the 5th and the
 * 50th (target: ≤ 4 MB of growth in between, in each).
 */
async function workerRecuts(page) {
  return page.evaluate(async () => {
    const mb = (x) => +(x / 1048576).toFixed(1);
    const el = document.querySelector('blast-view');
    const pageMemory = (await (await import('./pkg/blastfield.js')).default()).memory;
    const worker = () => customElements.get('blast-view').workerMemoryBytes;
    const res = {};
    for (let i = 1; i <= 50; i++) {
      await el.recut({ pieces: 86, seed: 1 });
      if (i === 5) [res.wasm_memory_page_after_5_worker_recuts_mb, res.wasm_memory_worker_after_5_recuts_mb] = [mb(pageMemory.buffer.byteLength), mb(worker())];
    }
    res.wasm_memory_page_after_50_worker_recuts_mb = mb(pageMemory.buffer.byteLength);
    res.wasm_memory_worker_after_50_recuts_mb = mb(worker());
    res.wasm_memory_page_growth_5_to_50_worker_recuts_mb = +(res.wasm_memory_page_after_50_worker_recuts_mb - res.wasm_memory_page_after_5_worker_recuts_mb).toFixed(1);
    res.wasm_memory_worker_growth_5_to_50_recuts_mb = +(res.wasm_memory_worker_after_50_recuts_mb - res.wasm_memory_worker_after_5_recuts_mb).toFixed(1);
    return res;
  });
}

/** The Download button's bake (3 s at 30 fps of the page's teapot, cut as the page cuts it)
 *  in the loading worker, while the page's blast runs: how long until the .glb is in hand, and
 *  the page's longest task meanwhile (ms), from Chromium's trace (a `longtask` observer sees
 *  only tasks over 50 ms, the target itself). */
async function workerBake(ctx, page) {
  let result;
  const events = await traceMainThread(ctx, page, async () => {
    result = await page.evaluate(async () => {
      const el = document.querySelector('blast-view');
      el.view.set_paused(false);
      el.detonate();
      await new Promise((res) => setTimeout(res, 0));
      performance.mark('bake-from');
      const t0 = performance.now();
      const blob = await el.bake(3, 30);
      const ms = performance.now() - t0;
      performance.mark('bake-to');
      el.view.set_paused(true);
      return { worker_bake_teapot_3s_ms: Math.round(ms), worker_bake_teapot_3s_bytes: blob.size };
    });
  });
  const tasks = mainThreadTasks(events, 'bake-from', 'bake-to');
  return { ...result, worker_bake_teapot_3s_longest_task_ms: Math.round(tasks.longestMs) };
}

/**
 * The 1 M-triangle model loaded as the widget loads it: parsed and cut in the loading worker,
 * copied in and uploaded a slice at a time. How long until load() resolves (the model uploaded)
 * and until it is drawn, how many frames the page drew meanwhile, its longest main-thread task
 * until load() resolved and after (longtask entries: 0 means none over 50 ms; target 0), the
 * worker's memory after the cut (its peak; target ≤ 512 MB) and the page's once the model is
 * in and drawn (its peak: the cut copied in beside the old scene; target ≤ 512 MB).
 */
async function workerLoad(page) {
  await defineFromModule(page, 'grid-glb.mjs', 'gridGlb');
  // Made in a task of its own: generating the file is the test's work, not the load's.
  await page.evaluate(() => { window.bigGlb = gridGlb(708); });
  return page.evaluate(async () => {
    const mb = (x) => +(x / 1048576).toFixed(1);
    const el = document.querySelector('blast-view');
    const glb = window.bigGlb;
    delete window.bigGlb;
    const tasks = [];
    const obs = new PerformanceObserver((list) => { for (const e of list.getEntries()) tasks.push([e.startTime, e.duration]); });
    obs.observe({ type: 'longtask' });
    let frames = 0;
    const count = () => { frames++; };
    el.addEventListener('frame', count);
    el.view.set_paused(false);
    // The load starts in a fresh task: only tasks from then on are counted.
    await new Promise((res) => setTimeout(res, 0));
    const t0 = performance.now();
    const info = await el.load(glb);
    const loaded = performance.now() - t0;
    const end = performance.now();
    const drawn0 = el.stats.framesDrawn;
    await new Promise((res) => {
      const k = () => { el.view.orbit(0.5, 0); if (el.stats.framesDrawn > drawn0 + 1 || performance.now() - t0 > 120_000) res(); else requestAnimationFrame(k); };
      requestAnimationFrame(k);
    });
    const drawn = performance.now() - t0;
    const pageMemory = (await (await import('./pkg/blastfield.js')).default()).memory.buffer.byteLength;
    await new Promise((res) => setTimeout(res, 200));
    obs.disconnect();
    el.removeEventListener('frame', count);
    return {
      worker_load_1m_tris_ms: Math.round(loaded),
      worker_load_1m_tris_drawn_ms: Math.round(drawn),
      worker_load_1m_tris_frames: frames,
      // Until load() resolved: read, cut, copied in, checked, simulated, uploaded. After
      // that SwiftShader draws a million triangles at seconds a frame and holds the page.
      worker_load_1m_tris_longest_task_ms: Math.round(Math.max(0, ...tasks.filter(([t]) => t >= t0 - 1 && t < end).map(([, d]) => d))),
      worker_load_1m_tris_longest_task_after_ms: Math.round(Math.max(0, ...tasks.filter(([t]) => t >= end).map(([, d]) => d))),
      worker_load_1m_tris_triangles: info.triangles,
      wasm_memory_worker_peak_1m_tris_mb: mb(customElements.get('blast-view').workerMemoryBytes),
      wasm_memory_peak_1m_tris_mb: mb(pageMemory),
      wasm_memory_1m_tris_triangles: info.triangles,
    };
  });
}

for (const k of Object.keys(out)) if (typeof out[k] === 'number' && !Number.isInteger(out[k])) out[k] = +out[k].toFixed(4);
await mkdir(process.env.CARGO_TARGET_DIR || 'target', { recursive: true });
await writeFile(`${process.env.CARGO_TARGET_DIR || 'target'}/bench-browser.json`, JSON.stringify(out, null, 2) + '\n');
console.log(JSON.stringify(out, null, 2));
