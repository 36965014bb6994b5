// End-to-end tests of issue 18 in the page: the Objects table (the object memory fed each
// finished sweep, in the objects worker www/objects.js), its exports equal to `sonarmap track` on the same log (a file, and the same
// bytes through the fake serial port), the timeline rewinding it, the simulator's static scene
// keeping its ids while the certainty climbs, and an object deleted in the scene editor while the
// rig runs shown as gone within three sweeps.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, openPage, openLive, ARTIFACTS } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ROOT = join(here, '..', '..');
const CLI = join(ROOT, 'target', 'debug', 'sonarmap');
const FIXTURE = join(ROOT, 'tests', 'fixtures', 'i18-track', 'input.txt');
const noCli = !existsSync(CLI) && 'build the CLI first (cargo build)';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** Waits until the Objects table shows the objects worker's answer after sweep `sweep` (1-based;
 * the table says the sweep its objects are after), when given. */
const answered = (page, sweep = null) => page.waitForFunction(
  (n) => n === null || document.getElementById('objects').dataset.sweep === String(n), sweep);

/** The Objects table's rows as arrays of cell texts, once the worker has answered. */
async function objectRows(page, sweep = null) {
  await answered(page, sweep);
  return page.$$eval('#objects-body tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
}

async function save(page, button) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  const path = join(ARTIFACTS, download.suggestedFilename());
  await download.saveAs(path);
  return { name: download.suggestedFilename(), text: readFileSync(path, 'utf8') };
}

/** `sonarmap track FILE [args]`'s standard output. */
function track(file, args = []) {
  const out = spawnSync(CLI, ['track', file, ...args], { encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  return out.stdout;
}

/** The CLI's CSV rows of sweep `sweep` as the table shows them: id, state, sightings, first, last seen. */
function cliRows(csv, sweep) {
  return csv.trim().split('\n').slice(1).map((l) => l.split(','))
    .filter((c) => Number(c[0]) === sweep)
    .map((c) => [c[1], c[5], c[9], c[10], c[11], c[12]]);
}
const tableKey = (rows) => rows.map((r) => [r[0], r[1], r[6], r[7], r[8], r[9]]);

/** The JSON documents of page and CLI, the source's name aside (a path for one, a name for the other). */
function sameDoc(ours, theirs) {
  const a = JSON.parse(ours);
  const b = JSON.parse(theirs);
  assert.equal(a.source, 'input.txt');
  delete a.source;
  delete b.source;
  assert.deepEqual(a, b);
}

test('a file: the Objects table and its exports are `sonarmap track`\'s, and the timeline rewinds them', { skip: noCli }, async () => {
  const { page, context, problems, requests } = await openPage(env, { acceptDownloads: true });
  await page.setInputFiles('#open-file', FIXTURE);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('input.txt'));
  const csv = track(FIXTURE);
  assert.deepEqual(tableKey(await objectRows(page, 7)), cliRows(csv, 7), 'after the last sweep');
  // The memory runs in its worker, started on demand.
  assert.ok(requests.some((u) => u.endsWith('/objects.js')), 'the objects worker was started');
  const ours = await save(page, '#export-objects-csv');
  assert.equal(ours.name, 'input-objects.csv');
  assert.equal(ours.text, csv, 'the CSV byte for byte');
  sameDoc((await save(page, '#export-objects-json')).text, track(FIXTURE, ['--json']));
  // Rewound: each sweep's objects, as the CLI printed them after that sweep.
  await page.focus('#timeline');
  await page.keyboard.press('Home');
  for (let sweep = 1; sweep <= 7; sweep += 1) {
    assert.equal(await page.textContent('#timeline-label'), `Sweep ${sweep} of 7${sweep === 7 ? ' (newest)' : ''}`);
    assert.deepEqual(tableKey(await objectRows(page, sweep)), cliRows(csv, sweep), `sweep ${sweep}`);
    await page.keyboard.press('ArrowRight');
  }
  // A parameter change runs the memory again: as the CLI with that parameter.
  await page.fill('#min-weight-number', '3');
  await page.dispatchEvent('#min-weight-number', 'input');
  assert.equal((await save(page, '#export-objects-csv')).text, track(FIXTURE, ['--min-weight', '3']));
  // On the map: the ids, drawn only where there are objects.
  const caption = await page.textContent('#objects caption');
  assert.match(caption, /Objects/);
  assert.equal(await page.getAttribute('#objects th:first-child', 'scope'), 'col');
  assert.deepEqual(problems, []);
  await context.close();
});

test('the same bytes through the fake serial port: live the finished sweeps, unplugged the CLI\'s', { skip: noCli }, async () => {
  const { page, context, problems } = await openLive(env);
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
  const bytes = readFileSync(FIXTURE, 'utf8');
  const csv = track(FIXTURE);
  for (let at = 0; at < bytes.length; at += 4096) {
    await page.evaluate((d) => window.__fakeSerial.port.feed(d), bytes.slice(at, at + 4096));
  }
  await page.waitForFunction(() => document.getElementById('timeline-label').textContent.includes('of 7'));
  // Sweep 7 is still being swept: the table shows the memory after sweep 6.
  await page.waitForFunction(() => document.querySelectorAll('#objects-body tr').length > 0);
  assert.deepEqual(tableKey(await objectRows(page, 6)), cliRows(csv, 6));
  await page.click('#disconnect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('disconnected'));
  assert.deepEqual(tableKey(await objectRows(page, 7)), cliRows(csv, 7));
  assert.equal((await save(page, '#export-objects-csv')).text, csv);
  assert.deepEqual(problems, []);
  await context.close();
});

/** The sweeps the simulated rig has made (the timeline's count). */
const sweeps = async (page) => Number((await page.textContent('#timeline-label')).match(/of (\d+)/)[1]);

/** Waits until the rig has made `n` more sweeps than now (5.4 s each), then one frame. */
async function waitSweeps(page, n) {
  const target = (await sweeps(page)) + n;
  await page.waitForFunction((t) => Number(document.getElementById('timeline-label').textContent.match(/of (\d+)/)[1]) >= t, target, { timeout: 8000 * n });
  // The objects worker's answer after the newest finished sweep is on show.
  await page.waitForFunction((t) => Number(document.getElementById('objects').dataset.sweep) >= t - 1, target);
}

test('the simulator: a still scene keeps its ids as the certainty climbs; a deleted can is gone within three sweeps', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  await page.selectOption('#scene-preset', 'empty-room');
  await page.click('#add-can');
  // The can is picked (just added); watch it for two sweeps.
  await waitSweeps(page, 2);
  const can = [70 * Math.cos(Math.PI / 3), 70 * Math.sin(Math.PI / 3)];
  const near = (r) => Math.hypot(Number(r[3]) - can[0], Number(r[4]) - can[1]) < 10;
  const first = await objectRows(page);
  const seen = first.find(near);
  assert.ok(seen, `an object at the can: ${JSON.stringify(first)}`);
  assert.equal(seen[1], 'tracked');
  await waitSweeps(page, 1);
  const second = await objectRows(page);
  // Every object tracked keeps its id (a wall's face seen anew may add one); seen again, its
  // certainty climbs.
  const tracked = first.filter((r) => r[1] === 'tracked');
  assert.ok(tracked.length >= 2, JSON.stringify(first));
  for (const before of tracked) {
    const r = second.find((s) => s[0] === before[0]);
    assert.ok(r, `object ${before[0]} is still there: ${JSON.stringify(second)}`);
    if (r[1] === 'tracked') assert.ok(Number(r[2]) > Number(before[2]), `object ${r[0]}'s certainty climbs: ${before[2]} → ${r[2]}`);
  }
  const again = second.find(near);
  assert.equal(again[0], seen[0], 'the can keeps its id');
  assert.ok(Number(again[2]) > Number(seen[2]), `the can's certainty climbs: ${seen[2]} → ${again[2]}`);
  console.log(`# objects after two sweeps ${JSON.stringify(first)}, after three ${JSON.stringify(second)}`);
  // Deleted while the rig runs: missed sweep after sweep, gone within three (and the one sweep
  // the beam may have seen it before the deletion).
  const id = seen[0];
  const at = await sweeps(page);
  await page.click('#scene-delete');
  await page.waitForFunction(() => document.querySelectorAll('#truth-body tr').length === 0, null, { timeout: 2000 }).catch(() => {});
  let gone = null;
  const states = [];
  const deadline = Date.now() + 6 * 6000;
  while (gone === null && Date.now() < deadline) {
    const row = (await objectRows(page)).find((r) => r[0] === id);
    // The sweep being swept after the one the table's objects are after (the worker answers a
    // moment after each sweep ends).
    const now = Number(await page.getAttribute('#objects', 'data-sweep')) + 1;
    states.push(`${now}:${row ? row[1] : 'dropped'}:${row ? row[2] : '0'}`);
    if (!row || row[1] === 'gone') gone = now;
    else await page.waitForTimeout(250);
  }
  assert.ok(gone !== null, `object ${id}: ${states.join(' ')}`);
  // Each finished sweep's state (`n` counts the one being swept too: sweep n - 1 finished).
  const after = new Map();
  const certainty = new Map();
  for (const st of states) {
    const [n, state, c] = st.split(':');
    certainty.set(Number(n) - 1, Number(c));
    if (Number(n) - 1 > at) after.set(Number(n) - 1, state);
  }
  const fates = [...after.values()];
  assert.ok(!fates.includes('tracked'), `not seen again: ${states.join(' ')}`);
  assert.ok(fates.includes('missing') && fates.at(-1) !== 'missing', `missed, then gone: ${states.join(' ')}`);
  // Gone within three sweeps that looked at its bearing: a miss halves its certainty; a sweep
  // whose beam heard a nearer echo there (occlusion: the simulator's stray near echoes do it
  // too) or did not look leaves it (and the state: `unseen`, or `missing` after a miss).
  const looked = [...after.keys()].filter((k) => after.get(k) === 'gone' || certainty.get(k) < (certainty.get(k - 1) ?? Infinity)).length;
  assert.ok(looked <= 3, `gone after ${looked} sweeps that looked: ${states.join(' ')}`);
  console.log(`# deleted can: ${fates.join(', ')} (${fates.length} sweeps, ${looked} that looked)`);
  assert.deepEqual(problems, []);
  await context.close();
});
