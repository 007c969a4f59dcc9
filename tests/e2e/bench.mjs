// Browser benchmark (`make bench`): sizes of the shipped wasm builds (www/pkg: WebGPU + the
// WebGL2 fallback, which the `wasm_webgl_*` keys also name; www/pkg-webgpu: WebGPU only),
// time to the first frame, and
// the core's workloads in wasm, in headless Chromium on this machine. Writes
// target/bench-browser.json, which scripts/bench_summary.py merges into the summary.
import { readFile, writeFile, mkdir } from 'node:fs/promises';
import zlib, { gzipSync, brotliCompressSync } from 'node:zlib';
import { serve, launch } from './browser.mjs';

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
  const r = await page.evaluate(async () => {
    // The benchmark build (`make web-bench`): the shipped one exports no benchmarks.
    const m = await import('./pkg-bench/blastfield.js');
    await m.default();
    const res = {};
    res.wasm_douglas_step_ms_21 = m.bench_douglas(21, 200);
    res.wasm_douglas_step_ms_65 = m.bench_douglas(65, 20);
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
  // the per-frame call, averaged over 2 s each).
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
} finally {
  await ctx.close();
  await srv.close();
}
for (const k of Object.keys(out)) if (typeof out[k] === 'number' && !Number.isInteger(out[k])) out[k] = +out[k].toFixed(4);
await mkdir(process.env.CARGO_TARGET_DIR || 'target', { recursive: true });
await writeFile(`${process.env.CARGO_TARGET_DIR || 'target'}/bench-browser.json`, JSON.stringify(out, null, 2) + '\n');
console.log(JSON.stringify(out, null, 2));
