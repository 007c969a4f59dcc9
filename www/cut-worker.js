// The loading worker of <blast-view>: one per page, serving every view. It runs the core build
// (./pkg-core: the loader, the cut and the baker, no wgpu; see cut-job.js for the jobs and
// replies), so that parsing a file, cutting it and baking never block the page's thread;
// blast-view.js sends it a packed request and installs the packed result it hands back (its
// arrays transferred, not copied).
//
// Messages in:  a job (cut-job.js), or { forget: slot }
// Messages out: cut-job.js's replies, and { id, error, start: true } when the core build
//               cannot be started here
import { loadCore, runJob } from './cut-job.js';
import { message } from './util.js';

const ready = loadCore();
ready.catch(() => {}); // reported with the first job

self.onmessage = async ({ data }) => {
  if (data.forget !== undefined) {
    try { (await ready).core.worker_forget(data.forget); } catch { /* nothing held */ }
    return;
  }
  let built;
  try {
    built = await ready;
  } catch (e) {
    self.postMessage({ id: data.id, error: `the loading worker could not start: ${message(e)}`, start: true });
    return;
  }
  await runJob(built, data, (reply, transfer = []) => self.postMessage(reply, transfer));
};
