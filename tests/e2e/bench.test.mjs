// Runs the in-browser benchmark page headless and prints its wasm figures, and prints the page's
// gzipped weight (weight.mjs), holding it to its budget. No timing is asserted (timings are
// figures to read, on a shared machine; a size is the same on every machine).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start } from './harness.mjs';
import { measureWeight, weightLines } from './weight.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** What a first visit may download, gzipped (kB of 1000 bytes): the page's budget. */
const PAGE_BUDGET_BYTES = 250_000;

test("the page's gzipped weight, file by file, within its 250 kB budget", async () => {
  const weight = await measureWeight(env);
  for (const line of weightLines(weight)) console.log(line);
  assert.ok(weight.rows.some((r) => r.file === 'pkg/sonarmap_bg.wasm'), 'the page fetched its module');
  assert.ok(
    weight.page.gz <= PAGE_BUDGET_BYTES,
    `the page at load is ${weight.page.gz} bytes gzipped, over its budget of ${PAGE_BUDGET_BYTES}: ` +
      'see the README\'s "Page weight" for what was cut before and how to measure a build (tests/e2e/weight.mjs)',
  );
});

test('the benchmark page runs the suite in wasm and prints its figures', async () => {
  const context = await env.browser.newContext();
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  await page.goto(`${env.url}bench.html`);
  await page.waitForSelector('#out[data-done="true"]', { timeout: 300_000 });
  const text = await page.textContent('#out');
  for (const line of text.trim().split('\n')) console.log(`# wasm ${line}`);
  for (const what of ['decode', 'sweep method', 'live', 'linkage    1000000', 'register  20 landmarks', 'render']) {
    assert.ok(text.includes(what), `the suite measured ${what}`);
  }
  assert.deepEqual(problems, []);
  await context.close();
});
