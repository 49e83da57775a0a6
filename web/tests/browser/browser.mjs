// Headless Chromium (Debian's `chromium`, never a downloaded build) driving the built
// page in web/dist, served on the loopback interface.
import { chromium } from 'playwright-core';

import { serve } from '../../scripts/serve.mjs';

/** Start the server and the browser; `close()` ends both. */
export async function start() {
  const server = await serve(0);
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: [
      '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
    ],
    // Playwright gives the browser a fresh temporary profile (`--user-data-dir`) and
    // removes it on close.
  });
  const url = `http://127.0.0.1:${server.address().port}/`;
  return {
    browser,
    url,
    async close() {
      await browser.close();
      server.close();
    },
  };
}

/** A new page at `url` (the playground, or a shared link), once the interpreter is ready;
 * every request is recorded in `page.requests`, every page error in `page.errors`. */
export async function open(browser, url) {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  page.requests = [];
  page.errors = [];
  page.on('request', (r) => page.requests.push(r.url()));
  page.on('pageerror', (e) => page.errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.rlscript?.ready === true);
  return page;
}
