// Chromium for the end-to-end tests: launched with the flags this project needs (WebGPU via
// SwiftShader, WebGL2 via ANGLE/SwiftShader, no background networking), and pages opened in
// it that collect what went wrong.
import { mkdtemp } from 'node:fs/promises';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { chromium } from 'playwright-core';
import { widgetHelpers } from './in-page.mjs';

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--enable-unsafe-webgpu', '--enable-features=Vulkan',
  '--use-vulkan=swiftshader', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

/** A fresh Chromium profile; resolves to a Playwright BrowserContext. `options` go to
 *  launchPersistentContext over these defaults (its `args` after CHROMIUM_ARGS). */
export async function launch(options = {}) {
  const dir = await mkdtemp(join(tmpdir(), 'blastfield-chromium-'));
  return chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 960, height: 600 },
    ...options,
    args: [...CHROMIUM_ARGS, ...(options.args ?? [])],
  });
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

/** embed.html without its two widgets (a page holding only the widget's module), with the
 *  helpers of in-page.mjs's widgetHelpers in the page (makeWidget, until, frames, within,
 *  pointer, loseGpu). */
export async function widgetPage(ctx, srvUrl) {
  const { p, problems } = await openPage(ctx, srvUrl + 'embed.html');
  await p.evaluate(() => document.querySelectorAll('blast-view').forEach((w) => w.remove()));
  await p.evaluate(widgetHelpers);
  return { p, problems };
}
