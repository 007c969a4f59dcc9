// Shared helpers for the end-to-end tests: a static server for www/ and a Chromium launcher
// with the flags this project needs (WebGPU via SwiftShader, WebGL2 via ANGLE/SwiftShader,
// no background networking).
import { createServer } from 'node:http';
import { readFile, stat, mkdtemp } from 'node:fs/promises';
import { extname, join, normalize, resolve } from 'node:path';
import { tmpdir } from 'node:os';
import zlib from 'node:zlib';
import { chromium } from 'playwright-core';

const TYPES = {
  '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.css': 'text/css',
  '.wasm': 'application/wasm', '.json': 'application/json', '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json', '.bin': 'application/octet-stream', '.png': 'image/png', '.ts': 'text/plain',
};

/** An n × n vertex grid (2 (n − 1)² triangles, 1 m across, gently waved) as a .glb: n = 708
 *  gives a million triangles. Runs in Node and, through defineInPage, in a page. */
export function gridGlb(n) {
  const pos = new Float32Array(n * n * 3);
  for (let j = 0; j < n; j++) for (let i = 0; i < n; i++) {
    const k = 3 * (j * n + i);
    pos[k] = i / (n - 1); pos[k + 1] = 0.05 * Math.sin(i * 0.05) * Math.cos(j * 0.05); pos[k + 2] = j / (n - 1);
  }
  const idx = new Uint32Array(6 * (n - 1) * (n - 1));
  let t = 0;
  for (let j = 0; j < n - 1; j++) for (let i = 0; i < n - 1; i++) {
    const a = j * n + i, b = a + 1, c = a + n, d = c + 1;
    idx.set([a, c, b, b, c, d], t); t += 6;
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
  const jsonBytes = new TextEncoder().encode(json + ' '.repeat((4 - (json.length % 4)) % 4));
  const total = 12 + 8 + jsonBytes.length + 8 + bin.length;
  const glb = new Uint8Array(total);
  const dv = new DataView(glb.buffer);
  dv.setUint32(0, 0x46546c67, true); dv.setUint32(4, 2, true); dv.setUint32(8, total, true);
  dv.setUint32(12, jsonBytes.length, true); dv.setUint32(16, 0x4e4f534a, true); glb.set(jsonBytes, 20);
  const b0 = 20 + jsonBytes.length;
  dv.setUint32(b0, bin.length, true); dv.setUint32(b0 + 4, 0x004e4942, true); glb.set(bin, b0 + 8);
  return glb;
}

/** Defines each of `fns` (self-contained named functions) as a global of page `p`. */
export const defineInPage = (p, ...fns) => p.evaluate(fns.map((f) => `window.${f.name} = ${f};`).join('\n'));

/** Serves `root` on 127.0.0.1 (random port); resolves to { url, close }. */
export async function serve(root) {
  const base = resolve(root);
  const server = createServer(async (req, res) => {
    try {
      const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      let file = normalize(join(base, path));
      if (!file.startsWith(base)) { res.writeHead(403).end(); return; }
      if ((await stat(file)).isDirectory()) file = join(file, 'index.html');
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': TYPES[extname(file)] || 'application/octet-stream', 'cache-control': 'no-store' });
      res.end(body);
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const { port } = server.address();
  return { url: `http://127.0.0.1:${port}/`, close: () => new Promise((r) => server.close(r)) };
}

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--enable-unsafe-webgpu', '--enable-features=Vulkan',
  '--use-vulkan=swiftshader', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

/** A fresh Chromium profile; resolves to a Playwright BrowserContext. */
export async function launch() {
  const dir = await mkdtemp(join(tmpdir(), 'blastfield-chromium-'));
  return chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
    viewport: { width: 960, height: 600 },
  });
}

/** Decodes an 8-bit, non-interlaced PNG (what Chromium screenshots are) to RGBA. */
export function decodePng(buf) {
  const { inflateSync } = zlib;
  let off = 8, width = 0, height = 0, colorType = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('ascii', off + 4, off + 8);
    const body = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') { width = body.readUInt32BE(0); height = body.readUInt32BE(4); colorType = body[9]; }
    else if (type === 'IDAT') idat.push(body);
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  const bpp = colorType === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const out = Buffer.alloc(width * height * 4);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let i = 0; i < stride; i++) {
      const a = i >= bpp ? line[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
      let p = 0;
      if (f === 1) p = a; else if (f === 2) p = b; else if (f === 3) p = (a + b) >> 1;
      else if (f === 4) { const q = a + b - c, pa = Math.abs(q - a), pb = Math.abs(q - b), pc = Math.abs(q - c); p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      line[i] = (line[i] + p) & 255;
    }
    for (let x = 0; x < width; x++) {
      for (let ch = 0; ch < 3; ch++) out[(y * width + x) * 4 + ch] = line[x * bpp + ch];
      out[(y * width + x) * 4 + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    prev = line;
  }
  return { width, height, data: out };
}

/** Fraction of pixels whose RGB differs by more than `tol` between two decoded images. */
export function changedFraction(a, b, tol = 16) {
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    if (Math.abs(a.data[i] - b.data[i]) > tol || Math.abs(a.data[i + 1] - b.data[i + 1]) > tol || Math.abs(a.data[i + 2] - b.data[i + 2]) > tol) n++;
  }
  return n / (a.width * a.height);
}

/** A small closed mesh as a .glb: an octahedron 0.4 m across (× `scale`), no external data. */
export function octahedronGlb(scale = 1) {
  const p = [1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1].map((v) => v * 0.2);
  const positions = Float32Array.from(p.map((v, i) => (i % 3 === 1 ? v + 0.25 : v) * scale));
  const idx = Uint16Array.from([0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0, 4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5]);
  const bin = Buffer.concat([Buffer.from(positions.buffer), Buffer.from(idx.buffer)]);
  const json = {
    asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0, name: 'octahedron' }],
    meshes: [{ primitives: [{ attributes: { POSITION: 0 }, indices: 1, material: 0 }] }],
    materials: [{ pbrMetallicRoughness: { baseColorFactor: [0.2, 0.5, 0.9, 1] } }],
    buffers: [{ byteLength: bin.length }],
    bufferViews: [{ buffer: 0, byteOffset: 0, byteLength: 72 }, { buffer: 0, byteOffset: 72, byteLength: 48 }],
    accessors: [
      { bufferView: 0, componentType: 5126, count: 6, type: 'VEC3', min: [-0.2, 0.05, -0.2].map((v) => v * scale), max: [0.2, 0.45, 0.2].map((v) => v * scale) },
      { bufferView: 1, componentType: 5123, count: 24, type: 'SCALAR' },
    ],
  };
  return glb(json, bin);
}

/** `b` padded with `fill` bytes to a multiple of 4. */
export const pad4 = (b, fill = 0) => Buffer.concat([b, Buffer.alloc((4 - (b.length % 4)) % 4, fill)]);

/** A .glb of a glTF `json` object and its binary chunk `bin` (both padded to 4 bytes). */
export function glb(json, bin) {
  const js = pad4(Buffer.from(JSON.stringify(json)), 0x20), b = pad4(bin);
  const header = Buffer.alloc(12), jh = Buffer.alloc(8), bh = Buffer.alloc(8);
  header.write('glTF', 0); header.writeUInt32LE(2, 4); header.writeUInt32LE(12 + 8 + js.length + 8 + b.length, 8);
  jh.writeUInt32LE(js.length, 0); jh.write('JSON', 4); bh.writeUInt32LE(b.length, 0); bh.write('BIN\0', 4);
  return Buffer.concat([header, jh, js, bh, b]);
}

/** A new page at `url` whose console errors and page errors are collected in `problems`. */
export async function openPage(ctx, url) {
  const p = await ctx.newPage();
  const problems = [];
  // WebGPU reports an invalid shader or pipeline as a console warning, and the work then
  // silently does nothing: those count as problems too.
  p.on('console', (m) => {
    if (m.type() === 'error' || (m.type() === 'warning' && /WGSL|is invalid|Validation/.test(m.text()))) problems.push(`console: ${m.text()}`);
  });
  p.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await p.goto(url);
  return { p, problems };
}

/**
 * embed.html without its two widgets (a page holding only the widget's module), with helpers
 * in the page:
 * - `makeWidget(attrs)`: a started 400 × 300 widget, WebGL2 and 20 pieces unless `attrs` say;
 * - `until(f, ms)`: resolves when `f()` holds, checked every frame (rejects after `ms`);
 * - `frames(w, n)`: resolves after `n` of the widget's frames;
 * - `within(promise, ms, what)`: the promise, or an error naming `what` after `ms`;
 * - `pointer(w, type, fx, fy, extra)`: a pointer event at a fraction of the canvas;
 * - `loseGpu(w)`: loses the widget's GPU context as a driver reset would (WebGL:
 *   `WEBGL_lose_context`, restored at once; WebGPU: the device destroyed) and resolves when it
 *   is rebuilt, to `{ events, ms, whileLost, noticeAfter }`: the gpu-lost / gpu-restored events
 *   (with the notice's state at the loss), the milliseconds from the loss to gpu-restored,
 *   whether the view said it was lost meanwhile (WebGL) and whether the notice is hidden after.
 */
export async function widgetPage(ctx, srvUrl) {
  const { p, problems } = await openPage(ctx, srvUrl + 'embed.html');
  await p.evaluate(() => {
    document.querySelectorAll('blast-view').forEach((w) => w.remove());
    window.makeWidget = async (attrs = {}) => {
      const w = document.createElement('blast-view');
      w.setAttribute('backend', 'webgl');
      w.setAttribute('pieces', '20');
      for (const [k, v] of Object.entries(attrs)) w.setAttribute(k, v);
      w.style.width = '400px'; w.style.height = '300px';
      document.body.prepend(w);
      await w.ready;
      return w;
    };
    window.until = (f, ms = 20_000) => new Promise((res, rej) => {
      const t0 = performance.now();
      const k = () => { if (f()) res(); else if (performance.now() - t0 > ms) rej(new Error(`timed out: ${f}`)); else requestAnimationFrame(k); };
      k();
    });
    window.frames = (w, n) => new Promise((res) => {
      let k = 0;
      const f = () => { if (++k >= n) { w.removeEventListener('frame', f); res(); } };
      w.addEventListener('frame', f);
    });
    window.within = (promise, ms, what) => Promise.race([
      promise, new Promise((_, rej) => setTimeout(() => rej(new Error(`${what}: not after ${ms / 1000} s`)), ms)),
    ]);
    window.pointer = (w, type, fx, fy, extra = {}) => {
      const c = w.shadowRoot.querySelector('canvas'), b = c.getBoundingClientRect();
      c.dispatchEvent(new PointerEvent(type, { clientX: b.left + fx * b.width, clientY: b.top + fy * b.height, pointerId: 1, bubbles: true, button: 0, ...extra }));
    };
    window.loseGpu = async (w) => {
      const notice = w.shadowRoot.querySelector('[part=notice]');
      const out = { events: [] };
      const lost = (e) => out.events.push(['gpu-lost', e.detail.backend, notice.hidden, notice.textContent]);
      w.addEventListener('gpu-lost', lost);
      const restored = new Promise((res) => w.addEventListener('gpu-restored', (e) => { out.events.push(['gpu-restored', e.detail.backend]); res(); }, { once: true }));
      const t0 = performance.now();
      if (w.view.backend() === 'webgl') {
        const ext = w.shadowRoot.querySelector('canvas').getContext('webgl2').getExtension('WEBGL_lose_context');
        ext.loseContext();
        await until(() => !notice.hidden);
        out.whileLost = w.view.gpu_lost();
        ext.restoreContext();
      } else {
        w.view.lose_gpu_for_test();
      }
      await within(restored, 60_000, 'gpu-restored');
      out.ms = performance.now() - t0;
      out.noticeAfter = notice.hidden;
      w.removeEventListener('gpu-lost', lost);
      return out;
    };
  });
  return { p, problems };
}
