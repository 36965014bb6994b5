// End-to-end tests of bad uploads: an empty file, a binary file, a 2 GB file, a truncated session,
// a session from a newer sonarmap, scenes with absurd sizes. Each gets a clear message, the tab
// never freezes, and what was on show before — the map, the table, the source — stays.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { start, openPage, tableRows, canvasSummary, WWW } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const GOOD = '10,100\n11,100\n12,100\n80,60\n81,60\n82,60\n83,60\n';

/** What is on show: the source line, the table and the map's pixels. */
const shown = async (page) => ({
  source: await page.textContent('#source'),
  rows: await tableRows(page),
  map: (await canvasSummary(page)).hash,
});

/** Opens `file` through the Open control and waits for the Rig panel's message. */
async function openBad(page, file) {
  await page.evaluate(() => { const m = document.getElementById('rig-message'); m.hidden = true; m.textContent = ''; });
  await page.setInputFiles('#open-file', file);
  await page.waitForFunction(() => !document.getElementById('rig-message').hidden, null, { timeout: 10000 });
  return page.textContent('#rig-message');
}

test('empty, binary, truncated and newer files each say what is wrong, and the map on show stays', async () => {
  const { page, context, problems } = await openPage(env, { acceptDownloads: true });
  await page.setInputFiles('#open-file', { name: 'good.txt', mimeType: 'text/plain', buffer: Buffer.from(GOOD) });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('good.txt'));
  const before = await shown(page);
  assert.equal(before.rows.length, 2);

  assert.match(await openBad(page, { name: 'zero.txt', mimeType: 'text/plain', buffer: Buffer.alloc(0) }), /zero\.txt holds no readings/);
  assert.deepEqual(await shown(page), before, 'an empty file changes nothing');

  const png = readFileSync(join(WWW, 'icons', 'icon-512.png'));
  assert.match(await openBad(page, { name: 'photo.png', mimeType: 'image/png', buffer: png }), /photo\.png holds no readings/);
  assert.deepEqual(await shown(page), before, 'a binary file changes nothing');

  // A session file of this view, cut short, and one from a newer version.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-session')]);
  const session = Buffer.concat(await (await download.createReadStream()).toArray()).toString('utf8');
  assert.match(session, /"sonarmap_session": 1/);
  const cut = session.slice(0, Math.floor(session.length / 2));
  assert.match(await openBad(page, { name: 'cut.json', mimeType: 'application/json', buffer: Buffer.from(cut) }),
    /cut\.json: not a readable sonarmap session file/);
  assert.deepEqual(await shown(page), before, 'a truncated session changes nothing');
  const newer = session.replace('"sonarmap_session": 1', '"sonarmap_session": 99');
  assert.match(await openBad(page, { name: 'newer.json', mimeType: 'application/json', buffer: Buffer.from(newer) }),
    /newer\.json: this session file is format 99, newer than this sonarmap reads \(1\): update sonarmap/);
  assert.deepEqual(await shown(page), before, 'a newer session changes nothing');
  // The whole session still opens.
  await page.setInputFiles('#open-file', { name: 'whole.json', mimeType: 'application/json', buffer: Buffer.from(session) });
  await page.waitForFunction(() => document.getElementById('rig-message').hidden);
  assert.deepEqual((await shown(page)).rows, before.rows);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a 2 GB file is refused at once with a clear message; the tab stays responsive', async () => {
  const { page, context, problems } = await openPage(env);
  const before = await shown(page);
  // A File that says it is 2 GB (no 2 GB on disk): the input's file list is replaced for the
  // page's change handler.
  const t0 = Date.now();
  await page.evaluate(() => {
    const input = document.getElementById('open-file');
    const file = new File(['10,100\n'], 'lab-week.log', { type: 'text/plain' });
    Object.defineProperty(file, 'size', { value: 2 * 1024 ** 3 });
    const list = { 0: file, length: 1, item: (k) => (k === 0 ? file : null) };
    Object.defineProperty(input, 'files', { configurable: true, get: () => list });
    input.dispatchEvent(new Event('change'));
  });
  await page.waitForFunction(() => !document.getElementById('rig-message').hidden, null, { timeout: 5000 });
  const message = await page.textContent('#rig-message');
  assert.match(message, /lab-week\.log is 2\.1 GB: the page opens logs of up to 1 GB/);
  assert.match(message, /Split it/);
  assert.ok(Date.now() - t0 < 5000, 'refused at once');
  // Still answering, nothing lost, and no reading panel left behind.
  assert.equal(await page.evaluate(() => 1 + 1), 2);
  assert.equal(await page.isHidden('#load-panel'), true);
  assert.deepEqual(await shown(page), before);
  assert.deepEqual(problems, []);
  await context.close();
});

test('scenes with absurd sizes are refused with the reason, and the running scene stays', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  await page.click('#sim-pause');
  // The status line may still take in a tick's readings already under way: wait until it holds
  // still (on a busy machine, a frame or two after the click).
  let source = await page.textContent('#source');
  for (let tries = 0; tries < 20; tries += 1) {
    await page.waitForTimeout(150);
    const now = await page.textContent('#source');
    if (now === source) break;
    source = now;
  }
  const truth = await page.textContent('#truth-body');
  const scenes = {
    'huge.json': { name: 'huge', objects: [{ kind: 'round', centre: [0, 100], radius: 1e12 }] },
    'far.json': { name: 'far', objects: [{ kind: 'box', centre: [1e300, 0], width: 10, depth: 10, angle_deg: 0 }] },
    'negative.json': { name: 'negative', objects: [{ kind: 'round', centre: [0, 100], radius: -5 }] },
    'crowd.json': { name: 'crowd', objects: Array.from({ length: 20000 }, (_, k) => ({ kind: 'round', centre: [k % 100, 50], radius: 2 })) },
  };
  for (const [name, scene] of Object.entries(scenes)) {
    await page.evaluate(() => { document.getElementById('scene-message').hidden = true; });
    await page.setInputFiles('#scene-file', { name, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scene)) });
    await page.waitForFunction(() => !document.getElementById('scene-message').hidden, null, { timeout: 10000 });
    const message = await page.textContent('#scene-message');
    assert.match(message, /scene|object/i, `${name}: ${message}`);
    assert.doesNotMatch(message, /undefined|NaN|panicked/, `${name}: ${message}`);
    assert.equal(await page.textContent('#source'), source, `${name}: the running scene stays`);
    assert.equal(await page.textContent('#truth-body'), truth, `${name}: its objects stay`);
  }
  assert.deepEqual(problems, []);
  await context.close();
});
