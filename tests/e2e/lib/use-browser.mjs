// The set-up most test files share: a server for the page and one Chromium for all the file's
// tests, started before the first test and closed after the last.
import { before, after } from 'node:test';
import { access } from 'node:fs/promises';
import { dirname } from 'node:path';
import { serve } from './server.mjs';
import { launch } from './chromium.mjs';

/**
 * Registers node:test hooks that serve `root` and launch Chromium before the file's tests and
 * close both after them; returns `{ url, ctx }`, getters for the server's URL and the
 * BrowserContext (defined once the hook has run). Call it at the top of a test file.
 * - `root`: a folder, or a function resolving to one, called in the hook: it can make the
 *   folder. (A file's top-level `before` hooks may run at the same time as each other, so
 *   work the server needs cannot be left to another hook.)
 * - `built`: files `make web` writes (such as 'www/pkg/blastfield_bg.wasm'), each checked
 *   first, so that a missing build is said in words rather than as a page that never loads;
 * - `launch`: options for launch().
 */
export function useBrowser(root = 'www', { built = [], launch: options } = {}) {
  let srv, ctx;
  before(async () => {
    for (const file of [built].flat()) {
      const dir = dirname(file);
      await access(file).catch(() => { throw new Error(`${dir} is missing: run \`make web\` first`); });
    }
    srv = await serve(typeof root === 'function' ? await root() : root);
    ctx = await launch(options);
  });
  after(async () => { await ctx?.close(); await srv?.close(); });
  return {
    get url() { return srv.url; },
    get ctx() { return ctx; },
  };
}
