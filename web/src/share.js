// Where the text is kept: the URL's hash (compressed with lz-string, so that a link
// shares the scenario) and local storage (the last text, for the next visit).
import LZString from 'lz-string';

const KEY = 'rlscript.playground';

/** `{file, text}` from the URL, else from local storage, else null. */
export function restore() {
  const params = new URLSearchParams(location.hash.slice(1));
  const packed = params.get('t');
  if (packed !== null) {
    const text = LZString.decompressFromEncodedURIComponent(packed);
    if (text !== null && text !== '') return { file: params.get('f') || 'playground.rlgrid', text };
  }
  try {
    const saved = JSON.parse(localStorage.getItem(KEY));
    if (saved && typeof saved.text === 'string') return saved;
  } catch {
    // Storage disabled or a value this page did not write: start from an example.
  }
  return null;
}

/** Keep `{file, text}` in the URL (without a history entry per keystroke) and in storage. */
export function keep(file, text) {
  const params = new URLSearchParams({ f: file, t: LZString.compressToEncodedURIComponent(text) });
  history.replaceState(null, '', `#${params}`);
  try {
    localStorage.setItem(KEY, JSON.stringify({ file, text }));
  } catch {
    // Storage full or disabled: the URL still has it.
  }
}
