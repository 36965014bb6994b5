// End-to-end tests of inspecting the map: hover, table rows, zoom, pan and reset.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, tableRows, canvasSummary, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

test('hovering a centroid highlights it and shows its numbers; a table row finds its cluster', async () => {
  const { page, context, problems } = await openPage(env);
  const clusters = await page.evaluate(() => window.sonarmap.clusters());
  const heavy = clusters.reduce((a, b) => (b.weight > a.weight ? b : a));
  const [x, y] = await page.evaluate(([cx, cy]) => window.sonarmap.css_px_of(cx, cy), [heavy.x_cm, heavy.y_cm]);
  const box = await page.locator('#map').boundingBox();
  const before = await canvasSummary(page);
  await page.mouse.move(box.x + 1 + x, box.y + 1 + y);
  await page.waitForFunction(() => !document.getElementById('card').hidden);
  const card = await page.textContent('#card');
  assert.match(card, new RegExp(`Cluster ${heavy.cluster} \\(sweep 1\\).*weight ${heavy.weight}`));
  assert.notEqual((await canvasSummary(page)).hash, before.hash, 'the highlight is drawn');
  assert.equal(await page.getAttribute('#clusters-body tr.highlight', 'data-cluster'), String(heavy.cluster));
  assert.match(await page.textContent('#cursor-pos'), /cursor: x -?\d+\.\d cm, y \d+\.\d cm/);
  // A table row selects its cluster.
  const rows = await tableRows(page);
  await page.click('#clusters-body tr:first-child');
  assert.match(await page.textContent('#card'), new RegExp(`Cluster ${rows[0][1]} `));
  assert.deepEqual(problems, []);
  await context.close();
});

test('the wheel zooms about the cursor, a drag pans, and Reset view fits again', async () => {
  const { page, context } = await openPage(env);
  const box = await page.locator('#map').boundingBox();
  // The objects worker's rings land one draw after the map: the fitted map once it rests.
  let fitted = await canvasSummary(page);
  for (let k = 0; k < 20; k += 1) {
    await page.waitForTimeout(250);
    const now = await canvasSummary(page);
    if (now.hash === fitted.hash) break;
    fitted = now;
  }
  await page.mouse.move(box.x + box.width / 2, box.y + box.height * 0.7);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction(() => window.sonarmap.zoom() > 1.5);
  const zoomed = await canvasSummary(page);
  assert.notEqual(zoomed.hash, fitted.hash);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 80, box.y + box.height * 0.7 + 30, { steps: 4 });
  await page.mouse.up();
  assert.notEqual((await canvasSummary(page)).hash, zoomed.hash, 'the drag moved the map');
  await page.click('#reset-view');
  assert.equal(await page.evaluate(() => window.sonarmap.zoom()), 1);
  await page.mouse.move(box.x + 2, box.y + 2);
  assert.equal((await canvasSummary(page)).hash, fitted.hash, 'back to the fitted map');
  await context.close();
});

test('before / after and two parameter sets side by side, at the same scale', async () => {
  const { page, context, problems } = await openPage(env);
  const rows = await tableRows(page);
  await page.selectOption('#compare-mode', 'before-after');
  await page.waitForFunction(() => document.getElementById('label-a').textContent.startsWith('Before'));
  const status = await page.getByRole('status').textContent();
  assert.equal(await page.textContent('#label-a'), `Before: ${status.match(/^(\d+) particles/)[1]} raw particles`);
  assert.match(await page.textContent('#label-b'), new RegExp(`^After: 10 cm · minimum weight 1 · sweep: ${rows.length} clusters`));
  const both = await page.evaluate(() => {
    const a = document.getElementById('map'); const b = document.getElementById('map-b');
    return { a: [a.width, a.height, a.clientWidth], b: [b.width, b.height, b.clientWidth] };
  });
  assert.deepEqual(both.a.slice(0, 2), both.b.slice(0, 2), 'same size, same scale and centre');
  assert.ok(both.a[2] < 700, 'side by side');
  await page.selectOption('#compare-mode', 'params');
  await page.fill('#compare-threshold', '20');
  await page.dispatchEvent('#compare-threshold', 'change');
  await page.fill('#compare-min-weight', '10');
  await page.dispatchEvent('#compare-min-weight', 'change');
  const a = await page.textContent('#label-a');
  const b = await page.textContent('#label-b');
  assert.match(a, /^A: 10 cm · minimum weight 1 · sweep: \d+ clusters/);
  assert.match(b, /^B: 20 cm · minimum weight 10 · sweep: \d+ cluster/);
  assert.ok(Number(b.match(/: (\d+) cluster/)[1]) < Number(a.match(/: (\d+) cluster/)[1]));
  await page.screenshot({ path: `${ARTIFACTS}/compare.png` });
  await page.selectOption('#compare-mode', 'off');
  assert.equal(await page.isVisible('#map-b'), false);
  assert.deepEqual(problems, []);
  await context.close();
});
