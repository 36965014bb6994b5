// End-to-end tests of opening logs in the page and of the decoder settings.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, tableRows, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const upload = (page, name, text) => page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(text) });

test('an opened log replaces the demo; bad records are counted and listed raw', async () => {
  const { page, context, problems } = await openPage(env);
  await upload(page, 'two-walls.txt', 'angle,distance\n10,100\n11,100.5\n12,oops\n13,100\n\u0001\u0002,9\n80,60\n81,60\n82,60\n');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('two-walls.txt'));
  const rows = await tableRows(page);
  assert.deepEqual(rows.map((r) => r[6]), ['3', '3']);
  assert.match(await page.getByRole('status').textContent(), /2 bad lines/);
  await page.click('#bad-count');
  const listed = await page.textContent('#bad-records');
  assert.match(listed, /#4 `oops` is not a number: 12,oops/);
  assert.match(listed, /#6 .*\\x01\\x02,9/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('decoder settings re-read an opened file at once: per-sweep layout, units, angle convention', async () => {
  const { page, context } = await openPage(env);
  // Two sweeps of 10 readings from 120° down by 1° (as the real door-detection recorder writes them).
  const row = (label) => `${label},50,50,50,50,50,0,90,90,90,90\n`;
  await upload(page, 'per-sweep.csv', 'Type,D0,D1,D2,D3,D4,D5,D6,D7,D8,D9\n' + row(1) + row(0));
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('per-sweep.csv'));
  assert.equal(await page.evaluate(() => window.sonarmap.rig_status().dialect), 'per-sweep');
  await page.click('#decoder-settings summary');
  await page.fill('#dec-sweep-start', '120');
  await page.dispatchEvent('#dec-sweep-start', 'change');
  await page.fill('#dec-sweep-step', '-1');
  await page.dispatchEvent('#dec-sweep-step', 'change');
  await page.selectOption('#persistence', 'all');
  let rows = await tableRows(page);
  assert.deepEqual(rows.map((r) => [r[0], r[6]]), [['1', '5'], ['1', '4'], ['2', '5'], ['2', '4']]);
  const bearing = Number(rows[0][5]);
  assert.ok(bearing > 117 && bearing < 119, `first object near 118°: ${bearing}`);
  // Millimetres: the same numbers are 10× nearer.
  await page.selectOption('#units', 'mm');
  rows = await tableRows(page);
  assert.ok(rows.every((r) => Number(r[4]) < 10), JSON.stringify(rows));
  // A bad setting is refused with a message and changes nothing.
  await page.fill('#dec-sweep-step', '0');
  await page.dispatchEvent('#dec-sweep-step', 'change');
  assert.match(await page.textContent('#rig-message'), /sweep step/);
  assert.deepEqual(await tableRows(page), rows);
  await context.close();
});

test('an x,y file opens with linkage; an empty file explains itself and keeps the map', async () => {
  const { page, context } = await openPage(env);
  await upload(page, 'points.csv', 'x,y\n0,100\n5,100\n10,100\n-60,40\n');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('points.csv'));
  assert.equal(await page.inputValue('#method'), 'linkage');
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['3', '1']);
  await upload(page, 'empty.txt', '# nothing\n');
  await page.waitForFunction(() => !document.getElementById('rig-message').hidden);
  assert.match(await page.textContent('#rig-message'), /empty.txt holds no readings/);
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['3', '1']);
  await context.close();
});

test('several files at once, dropped files, and a session file that reopens to the same view', async () => {
  const { page, context, problems } = await openPage(env, { acceptDownloads: true });
  await page.setInputFiles('#open-file', [
    { name: 'a.txt', mimeType: 'text/plain', buffer: Buffer.from('10,100\n11,100\n12,100\n') },
    { name: 'b.txt', mimeType: 'text/plain', buffer: Buffer.from('80:60\n81:60\n82:60\n83:60\n') },
  ]);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('a.txt'));
  assert.equal(await page.isVisible('#file-list'), true);
  await page.selectOption('#file-list', '1');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('b.txt'));
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['4']);

  // Drag and drop anywhere on the page.
  const transfer = await page.evaluateHandle(() => {
    const dt = new DataTransfer();
    dt.items.add(new File(['(30, 50)\n(31, 50)\n(32, 50)\n(33, 50)\n(34, 50)\n'], 'dropped.txt', { type: 'text/plain' }));
    return dt;
  });
  await page.dispatchEvent('main', 'drop', { dataTransfer: transfer });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('dropped.txt'));
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['5']);

  // A session file: the data, the settings and the view, reopened exactly.
  await page.fill('#threshold-number', '2');
  await page.fill('#min-weight-number', '2');
  const before = await tableRows(page);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-session')]);
  const path = `${ARTIFACTS}/session.json`;
  await download.saveAs(path);
  await page.reload();
  await page.fill('#threshold-number', '50');
  await page.setInputFiles('#open-file', path);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('dropped.txt'));
  assert.equal(await page.inputValue('#threshold-number'), '2');
  assert.deepEqual(await tableRows(page), before);
  assert.deepEqual(problems, []);
  await context.close();
});
