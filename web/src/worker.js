// Training off the main thread: the page posts the compiled module once, then one
// request per Run; each answer is what `runAll` gives (web/src/rlscript.js), after
// progress messages while it trains.
import { instantiate } from './rlscript.js';

let module = null;
let api = null;
/** The run under way, and when its progress was last posted. */
let current = null;
let posted = 0;

/** At most one progress message every 50 ms: a message per episode would flood the page. */
function progress(done, total) {
  const now = performance.now();
  if (current === null || (now - posted < 50 && done < total)) return;
  posted = now;
  self.postMessage({ id: current, type: 'progress', done, total });
}

self.onmessage = async ({ data }) => {
  if (data.type === 'module') {
    module = data.module;
    return;
  }
  const { id, text, options } = data;
  try {
    // A trap (out of memory) leaves an instance unusable: the next run starts afresh.
    api ??= await instantiate(module, progress);
    self.postMessage({ id, type: 'started' });
    current = id;
    posted = performance.now();
    const answer = api.runAll(text, options);
    current = null;
    self.postMessage({ id, type: 'done', answer });
  } catch (e) {
    current = null;
    api = null;
    self.postMessage({ id, type: 'error', message: String(e?.message ?? e) });
  }
};
