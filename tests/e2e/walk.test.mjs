// End-to-end tests of issue 18's moving scenes in the page: the simulated rig walking people (the
// moving presets in the Scene menu), the Objects table following one with its speed, the
// ground-truth panel's MOT measures (the objects worker's, against where each true object was
// when each sweep saw it), the page's objects equal to `sonarmap track`'s on the same sweeps, and
// the scene editor's "Walk to…" giving a loaded scene's person a walk it then makes.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, openPage, ARTIFACTS } from './harness.mjs';

const CLI = join(dirname(fileURLToPath(import.meta.url)), '..', '..', 'target', 'debug', 'sonarmap');
const noCli = !existsSync(CLI) && 'build the CLI first (cargo build)';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** The Objects table's rows as arrays of cell texts. */
const objectRows = (page) => page.$$eval('#objects-body tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
/** The ground-truth table's rows. */
const truthRows = (page) => page.$$eval('#truth-body tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
/** The sweeps the simulated rig has made (the timeline's count). */
const sweeps = async (page) => Number((await page.textContent('#timeline-label')).match(/of (\d+)/)[1]);

/** Waits until the rig has made `n` more sweeps than now (5.4 s each) and the worker answered. */
async function waitSweeps(page, n) {
  const target = (await sweeps(page)) + n;
  await page.waitForFunction((t) => Number(document.getElementById('timeline-label').textContent.match(/of (\d+)/)[1]) >= t, target, { timeout: 8000 * n });
  await page.waitForFunction((t) => Number(document.getElementById('objects').dataset.sweep) >= t - 1, target);
}

/** `sonarmap simulate --scene SCENE --sweeps N | sonarmap track -`: the CSV of the CLI on the
 * bytes the page's rig sent for its first `n` sweeps (crates/sim/src/rig.rs tests they are the
 * same bytes). */
function cliTrack(scene, n, args) {
  const log = join(ARTIFACTS, `${scene}-${n}.txt`);
  const sim = spawnSync(CLI, ['simulate', '--scene', scene, '--sweeps', String(n), '-o', log], { encoding: 'utf8' });
  assert.equal(sim.status, 0, sim.stderr);
  const out = spawnSync(CLI, ['track', log, ...args], { encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  return out.stdout;
}

/** Pauses the rig and checks the page's objects CSV (every finished sweep's rows) against the
 * CLI's on the same sweeps: ids, certainties, positions, speeds, byte for byte. */
async function sameAsCli(page, scene) {
  await page.click('#sim-pause');
  // The worker's answer after the newest finished sweep (a tick under way may finish one more).
  let n = -1;
  for (let tries = 0; tries < 40; tries += 1) {
    const now = Number(await page.getAttribute('#objects', 'data-sweep'));
    if (now === n && now === (await sweeps(page)) - 1) break;
    n = now;
    await page.waitForTimeout(250);
  }
  assert.ok(n >= 3, `${scene}: ${n} finished sweeps`);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-objects-csv')]);
  const path = join(ARTIFACTS, `${scene}-objects.csv`);
  await download.saveAs(path);
  const ours = readFileSync(path, 'utf8');
  // The page's clustering settings (its link's), as the CLI's options.
  const link = new URL(await page.evaluate(() => window.sonarmap.share_link())).searchParams;
  const options = { threshold: '--threshold', min_weight: '--min-weight', method: '--method', min_neighbours: '--min-neighbours',
    estimate: '--estimate', rule: '--threshold-rule', bridge: '--bridge', beam: '--beam-width' };
  const args = Object.entries(options).flatMap(([key, flag]) => [flag, link.get(key)]);
  const cli = cliTrack(scene, n, args);
  const upTo = (csv) => csv.trim().split('\n').filter((l, k) => k === 0 || Number(l.split(',')[0]) <= n).join('\n');
  assert.equal(upTo(ours), upTo(cli), `${scene}: the page's objects after ${n} sweeps are the CLI's`);
  await page.click('#sim-pause');
  return n;
}

/** The MOT line's figures: sweeps, MOTA, switches, missed, false objects. */
function measures(line) {
  const m = line.match(/^Tracking, (\d+) sweeps?: MOTA (-?[\d.]+|—) · (\d+) identity switch(?:es)? · (\d+) missed · (\d+) false objects?$/);
  assert.ok(m, `the MOT line: ${line}`);
  return { sweeps: Number(m[1]), mota: m[2], switches: Number(m[3]), missed: Number(m[4]), falseObjects: Number(m[5]) };
}

test('the moving presets: one moving track with its speed in the Objects table, the MOT in the truth panel, the CLI\'s objects', { skip: noCli }, async () => {
  const { page, context, problems } = await openPage(env, { query: '', acceptDownloads: true });
  await page.selectOption('#scene-preset', 'person-crossing');
  assert.match(await page.textContent('#source'), /simulated rig · person-crossing/);
  // The person is in reach for about 19 s from the start: three finished sweeps see them walk.
  await waitSweeps(page, 3);
  const rows = await objectRows(page);
  const moving = rows.filter((r) => Number(r[5]) > 0);
  assert.ok(moving.length >= 1, `a moving object: ${JSON.stringify(rows)}`);
  const speed = Math.max(...moving.map((r) => Number(r[5])));
  assert.ok(speed > 20 && speed < 50, `the walk is 35 cm/s: ${JSON.stringify(moving)}`);
  assert.ok(await page.isVisible('#truth-tracking'));
  const line = await page.textContent('#truth-tracking');
  const m = measures(line);
  assert.ok(m.sweeps >= 3, line);
  const truth = await truthRows(page);
  const person = truth.find((r) => r[0] === 'person');
  assert.ok(person, JSON.stringify(truth));
  assert.match(person[4], /^#\d+, [\d.]+ cm$/, `the person's track and its error: ${JSON.stringify(person)}`);
  // Its error is to its outline where it was when each sweep saw it: the beam's width at 1.5 m.
  assert.ok(Number(person[4].match(/([\d.]+) cm/)[1]) < 30, JSON.stringify(person));
  console.log(`# person-crossing: ${line}; ${truth.map((r) => `${r[0]} ${r[4]}`).join('; ')}; moving ${JSON.stringify(moving)}`);
  await page.screenshot({ path: `${ARTIFACTS}/person-crossing.png` });
  await sameAsCli(page, 'person-crossing');
  // Two people: the same panel (figures printed for the record).
  await page.selectOption('#scene-preset', 'two-crossing');
  await waitSweeps(page, 3);
  const two = await page.textContent('#truth-tracking');
  measures(two);
  console.log(`# two-crossing: ${two}; ${(await truthRows(page)).map((r) => `${r[0]} ${r[4]}`).join('; ')}`);
  await sameAsCli(page, 'two-crossing');
  assert.deepEqual(problems, []);
  await context.close();
});

test('the scene editor gives a person a walk: its truth moves and its track gets a speed', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  // A loaded scene (read by the objects worker): a back wall, and a person standing 250 cm to the
  // left, where person-crossing's walker passes.
  const standing = { name: 'hall', objects: [{ kind: 'wall', a: [-400, 330], b: [400, 330] }, { kind: 'round', centre: [-250, 150], radius: 20, label: 'walker' }] };
  await page.setInputFiles('#scene-file', { name: 'hall.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(standing)) });
  await page.waitForFunction(() => /simulated rig · hall/.test(document.getElementById('source').textContent));
  await page.click('#sim-pause');
  // Nothing picked: said so.
  await page.click('#scene-walk');
  assert.match(await page.textContent('#scene-message'), /Pick a can or a person first/);
  // Pick the person on the map.
  await page.check('#edit-scene');
  // Where the map is now (a message shown under the Scene panel moves it down the page).
  const click = async ([cx, cy]) => {
    await page.locator('#map').scrollIntoViewIfNeeded();
    const box = await page.locator('#map').boundingBox();
    const [x, y] = await page.evaluate(([x, y]) => window.sonarmap.css_px_of(x, y), [cx, cy]);
    await page.mouse.click(box.x + x, box.y + y);
  };
  await click([-250, 150]);
  // Not a speed: said so, nothing armed.
  await page.fill('#scene-speed', '0');
  await page.click('#scene-walk');
  assert.match(await page.textContent('#scene-message'), /speed must be above 0/);
  await page.fill('#scene-speed', '20');
  await page.click('#scene-walk');
  assert.match(await page.textContent('#scene-message'), /click the map where it should walk to/);
  const to = [150, 150];
  await click(to);
  assert.equal(await page.isHidden('#scene-message'), true, 'done: the message goes');
  assert.match(await page.textContent('#source'), /simulated rig · hall/, 'the walk restarted the rig on the edited scene');
  // The walk is in the scene (and its links and saved files).
  const sceneOf = async () => JSON.parse(new URL(await page.evaluate(() => window.sonarmap.share_link())).searchParams.get('scene'));
  const walker = (await sceneOf()).objects.find((o) => o.kind === 'round');
  assert.equal(walker.path.speed_cm_s, 20);
  assert.ok(Math.hypot(walker.path.points[0][0] - to[0], walker.path.points[0][1] - to[1]) < 3, JSON.stringify(walker.path));
  assert.ok(Math.hypot(walker.centre[0] + 250, walker.centre[1] - 150) < 1, `it walks from where it stood: ${JSON.stringify(walker)}`);
  if ((await page.textContent('#sim-pause')) === 'Resume') await page.click('#sim-pause');
  // 400 cm at 20 cm/s: twenty seconds of walking, into a fourth sweep (a track is moving once
  // seen three times; `sonarmap track` on this scene finds 18 cm/s).
  await waitSweeps(page, 3);
  const rows = await objectRows(page);
  const moving = rows.filter((r) => Number(r[5]) > 0);
  assert.ok(moving.length >= 1, `the person's track moves: ${JSON.stringify(rows)}`);
  const speed = Math.max(...moving.map((r) => Number(r[5])));
  assert.ok(speed > 10 && speed < 30, `the walk is 20 cm/s: ${JSON.stringify(moving)}`);
  // The truth moved with it: its track stayed within the match distance of where it was.
  const truth = await truthRows(page);
  const row = truth.find((r) => r[0] === 'walker');
  assert.ok(row, JSON.stringify(truth));
  assert.match(row[4], /^#\d+.*, [\d.]+ cm$/, JSON.stringify(truth));
  const line = await page.textContent('#truth-tracking');
  measures(line);
  console.log(`# walked in the editor: ${line}; walker ${row[4]}; moving ${JSON.stringify(moving)}`);
  // Stand still: the walk goes (the person is still picked).
  await page.click('#scene-stand');
  const still = (await sceneOf()).objects.find((o) => o.kind === 'round');
  assert.equal(still.path, undefined, JSON.stringify(still));
  assert.deepEqual(problems, []);
  await context.close();
});
