// The same interpreter, proved in the browser: every case of ../cases.mjs through
// `window.rlscript` on the built page equals the `rlscript` binary's JSON, except
// `train_seconds`; `run` goes through the page's Web Worker.
import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { binary, cases, cli, withoutSeconds } from '../cases.mjs';
import { open, start } from './browser.mjs';

let session;
let page;
const bin = binary();

before(async () => {
  session = await start();
  page = await open(session.browser, session.url);
});
after(() => session.close());

for (const c of cases()) {
  test(`${c.op} ${c.file} ${c.args.join(' ')}`.trim(), async () => {
    const expected = withoutSeconds(cli(bin, c));
    const actual = await page.evaluate(
      ({ op, text, options }) => window.rlscript[op](text, options),
      { op: c.op, text: c.text, options: { file: c.file, ...c.options } },
    );
    assert.deepStrictEqual(withoutSeconds(actual), expected);
  });
}

test('the page made no request after loading', () => {
  const files = page.requests.map((u) => new URL(u).pathname).sort();
  assert.deepStrictEqual(files, ['/', '/main.js', '/rlscript.wasm', '/style.css', '/worker.js']);
  assert.deepStrictEqual(page.errors, []);
});
