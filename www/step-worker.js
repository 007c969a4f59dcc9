// The step worker of one <blast-view>: the CPU solver off the page's thread. It runs the core
// build (./pkg-core, no wgpu) with a StepWorker, the copy of the view's blast: each message is
// a packed request the view made (BlastView.worker_messages: a new copy, or steps to take),
// and each step request is answered with the fragments' state after those steps, its arrays
// transferred. The page draws that state; its own thread runs no simulation step.
//
// Messages in:  { message }            a packed request (an array of typed arrays)
// Messages out: { reply }              the packed state after a step request
//               { error, start? }      the request failed (start: the build could not be
//                                      loaded here); the page takes the blast back
import { loadCore } from './cut-job.js';
import { message } from './util.js';

const ready = loadCore();
ready.catch(() => {}); // reported with the first request
let worker = null;
let failed = false;

self.onmessage = async ({ data }) => {
  if (failed) return;
  let built;
  try {
    built = await ready;
  } catch (e) {
    failed = true;
    self.postMessage({ error: `the step worker could not start: ${message(e)}`, start: true });
    return;
  }
  try {
    worker ??= new built.core.StepWorker();
    const reply = worker.handle(data.message);
    if (reply) self.postMessage({ reply }, reply.map((a) => a.buffer));
  } catch (e) {
    failed = true;
    const panic = built.core.last_panic();
    self.postMessage({ error: panic ? `internal error in the step worker: ${panic}` : message(e) });
  }
};
