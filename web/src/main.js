// The playground page: the editor, the examples menu, Run in a Web Worker, the report,
// live mode and snapshot help. `window.rlscript` exposes the interpreter itself:
// `check(text, options)` and `solve(text, options)` answer at once; `run(text, options)`
// trains in the worker and resolves to the JSON of `rlscript run --format json`.
import examples from 'examples';
import { bind, imports, RlscriptError } from './rlscript.js';
import { createEditor, setText } from './editor.js';
import { curvesSvg, mapSvg } from './draw.js';
import { keep, restore } from './share.js';
import { renderDiagnostics, renderExpectations, renderFigures, renderSummary } from './report.js';

const $ = (id) => document.getElementById(id);

const module = await WebAssembly.compileStreaming(fetch('rlscript.wasm'));
let api = bind((await WebAssembly.instantiate(module, imports())).exports);
const checkSafely = (text, options) => {
  try {
    return api.check(text, options);
  } catch (e) {
    // A trap (out of memory) leaves the instance unusable: start a new one for the next check.
    WebAssembly.instantiate(module, imports()).then((i) => { api = bind(i.exports); });
    $('status').textContent = `the check stopped: ${e.message}`;
    return { schema: 1, files: [{ file: options.file, valid: false, diagnostics: [], not_shown: 0 }] };
  }
};
const worker = new Worker('worker.js', { type: 'module' });
worker.postMessage({ type: 'module', module });

let nextId = 1;
const pending = new Map();
worker.onmessage = ({ data }) => {
  const job = pending.get(data.id);
  if (!job) return;
  if (data.type === 'started') return job.started?.();
  if (data.type === 'progress') return job.progress?.(data.done, data.total);
  pending.delete(data.id);
  if (data.type === 'done') job.resolve(data.answer);
  else job.reject(new Error(data.message));
};

/** Train in the worker; the answer of `runAll`. `started()` and `progress(done, total)`
 * are told how it goes. */
function runInWorker(text, options, started, progress) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject, started, progress });
    worker.postMessage({ id, text, options });
  });
}

window.rlscript = {
  check: (text, options) => api.check(text, options),
  solve: (text, options) => api.solve(text, options),
  async run(text, options) {
    const answer = await runInWorker(text, options ?? {});
    if (!answer.ok) throw new RlscriptError(answer);
    return answer.report;
  },
};

const state = { file: 'cliff_walking.rlgrid', answer: null, step: null, live: {} };
const initial = restore() ?? examples.find((e) => e.file === state.file) ?? examples[0];
state.file = initial.file;

const select = $('examples');
for (const e of examples) select.append(new Option(e.name, e.file));
select.value = examples.some((e) => e.file === state.file) ? state.file : '';
select.addEventListener('change', () => {
  const e = examples.find((x) => x.file === select.value);
  state.file = e.file;
  state.live = {};
  setText(editor, e.text);
});

let liveTimer = null;
const editor = createEditor($('editor'), {
  text: initial.text,
  check: (text) => checkSafely(text, { file: state.file }),
  onChecked(file) {
    renderDiagnostics($('diagnostics'), file);
    $('run').disabled = !file.valid;
  },
  onChange(text) {
    keep(state.file, text);
    if ($('live-on').checked) {
      clearTimeout(liveTimer);
      liveTimer = setTimeout(run, 600);
    }
  },
});
keep(state.file, initial.text);

const text = () => editor.state.doc.toString();

/** The overrides of the live sliders the user moved, for the chosen learner. */
function liveOptions() {
  const name = $('live-learner').value;
  const set = [];
  const { epsilon, step, discount, episodes } = state.live;
  if (!name) return {};
  if (epsilon !== undefined) set.push(`${name}.exploration=epsilon-greedy ${epsilon}`);
  if (step !== undefined) set.push(`${name}.step size=${step}`);
  if (discount !== undefined) set.push(`${name}.discount=${discount}`);
  if (episodes !== undefined) set.push(`${name}.episodes=${episodes}`);
  return set.length ? { set } : {};
}

let running = false;
let again = false;
async function run() {
  if (running) {
    again = true;
    return;
  }
  running = true;
  const started = performance.now();
  const progress = $('progress');
  progress.hidden = false;
  progress.classList.add('busy');
  $('progress-text').textContent = 'checking';
  $('run').disabled = true;
  try {
    const options = { file: state.file, view: true, ...liveOptions() };
    const bar = progress.querySelector('.bar');
    bar.style.width = '0';
    const answer = await runInWorker(
      text(),
      options,
      () => {
        $('progress-text').textContent = 'training';
      },
      (done, total) => {
        progress.classList.remove('busy');
        progress.dataset.updates = String(Number(progress.dataset.updates ?? 0) + 1);
        bar.style.width = `${(100 * done) / Math.max(total, 1)}%`;
        $('progress-text').textContent = `${done} of ${total} episodes`;
      },
    );
    state.answer = answer;
    state.step = null;
    show(answer);
    $('status').textContent = answer.ok ? `ran in ${Math.round(performance.now() - started)} ms` : 'invalid';
    // Counts finished runs, so that a test can wait for the next one.
    $('status').dataset.runs = String(Number($('status').dataset.runs ?? 0) + 1);
  } catch (e) {
    $('status').textContent = `the run failed: ${e.message}`;
  } finally {
    progress.classList.remove('busy');
    progress.querySelector('.bar').style.width = '100%';
    $('progress-text').textContent = 'done';
    $('run').disabled = false;
    running = false;
    if (again) {
      again = false;
      run();
    }
  }
}
$('run').addEventListener('click', run);

/** Show an answer of `runAll`: the report, or the diagnostics of a bad file or override. */
function show(answer) {
  if (!answer.ok) {
    const files = answer.diagnostics.files;
    renderDiagnostics($('diagnostics'), { diagnostics: files.flatMap((f) => f.diagnostics) });
    $('summary').textContent = 'not run: the file or an override is invalid';
    $('cli-text').textContent = answer.rendered;
    return;
  }
  const report = answer.report;
  renderSummary($('summary'), report, answer.warnings);
  renderExpectations($('expectations'), report, answer.snapshots, (accepted) => setText(editor, accepted));
  drawMaps();
  $('curves').replaceChildren(curvesSvg(report));
  renderFigures($('figures'), report);
  $('cli-text').textContent = answer.rendered + answer.text;
  fillLive(report);
}

function drawMaps() {
  const { report, map, paths } = state.answer;
  const maps = [
    { name: 'optimal (value iteration)', values: report.optimal.values, policy: report.optimal.policy, agreement: null, path: paths.optimal.cells },
    ...report.learners.map((l, i) => ({
      name: `${l.name} (${l.runs.length} runs: majority policy, mean values)`,
      values: l.mean_values,
      policy: l.majority_policy,
      agreement: l.agreement,
      path: paths.learners[i].cells,
      index: i,
    })),
  ];
  const figures = maps.map((m) => {
    const figure = document.createElement('figure');
    figure.dataset.name = m.index === undefined ? 'optimal' : report.learners[m.index].name;
    const caption = document.createElement('figcaption');
    const steps = m.path.length - 1;
    caption.textContent = `${m.name} — greedy path: ${steps} steps`;
    caption.className = 'path-caption';
    const agent = state.step && state.step.learner === m.index ? m.path[state.step.at] : null;
    figure.append(caption, mapSvg({ scenario: report.scenario, map, ...m, agent, onCell: cycleCell }));
    return figure;
  });
  $('maps').replaceChildren(...figures);
}

/** Clicking a cell writes the next tile symbol of the legend into the grid's text. */
function cycleCell(row, col) {
  const source = text();
  const cells = api.cells(source);
  const token = cells?.rows[row]?.[col];
  if (!token) return;
  const tokens = cells.rows.flat();
  const spaced = tokens.some((t, i) => i > 0 && t.start > tokens[i - 1].end);
  const symbols = cells.symbols.filter((s) => spaced || [...s].length === 1);
  const next = symbols[(symbols.indexOf(token.text) + 1) % symbols.length];
  const bytes = new TextEncoder().encode(source);
  const decode = (a, b) => new TextDecoder().decode(bytes.slice(a, b));
  setText(editor, decode(0, token.start) + next + decode(token.end));
}

/** The live sliders show the chosen learner's settings. */
function fillLive(report) {
  const learner = $('live-learner');
  const names = report.learners.map((l) => l.name);
  if ([...learner.options].map((o) => o.value).join() !== names.join()) {
    learner.replaceChildren(...names.map((n) => new Option(n, n)));
  }
  const l = report.learners.find((x) => x.name === learner.value) ?? report.learners[0];
  if (!l) return;
  const epsilon = /epsilon-greedy ([\d.e-]+)/.exec(l.settings.exploration ?? '');
  const values = {
    epsilon: state.live.epsilon ?? (epsilon ? Number(epsilon[1]) : 0.1),
    step: state.live.step ?? Number(l.settings['step size'] ?? 0.5),
    discount: state.live.discount ?? Number(l.settings.discount ?? report.scenario.discount),
    episodes: state.live.episodes ?? Number(l.settings.episodes ?? 500),
  };
  for (const [key, id] of [['epsilon', 'live-epsilon'], ['step', 'live-step'], ['discount', 'live-discount'], ['episodes', 'live-episodes']]) {
    $(id).value = values[key];
    $(id).nextElementSibling.textContent = values[key];
  }
  $('stepper').hidden = false;
}

for (const [key, id] of [['epsilon', 'live-epsilon'], ['step', 'live-step'], ['discount', 'live-discount'], ['episodes', 'live-episodes']]) {
  const input = $(id);
  input.addEventListener('input', () => {
    input.nextElementSibling.textContent = input.value;
  });
  input.addEventListener('change', () => {
    state.live[key] = Number(input.value);
    run();
  });
}
$('live-learner').addEventListener('change', () => {
  state.live = {};
  if (state.answer?.ok) fillLive(state.answer.report);
});

/** The step control walks the chosen learner's greedy path one step at a time. */
function step(delta) {
  if (!state.answer?.ok) return;
  const index = Math.max(0, state.answer.report.learners.findIndex((l) => l.name === $('live-learner').value));
  const path = state.answer.paths.learners[index].cells;
  const at = state.step && state.step.learner === index ? state.step.at + delta : 0;
  state.step = { learner: index, at: Math.min(Math.max(at, 0), path.length - 1) };
  const { cols } = state.answer.report.scenario;
  const s = path[state.step.at];
  const move = state.answer.paths.learners[index].moves[state.step.at - 1];
  $('step-text').textContent = `${$('live-learner').value}: step ${state.step.at} of ${path.length - 1}, at (${Math.floor(s / cols)}, ${s % cols})${move ? ` after ${move}` : ''}`;
  drawMaps();
  return state.step.at < path.length - 1;
}
let playing = null;
$('step-next').addEventListener('click', () => step(1));
$('step-back').addEventListener('click', () => step(-1));
$('step-play').addEventListener('click', () => {
  if (playing) {
    clearInterval(playing);
    playing = null;
    return;
  }
  step(-Infinity);
  playing = setInterval(() => {
    if (!step(1)) {
      clearInterval(playing);
      playing = null;
    }
  }, 250);
});

/** "Watch it learn", as `rlscript watch` does: the chosen learner's map after K, 2K, ...
 * episodes, in 20 frames. A run of N episodes is the first N episodes of a longer one
 * (same seeds), so each frame is the learner as it was after N episodes. */
let watching = false;
async function watch() {
  if (watching || !state.answer?.ok) {
    watching = false;
    return;
  }
  const name = $('live-learner').value;
  const learner = state.answer.report.learners.find((l) => l.name === name);
  if (!learner) return;
  const total = state.live.episodes ?? learner.episodes;
  const every = Math.max(1, Math.round(total / 20));
  const set = (liveOptions().set ?? []).filter((s) => !s.startsWith(`${name}.episodes=`));
  watching = true;
  $('watch-play').textContent = '■ stop';
  let frames = 0;
  try {
    for (let n = every; watching; n = Math.min(n + every, total)) {
      const options = { file: state.file, view: true, learners: [name], episodes: n, set };
      const answer = await runInWorker(text(), options);
      if (!answer.ok) break;
      const l = answer.report.learners[0];
      const path = answer.paths.learners[0];
      const figure = document.createElement('figure');
      const caption = document.createElement('figcaption');
      caption.textContent = `${name} after ${n} episodes — greedy path: ${path.cells.length - 1} steps${path.reached_goal ? '' : ' (does not reach a goal)'}`;
      figure.append(caption, mapSvg({ scenario: answer.report.scenario, map: answer.map, values: l.mean_values, policy: l.majority_policy, agreement: l.agreement, path: path.cells, agent: null }));
      $('watch').replaceChildren(figure);
      frames += 1;
      $('watch').dataset.frames = String(frames);
      $('watch-text').textContent = `after ${n} of ${total} episodes`;
      if (n >= total) break;
    }
  } finally {
    watching = false;
    $('watch-play').textContent = '▶ watch it learn';
  }
}
$('watch-play').addEventListener('click', watch);

// Offline once loaded: the service worker keeps the page's files (web/src/sw.js).
if ('serviceWorker' in navigator) {
  navigator.serviceWorker.register('sw.js').catch(() => {
    // Not a secure context (a file:// page): the page works, only not offline.
  });
}

// For the browser tests: the text as the editor holds it.
window.playground = { text };
window.rlscript.ready = true;
