// The playground end to end in headless Chromium: the cliff's report, a typo's
// diagnostic and its fix, accepting a snapshot, a shared link, live mode. Screenshots
// of the main states are taken every time, and written to docs/images/playground-*.png
// (docs/playground.md shows them) only with PLAYGROUND_SCREENSHOTS=1, so that a test run
// leaves the checkout as it was.
import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';
import { fileURLToPath } from 'node:url';

import { open, start } from './browser.mjs';

const images = fileURLToPath(new URL('../../../docs/images/', import.meta.url));
const keep = process.env.PLAYGROUND_SCREENSHOTS === '1';
const shot = (page, name, fullPage = false) =>
  page.screenshot({ path: keep ? `${images}playground-${name}.png` : undefined, fullPage });

let session;
let page;

before(async () => {
  session = await start();
  page = await open(session.browser, session.url);
});
after(() => session.close());

const editorText = () => page.evaluate(() => window.playground.text());
const diagnostics = () => page.locator('#diagnostics li').allTextContents();

/** How many runs have finished. */
const runs = () => page.evaluate(() => Number(document.querySelector('#status').dataset.runs ?? 0));

/** Wait for the run after the `done`-th to finish. */
const nextRun = (done) => page.waitForFunction((n) => Number(document.querySelector('#status').dataset.runs ?? 0) > n, done);

/** Run and wait for the report of this run. */
async function run() {
  const done = await runs();
  await page.click('#run');
  await nextRun(done);
}

/** The number of steps in a map's caption (`... — greedy path: 13 steps`). */
async function pathSteps(name) {
  const caption = await page.locator(`figure[data-name="${name}"] figcaption`).textContent();
  return Number(/greedy path: (\d+) steps/.exec(caption)[1]);
}

test('the cliff: Q-learning takes the 13-step path along the edge, SARSA a longer, safer one', async () => {
  await page.selectOption('#examples', 'cliff_walking.rlgrid');
  await run();
  // The bar followed the episodes (a message at most every 50 ms of training).
  assert.ok(Number(await page.locator('#progress').getAttribute('data-updates')) > 0);
  assert.equal(await pathSteps('optimal'), 13);
  assert.equal(await pathSteps('q-learning'), 13);
  assert.ok((await pathSteps('sarsa')) > 13);
  const expectations = await page.locator('#expectations li').allTextContents();
  assert.ok(expectations.some((e) => e.startsWith('PASS') && e.includes('expect q-learning path length == 13')));
  assert.ok(expectations.every((e) => e.startsWith('PASS')), expectations.join('\n'));
  assert.equal(await page.locator('#summary').textContent(), '7 passed, 0 failed');
  assert.ok((await page.locator('#cli-text').textContent()).includes('q-learning (q-learning, ε-greedy 0.1, α 0.5, 50 runs)'));
  await shot(page, 'cliff', true);
});

test('a typo gets the diagnostic with "did you mean `floor`", and fixing it clears it', async () => {
  const word = page.locator('.cm-line', { hasText: /^\s*\. floor$/ }).getByText('floor');
  await word.dblclick();
  await page.keyboard.type('flor');
  await page.waitForSelector('#diagnostics li.error');
  const listed = await diagnostics();
  assert.equal(listed.length, 1);
  assert.match(listed[0], /cliff_walking\.rlgrid:14:5 error: unknown tile kind `flor` rlgrid::check::unknown_tile_kind/);
  assert.match(listed[0], /help: did you mean `floor`\?/);
  await page.locator('.cm-lintRange-error').first().hover();
  const tooltip = await page.locator('.cm-tooltip-lint').textContent({ timeout: 5000 });
  assert.match(tooltip, /unknown tile kind `flor`/);
  assert.match(tooltip, /help: did you mean `floor`\?/);
  assert.ok(await page.locator('#run').isDisabled());
  await shot(page, 'diagnostic');

  await page.locator('.cm-line', { hasText: /^\s*\. flor$/ }).getByText('flor').dblclick();
  await page.keyboard.type('floor');
  await page.waitForFunction(() => document.querySelectorAll('#diagnostics li').length === 0);
  assert.equal(await page.locator('.cm-lintRange-error').count(), 0);
  assert.ok(!(await page.locator('#run').isDisabled()));
});

test('an empty snapshot offers "accept", which writes the learned policy into the editor', async () => {
  await page.locator('.cm-content').click();
  await page.keyboard.press('Control+End');
  await page.keyboard.type('\nexpect q-learning policy snapshot { }');
  await run();
  const failing = page.locator('#expectations li.fail', { hasText: 'expect q-learning policy snapshot' });
  assert.equal(await failing.count(), 1);
  await failing.locator('button.accept').click();
  const text = await editorText();
  assert.match(text, /expect q-learning policy snapshot \{[^\n]*\n(\s+[^\n]+\n){4}\s*\}\s*$/);
  await run();
  const passing = page.locator('#expectations li.pass', { hasText: 'expect q-learning policy snapshot' });
  assert.equal(await passing.count(), 1);
  await page.locator('.cm-scroller').evaluate((e) => { e.scrollTop = e.scrollHeight; });
  await shot(page, 'snapshot');
});

test('a shared link gives the same text', async () => {
  const text = await editorText();
  const shared = await open(session.browser, page.url());
  const restored = await shared.evaluate(() => window.playground.text());
  assert.equal(restored, text);
  await shared.context().close();
});

test('without a link, a new visit starts from the last text (local storage)', async () => {
  const text = await editorText();
  const again = await page.context().newPage();
  await again.goto(session.url);
  await again.waitForFunction(() => window.rlscript?.ready === true);
  assert.equal(await again.evaluate(() => window.playground.text()), text);
  await again.close();
});

test('live mode: a slider re-runs with the override, a clicked cell changes the text', async () => {
  await page.selectOption('#examples', 'cliff_walking.rlgrid');
  await run();
  await page.selectOption('#live-learner', 'sarsa');
  const done = await runs();
  await page.locator('#live-epsilon').fill('0');
  await nextRun(done);
  const settings = await page.locator('#cli-text').textContent();
  assert.ok(settings.includes('sarsa (sarsa, ε-greedy 0, α 0.5, 50 runs)'), settings.slice(0, 400));

  const grid = (t) => t.split('\n').slice(7, 11).join('\n');
  const old = grid(await editorText());
  await page.locator('figure[data-name="optimal"] .cell[data-row="0"][data-col="0"]').click();
  const changed = grid(await editorText());
  assert.notEqual(changed, old);
  assert.equal(changed.split('\n')[0].trim()[0], 'S');
  await page.locator('.cm-scroller').evaluate((e) => { e.scrollTop = 0; });
  await shot(page, 'live');
});

test('offline once loaded: without a network the page reloads from its cache, checks and runs', { timeout: 60_000 }, async () => {
  await page.evaluate(() => navigator.serviceWorker.ready);
  await page.context().setOffline(true);
  try {
    await page.reload();
    await page.waitForFunction(() => window.rlscript?.ready === true);
    const file = await page.evaluate(() => window.rlscript.check('grid {\n  S.G\n}\ntiles {\n  S start\n  . flor\n  G goal\n}\n', { file: 'offline.rlgrid' }).files[0]);
    assert.equal(file.valid, false);
    assert.equal(file.diagnostics[0].help, 'did you mean `floor`?');
    await page.selectOption('#examples', 'cliff_walking.rlgrid');
    await run();
    assert.equal(await pathSteps('q-learning'), 13);
  } finally {
    await page.context().setOffline(false);
  }
});

test('watch it learn: the learner\'s map after more and more episodes, up to all of them', { timeout: 120_000 }, async () => {
  await page.selectOption('#examples', 'cliff_walking.rlgrid');
  await run();
  await page.selectOption('#live-learner', 'q-learning');
  await page.click('#watch-play');
  await page.waitForFunction(() => document.querySelector('#watch-text').textContent === 'after 500 of 500 episodes', null, { timeout: 100_000 });
  assert.equal(await page.locator('#watch').getAttribute('data-frames'), '20');
  const caption = await page.locator('#watch figcaption').textContent();
  assert.equal(caption, 'q-learning after 500 episodes — greedy path: 13 steps');
  await page.locator('#watch').scrollIntoViewIfNeeded();
  await shot(page, 'watch');
});
