// The same interpreter, proved: for every case of ../cases.mjs, the WebAssembly module's
// JSON equals the `rlscript` binary's, except `train_seconds`.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { instantiate } from '../../src/rlscript.js';
import { binary, cases, cli, page, withoutSeconds } from '../cases.mjs';

const wasm = readFileSync(fileURLToPath(new URL('../../dist/rlscript.wasm', import.meta.url)));
const rlscript = await instantiate(wasm);
const bin = binary();

for (const c of cases()) {
  test(`${c.op} ${c.file} ${c.args.join(' ')}`.trim(), () => {
    const expected = withoutSeconds(cli(bin, c));
    const actual = withoutSeconds(page(rlscript, c));
    assert.deepStrictEqual(actual, expected);
  });
}
