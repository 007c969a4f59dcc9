// Browser benchmark (`make bench`): sizes of the shipped wasm builds (www/pkg: WebGPU + the
// WebGL2 fallback, which the `wasm_webgl_*` keys also name; www/pkg-webgpu: WebGPU only),
// time to the first frame, and
// the core's workloads in wasm, in headless Chromium on this machine. Writes
// target/bench-browser.json, which scripts/bench_summary.py merges into the summary.
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import zlib, { gzipSync, brotliCompressSync } from 'node:zlib';
import { serve, launch, widgetPage } from './browser.mjs';

const wasm = await readFile('www/pkg/blastfield_bg.wasm');
const sizes = (bytes) => ({
  raw: bytes.length,
  gzip: gzipSync(bytes, { level: 9 }).length,
  brotli: brotliCompressSync(bytes, { params: { [zlib.constants.BROTLI_PARAM_QUALITY]: 11 } }).length,
});
const both = sizes(wasm);
const webgpu = sizes(await readFile('www/pkg-webgpu/blastfield_bg.wasm'));
const out = {
  wasm_bytes: both.raw, wasm_gzip_bytes: both.gzip, wasm_brotli_bytes: both.brotli,
  wasm_webgl_bytes: both.raw, wasm_webgl_gzip_bytes: both.gzip,
  wasm_webgpu_bytes: webgpu.raw, wasm_webgpu_gzip_bytes: webgpu.gzip, wasm_webgpu_brotli_bytes: webgpu.brotli,
};
const srv = await serve('www');
const ctx = await launch();
try {
  const page = await ctx.newPage();
  await page.goto(`${srv.url}?backend=webgl`);
  await page.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
  out.first_frame_ms = Math.round(await page.evaluate(() => window.blastfield.firstFrameMs));
  Object.assign(out, await firstFrameParts(page, ''));
  // The same on the default URL, where WebGPU works: the WebGPU-only build.
  const auto = await ctx.newPage();
  await auto.goto(srv.url);
  await auto.waitForFunction(() => window.blastfield.ready, null, { timeout: 90_000 });
  out.first_frame_ms_webgpu = Math.round(await auto.evaluate(() => window.blastfield.firstFrameMs));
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
    res.wasm_douglas_step_ms_21 = m.bench_douglas(21, 200);
    res.wasm_douglas_step_ms_65 = m.bench_douglas(65, 20);
    res.wasm_explicit_sweep_ms_65 = m.bench_explicit_sweep(65, 50);
    res.wasm_paper_scene_step_ms = m.bench_paper_scene(200);
    res.wasm_fracture_teapot_86_ms = m.bench_fracture_teapot(86);
    res.wasm_fracture_teapot_1000_ms = m.bench_fracture_teapot(1000);
    let best = 0;
    for (const n of [1000, 2000, 5000, 10000, 20000, 50000, 100000, 200000]) {
      const ms = m.bench_fragments_step(n);
      res[`wasm_fragments_step_ms_${n}`] = ms;
      if (ms <= 4) best = n; else break;
    }
    res.wasm_max_fragments_within_4ms = best;
    return res;
  });
  Object.assign(out, r);
  // Frame cost while exploding vs the same unbroken teapot, same page, same run (CPU time of
  // the per-frame call, averaged over 2 s each). The camera turns a little every frame in
  // both, so that every frame is drawn (a still teapot is not redrawn at all).
  await page.evaluate(() => {
    window.spinning = true;
    const spin = () => { if (!window.spinning) return; window.blastfield.view.orbit(0.5, 0); requestAnimationFrame(spin); };
    requestAnimationFrame(spin);
  });
  const sample = async () => {
    await page.waitForTimeout(400);
    const xs = [];
    for (let i = 0; i < 16; i++) { await page.waitForTimeout(100); xs.push(await page.evaluate(() => window.blastfield.view.stats().frameMs)); }
    return xs.reduce((a, b) => a + b, 0) / xs.length;
  };
  const still = await sample();
  await page.evaluate(() => window.blastfield.view.detonate());
  const exploding = await sample();
  out.static_frame_ms = still;
  out.exploding_frame_ms = exploding;
  out.exploding_over_static_frame_ratio = exploding / still;
  // The page stops drawing (paused, camera still) so that it does not share the GPU process
  // with what follows.
  await page.evaluate(() => { window.spinning = false; window.blastfield.view.set_paused(true); });
  Object.assign(out, await restoration(ctx));
  // Last: it replaces the teapot by a 1 M-triangle model.
  Object.assign(out, await memory(page));
} finally {
  await ctx.close();
  await srv.close();
}
/**
 * Where the first frame's time goes, from the widget's performance marks (ms): until its wasm
 * build is instantiated (the page, the scripts and the wasm fetched and compiled), then making
 * the GPU context (adapter, device, pipelines), building and cutting the teapot, and drawing.
 */
async function firstFrameParts(page, suffix) {
  const at = await page.evaluate(() => Object.fromEntries(performance.getEntriesByType('mark')
    .filter((m) => m.name.startsWith('blast-view:')).map((m) => [m.name.slice('blast-view:'.length), m.startTime])));
  for (const k of ['wasm', 'context', 'cut', 'first-frame']) if (!(k in at)) throw new Error(`no blast-view:${k} mark`);
  return {
    [`first_frame_wasm_ms${suffix}`]: Math.round(at.wasm),
    [`first_frame_context_ms${suffix}`]: Math.round(at.context - at.wasm),
    [`first_frame_cut_ms${suffix}`]: Math.round(at.cut - at.context),
    [`first_frame_draw_ms${suffix}`]: Math.round(at['first-frame'] - at.cut),
  };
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
 * 86 pieces, and after a 1 M-triangle model (a 708 × 708 grid as a .glb built here) loads and
 * cuts.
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
    const n = 708; // (n - 1)² × 2 ≈ 1 M triangles
    const pos = new Float32Array(n * n * 3);
    for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
      const k = 3 * (j * n + i);
      pos[k] = i / (n - 1); pos[k + 1] = 0.05 * Math.sin(i * 0.05) * Math.cos(j * 0.05); pos[k + 2] = j / (n - 1);
    }
    const idx = new Uint32Array((n - 1) * (n - 1) * 6);
    let o = 0;
    for (let j = 0; j < n - 1; j++) for (let i = 0; i < n - 1; i++) {
      const a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      idx.set([a, c, b, b, c, d], o); o += 6;
    }
    const bin = new Uint8Array(pos.byteLength + idx.byteLength);
    bin.set(new Uint8Array(pos.buffer), 0);
    bin.set(new Uint8Array(idx.buffer), pos.byteLength);
    const json = JSON.stringify({
      asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }],
      meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1 }] }],
      buffers: [{ byteLength: bin.byteLength }],
      bufferViews: [{ buffer: 0, byteLength: pos.byteLength }, { buffer: 0, byteOffset: pos.byteLength, byteLength: idx.byteLength }],
      accessors: [
        { bufferView: 0, componentType: 5126, count: n * n, type: 'VEC3', min: [0, -0.05, 0], max: [1, 0.05, 1] },
        { bufferView: 1, componentType: 5125, count: idx.length, type: 'SCALAR' },
      ],
    });
    const pad = (len) => (4 - (len % 4)) % 4;
    const jsonBytes = new TextEncoder().encode(json + ' '.repeat(pad(json.length)));
    const total = 12 + 8 + jsonBytes.length + 8 + bin.length;
    const glb = new Uint8Array(total);
    const dv = new DataView(glb.buffer);
    dv.setUint32(0, 0x46546c67, true); dv.setUint32(4, 2, true); dv.setUint32(8, total, true);
    dv.setUint32(12, jsonBytes.length, true); dv.setUint32(16, 0x4e4f534a, true); glb.set(jsonBytes, 20);
    const b0 = 20 + jsonBytes.length;
    dv.setUint32(b0, bin.length, true); dv.setUint32(b0 + 4, 0x004e4942, true); glb.set(bin, b0 + 8);
    const info = view.load_gltf('grid-1m.glb', glb, [], []);
    res.wasm_memory_peak_1m_tris_mb = mb(now());
    res.wasm_memory_1m_tris_triangles = info.triangles;
    return res;
  });
}

for (const k of Object.keys(out)) if (typeof out[k] === 'number' && !Number.isInteger(out[k])) out[k] = +out[k].toFixed(4);
await mkdir(process.env.CARGO_TARGET_DIR || 'target', { recursive: true });
await writeFile(`${process.env.CARGO_TARGET_DIR || 'target'}/bench-browser.json`, JSON.stringify(out, null, 2) + '\n');
console.log(JSON.stringify(out, null, 2));
