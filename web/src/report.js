// The report's lists and tables, from the run JSON and the check JSON, in the words the
// CLI uses (messages, expectations and their verdicts come from the interpreter).

function li(className, ...children) {
  const item = document.createElement('li');
  item.className = className;
  item.append(...children);
  return item;
}

function span(className, text) {
  const s = document.createElement('span');
  s.className = className;
  s.textContent = text;
  return s;
}

/** Diagnostics: `line:column`, severity, message, code, and the help line. */
export function renderDiagnostics(list, file) {
  list.replaceChildren(
    ...file.diagnostics.map((d) => {
      const label = d.labels.find((l) => l.primary) ?? d.labels[0];
      const where = label ? `${d.file}:${label.start.line}:${label.start.column}` : d.file;
      const parts = [span('where', `${where} `), span('severity', `${d.severity}: `), span('message', d.message), ' ', span('code', d.code)];
      if (d.help) parts.push(document.createElement('br'), span('help', `help: ${d.help}`));
      return li(d.severity, ...parts);
    }),
  );
}

/** Every expectation in file order with PASS, FAIL or SKIP; a failing snapshot offers
 * "accept" (the body `rlscript test --update` would write). */
export function renderExpectations(list, report, snapshots, accept) {
  const all = [
    ...report.optimal.expectations,
    ...report.learners.flatMap((l) => l.expectations),
  ].map((e) => ({ ...e, verdict: e.passed ? 'PASS' : 'FAIL' }));
  for (const s of report.skipped) all.push({ ...s, verdict: 'SKIP' });
  all.sort((a, b) => a.line - b.line);
  list.replaceChildren(
    ...all.map((e) => {
      const parts = [span('verdict', e.verdict), span('where', `line ${e.line}: `), span('text', e.text)];
      if (e.verdict === 'SKIP') {
        parts.push(document.createElement('br'), span('help', e.reason));
      } else if (!e.passed) {
        parts.push(document.createElement('br'), span('help', `expected ${e.expected}, actual ${e.actual}`), ' ', span('code', 'rlgrid::expect::failed'));
      }
      const snapshot = snapshots.find((s) => s.line === e.line);
      if (snapshot) {
        const button = document.createElement('button');
        button.type = 'button';
        button.className = 'small accept';
        button.textContent = 'accept';
        button.title = 'write the learned policy into the snapshot, as `rlscript test --update` does';
        button.addEventListener('click', () => accept(snapshot.text));
        parts.push(' ', button);
      }
      return li(e.verdict.toLowerCase(), ...parts);
    }),
  );
}

/** `N passed, N failed` (and skipped), and the run's warnings. */
export function renderSummary(box, report, warnings) {
  const results = [...report.optimal.expectations, ...report.learners.flatMap((l) => l.expectations)];
  const passed = results.filter((e) => e.passed).length;
  let line = `${passed} passed, ${results.length - passed} failed`;
  if (report.skipped.length) line += `, ${report.skipped.length} skipped`;
  const notes = warnings.files.flatMap((f) => f.diagnostics).filter((d) => d.code.startsWith('rlgrid::run::'));
  box.replaceChildren(line, ...notes.map((d) => {
    const p = document.createElement('p');
    p.className = 'help';
    p.textContent = `warning: ${d.message}`;
    return p;
  }));
}

const FIGURES = [
  ['success probability', 'success_probability', 4],
  ['expected return', 'expected_return', 4],
  ['expected length', 'expected_length', 2],
  ['gap to optimum', 'gap_to_optimum', 4],
];

/** Per learner, the figures of its runs' greedy policies: mean, sd, min, max. */
export function renderFigures(box, report) {
  const table = document.createElement('table');
  const head = table.createTHead().insertRow();
  for (const h of ['learner', 'figure', 'mean', 'sd', 'min', 'max']) {
    const th = document.createElement('th');
    th.textContent = h;
    head.append(th);
  }
  const body = table.createTBody();
  for (const l of report.learners) {
    for (const [label, key, decimals] of FIGURES) {
      const row = body.insertRow();
      const spread = l.evaluation[key];
      const cells = [l.name, label, ...['mean', 'sd', 'min', 'max'].map((k) => (spread && spread[k] !== null ? spread[k].toFixed(decimals) : '—'))];
      for (const c of cells) row.insertCell().textContent = c;
    }
  }
  box.replaceChildren(table);
}
