// The `.rlgrid` editor: CodeMirror 6 with a stream highlighter for the language and the
// interpreter's own diagnostics, underlined at their spans with message and help.
import { EditorView, basicSetup } from 'codemirror';
import { StreamLanguage } from '@codemirror/language';
import { linter, lintGutter, setDiagnostics } from '@codemirror/lint';

// Statement and setting words, for colour only: what a word means is the checker's job.
const KEYWORDS = new Set(
  ('scenario description grid tiles legend start step reward bump actions dynamics stay probability wind ' +
    'discount episode limit learner expect algorithm exploration size initial values episodes runs seed ' +
    'until temperature decay policy snapshot optimal path length value at mean return over last in of ' +
    'least reaches avoids success gap optimum then back to plus with every per runs converged converge within ' +
    'metrics expected cells from bottom top left experience Q planning lambda traces kappa theta ucb optimistic tries ' +
    'predict td rms error after cumulative beats by states terminal goal rate sweep windows first').split(' '),
);

/** A stream highlighter: comments, strings, numbers, keywords; grid and policy-art rows as cells. */
const rlgrid = StreamLanguage.define({
  name: 'rlgrid',
  startState: () => ({ raw: false }),
  token(stream, state) {
    if (state.raw) {
      if (stream.sol() && stream.match(/^\s*\}/)) {
        state.raw = false;
        return 'brace';
      }
      stream.skipToEnd();
      return 'atom';
    }
    if (stream.eatSpace()) return null;
    if (stream.match(/^#.*/)) return 'comment';
    if (stream.match(/^"(?:[^"\\]|\\.)*"?/)) return 'string';
    if (stream.match(/^[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?%?/i)) return 'number';
    if (stream.match(/^\{\s*$/)) {
      // A block whose lines are taken as they are: `grid {`, `policy ... {` and the
      // `path snapshot {` art; values and metrics bodies keep their numbers coloured.
      const line = stream.string;
      if (/^\s*grid\b/.test(line) || /\b(policy|path)\b/.test(line)) state.raw = true;
      return 'brace';
    }
    if (stream.match(/^[{}()]/)) return 'brace';
    if (stream.match(/^[<>=!]=?/)) return 'operator';
    const word = stream.match(/^[A-Za-z_][\w-]*/);
    if (word) return KEYWORDS.has(word[0]) ? 'keyword' : 'variableName';
    stream.next();
    return null;
  },
  languageData: { commentTokens: { line: '#' } },
});

/** CodeMirror positions (UTF-16) of a label: its line and UTF-16 column. */
function position(doc, at) {
  const line = doc.line(Math.min(Math.max(at.line, 1), doc.lines));
  return Math.min(line.from + at.column_utf16 - 1, line.to);
}

/** The interpreter's diagnostics of a file as CodeMirror's. */
export function toLint(doc, file) {
  return file.diagnostics.map((d) => {
    const label = d.labels.find((l) => l.primary) ?? d.labels[0];
    const from = label ? position(doc, label.start) : 0;
    const to = label ? Math.max(position(doc, label.end), from) : 0;
    return {
      from,
      to,
      severity: d.severity === 'error' ? 'error' : 'warning',
      source: d.code,
      message: d.help ? `${d.message}\nhelp: ${d.help}` : d.message,
    };
  });
}

/** An editor in `parent`; `check(text)` gives the check JSON of one file, `onChange(text)`
 * is told of every edit. */
export function createEditor(parent, { text, check, onChecked, onChange }) {
  const lint = linter(
    (view) => {
      const file = check(view.state.doc.toString()).files[0];
      onChecked(file);
      return toLint(view.state.doc, file);
    },
    { delay: 250 },
  );
  return new EditorView({
    doc: text,
    parent,
    extensions: [
      basicSetup,
      rlgrid,
      lint,
      lintGutter(),
      EditorView.updateListener.of((u) => {
        if (u.docChanged) onChange(u.state.doc.toString());
      }),
    ],
  });
}

/** Replace the whole text (an example, an accepted snapshot, an edited cell). */
export function setText(view, text) {
  view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: text } });
}

export { setDiagnostics };
