// Small helpers shared by every module in www/: the page (app.js), the widget
// (blast-view.js and blast-view/), the loading worker's both sides (cutter.js, cut-worker.js,
// cut-job.js) and the Draco module (draco.js). It needs no DOM, so that the module worker and
// Node can import it too.

/** The text of a thrown value: an Error's message, anything else as a string. */
export const message = (e) => (e && e.message) ? e.message : String(e);

/** A later task (a 0 ms timer), after which the page has had a chance to paint. */
export const nextTask = () => new Promise((res) => setTimeout(res, 0));

/** A turn of the event loop (a task, not a timer clamped to 4 ms). */
export const yieldToPage = () => (globalThis.scheduler?.yield ? globalThis.scheduler.yield() : new Promise((res) => {
  const ch = new MessageChannel();
  ch.port1.onmessage = () => res();
  ch.port2.postMessage(null);
}));
