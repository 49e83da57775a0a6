// The rlscript interpreter compiled to WebAssembly (web/wasm), bound to JavaScript.
// Shared by the page's main thread, its Web Worker and the Node tests, so that each
// talks to the core in the same way.
//
// The module's exports are plain functions over JSON strings (web/wasm/src/lib.rs):
// a request `{"text", "file", "options"}` is copied into memory from `rl_alloc`, one
// operation runs on it, and its answer is read from `rl_result_ptr`/`rl_result_len`.

/** An invalid scenario (or override): `diagnostics` is the JSON of `rlscript check
 * --format json`, `rendered` the text the CLI prints on stderr. */
export class RlscriptError extends Error {
  constructor(answer) {
    const first = answer.diagnostics.files.flatMap((f) => f.diagnostics)[0];
    super(first ? first.message : 'invalid scenario');
    this.name = 'RlscriptError';
    this.diagnostics = answer.diagnostics;
    this.rendered = answer.rendered;
  }
}

/** What the module imports: `rl_progress(done, total)` after every recorded episode of
 * a run (`done` of at most `total` episodes), given to `onProgress`. */
export function imports(onProgress) {
  return { env: { rl_progress: (done, total) => onProgress?.(done, total) } };
}

/** Instantiate the module from its bytes (or a compiled `WebAssembly.Module`);
 * `onProgress(done, total)` is told of every episode a run records. */
export async function instantiate(source, onProgress) {
  const module = source instanceof WebAssembly.Module ? source : await WebAssembly.compile(source);
  const instance = await WebAssembly.instantiate(module, imports(onProgress));
  return bind(instance.exports);
}

/** The interpreter's operations over an instance's exports. */
export function bind(wasm) {
  const encoder = new TextEncoder();
  const decoder = new TextDecoder();

  function call(operation, request) {
    const bytes = encoder.encode(JSON.stringify(request));
    const ptr = wasm.rl_alloc(bytes.length);
    try {
      new Uint8Array(wasm.memory.buffer, ptr, bytes.length).set(bytes);
      wasm[operation](ptr, bytes.length);
    } finally {
      wasm.rl_free(ptr, bytes.length);
    }
    const out = new Uint8Array(wasm.memory.buffer, wasm.rl_result_ptr(), wasm.rl_result_len());
    const answer = JSON.parse(decoder.decode(out));
    if (answer && answer.error) throw new Error(answer.error);
    return answer;
  }

  const request = (text, options = {}) => {
    const { file = 'playground.rlgrid', ...rest } = options;
    return { text, file, options: rest };
  };

  return {
    /** `rlscript check --format json FILE`: `{schema, files: [{file, valid, diagnostics, not_shown}]}`. */
    check: (text, options) => call('rl_check', request(text, options)),
    /** What the page shows of a run: `{ok: true, report, warnings, rendered, text, paths?}`
     * (`report` is `rlscript run --format json`), or `{ok: false, diagnostics, rendered}`.
     * Options: `file`, `seed`, `episodes`, `runs`, `set` (["LEARNER.SETTING=VALUE"]),
     * `learners` (names), `paths` (add the greedy paths). */
    runAll: (text, options) => call('rl_run', request(text, options)),
    /** `rlscript run --format json FILE` with the options as overrides; throws
     * `RlscriptError` when the file or an override is invalid. */
    run(text, options) {
      const answer = call('rl_run', request(text, options));
      if (!answer.ok) throw new RlscriptError(answer);
      return answer.report;
    },
    /** `rlscript solve --format json FILE`; throws `RlscriptError` when invalid. */
    solve(text, options) {
      const answer = call('rl_solve', request(text, options));
      if (!answer.ok) throw new RlscriptError(answer);
      return answer.solution;
    },
    /** The grid's cells as written (`{rows: [[{text, start, end}]], symbols}`), or null. */
    cells: (text) => call('rl_cells', request(text)),
  };
}
