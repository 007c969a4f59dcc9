// The page's main thread as Chromium's own trace sees it (the DevTools performance panel's
// source): every task the renderer's main thread ran between two marks the page sets, whatever
// ran it (the widget's frame, a worker's message, input, the GC), not the widget's own timer.

const CATEGORIES = ['toplevel', 'devtools.timeline', 'disabled-by-default-devtools.timeline', 'blink.user_timing'];
const TASK_NAMES = new Set(['RunTask', 'ThreadControllerImpl::RunTask']);

/**
 * Runs `body()` while Chromium traces `page`'s renderer; resolves to the trace's events, for
 * `mainThreadTasks` between marks that `body` had the page set. `more`: further categories
 * (`v8`, `disabled-by-default-v8.gc`, … to see inside a task).
 */
export async function traceMainThread(ctx, page, body, more = []) {
  const cdp = await ctx.newCDPSession(page);
  try {
    await cdp.send('Tracing.start', {
      transferMode: 'ReturnAsStream',
      traceConfig: { includedCategories: [...CATEGORIES, ...more] },
    });
    let complete;
    const done = new Promise((res) => { complete = res; });
    cdp.on('Tracing.tracingComplete', (e) => complete(e));
    try {
      await body();
    } finally {
      await cdp.send('Tracing.end');
    }
    const { stream } = await done;
    return await readStream(cdp, stream);
  } finally {
    await cdp.detach().catch(() => {});
  }
}

async function readStream(cdp, handle) {
  const parts = [];
  for (;;) {
    const { data, eof, base64Encoded } = await cdp.send('IO.read', { handle, size: 1 << 20 });
    parts.push(base64Encoded ? Buffer.from(data, 'base64').toString('utf8') : data);
    if (eof) break;
  }
  await cdp.send('IO.close', { handle });
  const json = JSON.parse(parts.join(''));
  return Array.isArray(json) ? json : json.traceEvents;
}

/**
 * The tasks of the thread that set `performance.mark(from)`, between it and mark `to`:
 * `{ busyMs, longestMs, tasks, windowMs }` (ms), the outermost tasks only (a task run inside
 * another, as a nested message loop does, is part of it), the busy time clipped to the window.
 */
export function mainThreadTasks(events, from, to) {
  const mark = (name) => {
    const e = events.find((x) => x.name === name && x.cat?.includes('blink.user_timing'));
    if (!e) throw new Error(`the trace holds no performance mark ${name}: was it set in the traced page?`);
    return e;
  };
  const a = mark(from);
  const b = mark(to);
  if (a.pid !== b.pid || a.tid !== b.tid) throw new Error(`marks ${from} and ${to} were set on different threads`);
  const [t0, t1] = [a.ts, b.ts];
  if (!(t1 > t0)) throw new Error(`mark ${to} is not after ${from}`);
  const spans = events
    .filter((e) => e.ph === 'X' && TASK_NAMES.has(e.name) && e.pid === a.pid && e.tid === a.tid && e.ts + (e.dur ?? 0) > t0 && e.ts < t1)
    .map((e) => [e.ts, e.ts + (e.dur ?? 0)])
    .sort((x, y) => x[0] - y[0] || y[1] - x[1]);
  const outer = [];
  for (const s of spans) {
    const last = outer[outer.length - 1];
    if (last && s[0] < last[1]) last[1] = Math.max(last[1], s[1]);
    else outer.push([...s]);
  }
  const clipped = outer.map(([s, e]) => (Math.min(e, t1) - Math.max(s, t0)) / 1000);
  const whole = outer.map(([s, e]) => (e - s) / 1000);
  return {
    busyMs: clipped.reduce((x, y) => x + y, 0),
    longestMs: Math.max(0, ...whole),
    tasks: outer.length,
    windowMs: (t1 - t0) / 1000,
  };
}
