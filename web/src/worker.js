// Training off the main thread: the page posts the compiled module once, then one
// request per Run; each answer is what `runAll` gives (web/src/rlscript.js).
import { instantiate } from './rlscript.js';

let module = null;
let api = null;

self.onmessage = async ({ data }) => {
  if (data.type === 'module') {
    module = data.module;
    return;
  }
  const { id, text, options } = data;
  try {
    // A trap (out of memory) leaves an instance unusable: the next run starts afresh.
    api ??= await instantiate(module);
    self.postMessage({ id, type: 'started' });
    const answer = api.runAll(text, options);
    self.postMessage({ id, type: 'done', answer });
  } catch (e) {
    api = null;
    self.postMessage({ id, type: 'error', message: String(e?.message ?? e) });
  }
};
