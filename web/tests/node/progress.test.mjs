// The progress of a run reaches JavaScript: the module calls `rl_progress(done, total)`
// after every recorded episode, counting up to the total of every learner's runs.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { instantiate } from '../../src/rlscript.js';

const wasm = readFileSync(fileURLToPath(new URL('../../dist/rlscript.wasm', import.meta.url)));
const scenario = (name) => readFileSync(fileURLToPath(new URL(`../../../scenarios/${name}`, import.meta.url)), 'utf8');

test('the cliff reports each of its 2 x 50 x 500 episodes, in order', async () => {
  const calls = [];
  const rlscript = await instantiate(wasm, (done, total) => calls.push([done, total]));
  const report = rlscript.run(scenario('cliff_walking.rlgrid'), { file: 'cliff_walking.rlgrid' });
  assert.equal(report.learners.length, 2);
  assert.equal(calls.length, 50_000);
  assert.ok(calls.every(([done, total], i) => done === i + 1 && total === 50_000));
});

test('a second run counts from 1 again, and the total follows the overrides', async () => {
  const calls = [];
  const rlscript = await instantiate(wasm, (done, total) => calls.push([done, total]));
  const text = scenario('cliff_walking.rlgrid');
  rlscript.run(text, { file: 'cliff_walking.rlgrid', episodes: 20, runs: 2 });
  rlscript.run(text, { file: 'cliff_walking.rlgrid', episodes: 10, runs: 1, learners: ['sarsa'] });
  assert.deepEqual(calls.at(0), [1, 80]);
  assert.deepEqual(calls.at(79), [80, 80]);
  assert.deepEqual(calls.slice(80), Array.from({ length: 10 }, (_, i) => [i + 1, 10]));
});
