// End-to-end tests of the real page: served from www/, driven in headless Chromium like a user.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { start, openPage, tableRows, canvasSummary, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const clusterCount = async (page) => (await tableRows(page)).length;

test('the demo map is drawn and clustered on first open, with no network beyond its own files', async () => {
  const { page, context, problems, requests } = await openPage(env);
  const rows = await tableRows(page);
  assert.ok(rows.length >= 5, `demo shows clusters, got ${rows.length}`);
  const status = await page.getByRole('status').textContent();
  assert.match(status, /^\d+ particles in 1 sweep · \d+ clusters shown/);
  assert.match(await page.textContent('#source'), /built-in demo sweep/);
  const table = page.getByRole('table', { name: 'Clusters' });
  assert.equal(await table.count(), 1);
  const canvas = await canvasSummary(page);
  assert.equal(canvas.width, canvas.cssWidth, 'backing store matches the CSS box at 1x');
  assert.ok(canvas.ink > canvas.width * canvas.height * 0.02, 'the map has content');
  for (const r of requests) assert.ok(r.startsWith(env.url), `request outside the page's origin: ${r}`);
  assert.deepEqual(problems, []);
  await page.screenshot({ path: join(ARTIFACTS, 'demo.png') });
  await context.close();
});

test('dragging the Threshold slider re-clusters at once', async () => {
  const { page, context, problems } = await openPage(env);
  const at10 = await tableRows(page);
  const slider = page.locator('#threshold');
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  // Drag the thumb from its place (10 cm of 1..100) to the far left: 1 cm.
  await page.mouse.move(box.x + box.width * (9 / 99), y);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.05, y, { steps: 5 });
  await page.mouse.move(box.x - 20, y, { steps: 5 });
  await page.mouse.up();
  assert.equal(await page.inputValue('#threshold'), '1');
  assert.equal(await page.inputValue('#threshold-number'), '1', 'the number box follows the slider');
  const at1 = await clusterCount(page);
  assert.ok(at1 > at10.length, `smaller threshold splits clusters: ${at1} vs ${at10.length}`);
  await page.screenshot({ path: join(ARTIFACTS, 'threshold-1.png') });

  // Keyboard: End takes the slider to 100 cm; everything within 100 cm chains together.
  await slider.focus();
  await page.keyboard.press('End');
  assert.equal(await page.inputValue('#threshold-number'), '100');
  const at100 = await clusterCount(page);
  assert.ok(at100 < at10.length, `larger threshold merges clusters: ${at100} vs ${at10.length}`);
  const params = await page.evaluate(() => window.sonarmap.params());
  assert.equal(params.threshold_cm, 100);
  assert.deepEqual(problems, []);
  await context.close();
});

test('minimum weight hides light clusters and the status says how many', async () => {
  const { page, context, problems } = await openPage(env);
  const before = await tableRows(page);
  const weightCol = 6;
  assert.ok(before.some((r) => Number(r[weightCol]) < 10), 'demo has light clusters');
  await page.fill('#min-weight-number', '10');
  const after = await tableRows(page);
  assert.ok(after.length > 0 && after.length < before.length);
  assert.ok(after.every((r) => Number(r[weightCol]) >= 10), JSON.stringify(after));
  assert.equal(await page.inputValue('#min-weight'), '10', 'the slider follows the number box');
  assert.match(await page.getByRole('status').textContent(), /below minimum weight 10/);
  // The same clusters, by id and weight, as the heavy ones before.
  const heavy = before.filter((r) => Number(r[weightCol]) >= 10).map((r) => r[1]);
  assert.deepEqual(after.map((r) => r[1]), heavy, 'hiding never renumbers clusters');
  assert.deepEqual(problems, []);
  await context.close();
});

test('an out-of-range number is refused with a message and nothing changes', async () => {
  const { page, context } = await openPage(env);
  const before = await tableRows(page);
  await page.fill('#threshold-number', '0');
  const alert = page.getByRole('alert');
  assert.match(await alert.textContent(), /Threshold: enter a distance from 1 to 100 cm/);
  assert.equal(await alert.isVisible(), true);
  assert.deepEqual(await tableRows(page), before);
  assert.equal(await page.inputValue('#threshold'), '10');
  await page.fill('#threshold-number', '12');
  assert.equal(await alert.isVisible(), false, 'a good value clears the message');
  await context.close();
});

test('method and layer toggles redraw the map', async () => {
  const { page, context, problems } = await openPage(env);
  const sweep = await tableRows(page);
  // Linkage joins across the spikes that break the sweep method's chains.
  await page.selectOption('#method', 'linkage');
  const linkage = await tableRows(page);
  assert.ok(linkage.length < sweep.length, `linkage ${linkage.length} vs sweep ${sweep.length}`);

  const full = await canvasSummary(page);
  await page.getByLabel('Detection lines').uncheck();
  const noLines = await canvasSummary(page);
  assert.ok(noLines.ink < full.ink, 'lines hidden');
  await page.getByLabel('Raw particles').uncheck();
  const bare = await canvasSummary(page);
  assert.ok(bare.ink < noLines.ink, 'particles hidden');
  assert.deepEqual(await tableRows(page), linkage, 'layers do not change the clusters');
  assert.deepEqual(problems, []);
  await context.close();
});

test('the map is crisp on high-DPI screens and follows the window size', async () => {
  const { page, context, problems } = await openPage(env, { deviceScaleFactor: 2 });
  const hi = await canvasSummary(page);
  assert.equal(hi.width, hi.cssWidth * 2, 'two device pixels per CSS pixel');
  await page.setViewportSize({ width: 700, height: 800 });
  await page.waitForFunction((w) => document.getElementById('map').width !== w, hi.width);
  const small = await canvasSummary(page);
  assert.equal(small.width, small.cssWidth * 2);
  assert.ok(small.width < hi.width);
  assert.ok(small.ink > 0);
  assert.deepEqual(problems, []);
  await context.close();
});

test('settings survive a reload, and a shared link carries them to another browser', async () => {
  const { page, context, problems } = await openPage(env);
  await page.fill('#threshold-number', '20');
  await page.fill('#min-weight-number', '3');
  await page.selectOption('#method', 'linkage');
  await page.getByLabel('Detection lines').uncheck();
  const rows = await tableRows(page);
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  assert.equal(await page.inputValue('#threshold'), '20');
  assert.equal(await page.inputValue('#min-weight-number'), '3');
  assert.equal(await page.inputValue('#method'), 'linkage');
  assert.equal(await page.isChecked('#show-lines'), false);
  assert.deepEqual(await tableRows(page), rows);
  await page.click('#share');
  const link = await page.inputValue('#share-link');
  assert.match(link, /\?threshold=20&min_weight=3&method=linkage&.*lines=0/);
  assert.deepEqual(problems, []);
  await context.close();

  // A fresh browser (no saved settings) opening the link gets the same setup.
  const other = await env.browser.newContext();
  const p2 = await other.newPage();
  await p2.goto(link);
  await p2.waitForSelector('html[data-ready="true"]');
  assert.equal(await p2.inputValue('#threshold-number'), '20');
  assert.deepEqual(await tableRows(p2), rows);
  // A bad value in a link is skipped with a word; the rest applies.
  await p2.goto(`${env.url}?threshold=500&min_weight=4`);
  await p2.waitForSelector('html[data-ready="true"]');
  assert.match(await p2.textContent('#error'), /Link setting skipped: Threshold: enter a distance from 1 to 100 cm/);
  assert.equal(await p2.inputValue('#min-weight-number'), '4');
  await other.close();
});
