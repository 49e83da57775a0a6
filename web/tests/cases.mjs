// The cases both equality tests (Node and the browser) compare: every shipped scenario
// through `run` and `solve`, a run with overrides, and `check` on corpus files with
// errors and warnings. The CLI's answer comes from the real `rlscript` binary.
import { execFileSync, spawnSync } from 'node:child_process';
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = fileURLToPath(new URL('../../', import.meta.url));
const scenarios = join(root, 'scenarios');
const corpus = join(root, 'tests', 'corpus');

/** The binary: `RLSCRIPT_BIN`, or the debug build (built here; the tests have built it
 * already). A debug build computes the same bits as a release one (Rust never reorders
 * floating-point operations), and takes seconds to build where a release build takes
 * minutes on CI's two cores. */
export function binary() {
  if (process.env.RLSCRIPT_BIN) return process.env.RLSCRIPT_BIN;
  execFileSync('cargo', ['build', '--locked', '--bin', 'rlscript'], { cwd: root, stdio: 'inherit' });
  return join(root, 'target', 'debug', 'rlscript');
}

/** Each case: `op` (check, run or solve), the file's directory, its name, its text, the
 * CLI's arguments and the options the page passes for them. */
export function cases() {
  const shipped = readdirSync(scenarios).filter((f) => f.endsWith('.rlgrid')).sort();
  const out = [];
  for (const file of shipped) {
    out.push({ op: 'run', dir: scenarios, file, args: [], options: {} });
    out.push({ op: 'solve', dir: scenarios, file, args: [], options: {} });
  }
  out.push({
    op: 'run',
    dir: scenarios,
    file: 'cliff_walking.rlgrid',
    args: ['--episodes', '50', '--seed', '7', '--runs', '3', '--set', 'sarsa.step size=0.3', '--learner', 'sarsa'],
    options: { episodes: 50, seed: 7, runs: 3, set: ['sarsa.step size=0.3'], learners: ['sarsa'] },
  });
  const checked = readdirSync(corpus)
    .filter((f) => /^(err|warn)_.*\.rlgrid$/.test(f) && f !== 'err_not_utf8.rlgrid')
    .sort()
    .filter((_, i) => i % 6 === 0);
  for (const file of new Set([...checked, 'err_several_errors.rlgrid', 'err_syntax_bad_expect.rlgrid'])) {
    out.push({ op: 'check', dir: corpus, file, args: [], options: {} });
  }
  for (const c of out) c.text = readFileSync(join(c.dir, c.file), 'utf8');
  return out;
}

/** The page's one limit that differs from the CLI's default (`limits` in web/wasm/src/lib.rs):
 * the memory of the model and tables, 1.5 GB, below what 32-bit WebAssembly can hold. The
 * CLI runs under the same limits, so a file over them gets the same diagnostic from both. */
const PAGE_MAX_MEMORY = '1500000000';

/** What the CLI prints for a case, parsed (`check --format json`, `run --format json`, ...). */
export function cli(bin, c) {
  const args = ['--max-memory', PAGE_MAX_MEMORY, c.op, c.file, '--format', 'json', ...c.args];
  const result = spawnSync(bin, args, {
    cwd: c.dir,
    encoding: 'utf8',
    env: { ...process.env, NO_COLOR: '1' },
    maxBuffer: 1 << 30,
  });
  if (result.stdout === '') throw new Error(`${c.op} ${c.file}: no output (exit ${result.status}): ${result.stderr}`);
  return JSON.parse(result.stdout);
}

/** The page's answer for a case, from an interpreter bound by `web/src/rlscript.js`. */
export function page(rlscript, c) {
  const options = { file: c.file, ...c.options };
  return rlscript[c.op](c.text, options);
}

/** The one field that may differ: wall-clock seconds (0 in WebAssembly, which has no clock). */
export function withoutSeconds(json) {
  for (const l of json.learners ?? []) delete l.train_seconds;
  return json;
}
