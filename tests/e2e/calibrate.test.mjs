// End-to-end tests of issue 17 in the page: Calibrate… (click an object, type its true
// distance, repeat, apply) fits what `sonarmap calibrate` fits, and the threshold rule, the
// bridge and the beam estimate give the CLI's clusters.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, openPage } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ROOT = join(here, '..', '..');
const CLI = join(ROOT, 'target', 'debug', 'sonarmap');
// Two objects read 1.5 % short and truncated, at 80 cm (45°) and 200 cm (110°), four sweeps.
const SHORT = join(ROOT, 'tests', 'fixtures', 'i17-calibrate', 'input.txt');
// A wall at ~70 cm with stray echoes, and a far arc: the bridge and the rule matter.
const WALL = join(ROOT, 'tests', 'fixtures', 'i17-bridge', 'input.txt');

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

async function open(page, path, name) {
  await page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: readFileSync(path) });
  await page.waitForFunction((n) => document.getElementById('status').textContent.length > 0 &&
    (document.getElementById('source')?.textContent ?? n).includes(n), name);
}

/** Points at the shown cluster nearest `range` cm and clicks it. */
async function clickObject(page, range) {
  const clusters = await page.evaluate(() => window.sonarmap.clusters());
  const c = clusters.filter((k) => k.weight >= 3).reduce((a, b) => (Math.abs(b.range_cm - range) < Math.abs(a.range_cm - range) ? b : a));
  const [x, y] = await page.evaluate(([cx, cy]) => window.sonarmap.css_px_of(cx, cy), [c.x_cm, c.y_cm]);
  // The Calibrate… panel sits under Units, below the map: scroll back up to it, as a user does.
  await page.locator('#map').scrollIntoViewIfNeeded();
  const box = await page.locator('#map').boundingBox();
  await page.mouse.move(box.x + 1 + x, box.y + 1 + y);
  await page.waitForFunction(() => !document.getElementById('card').hidden);
  await page.mouse.click(box.x + 1 + x, box.y + 1 + y);
  await page.waitForFunction(() => /measured/.test(document.getElementById('calibrate-text').textContent));
}

test('Calibrate… fits the CLI\'s calibration from two clicked objects and decodes with it', async () => {
  const { page, context, problems } = await openPage(env);
  await open(page, SHORT, 'short.txt');
  const before = await page.evaluate(() => window.sonarmap.clusters());
  await page.click('#calibrate');
  assert.equal(await page.isVisible('#calibrate-panel'), true);
  await clickObject(page, 78);
  await page.fill('#calibrate-distance', '80');
  await page.click('#calibrate-add');
  await clickObject(page, 197);
  await page.fill('#calibrate-distance', '200');
  await page.click('#calibrate-add');
  assert.match(await page.textContent('#calibrate-list'), /^80 cm at 4\d(\.\d)?°\n200 cm at 1[01]\d(\.\d)?°\n$/);
  await page.click('#calibrate-apply');
  await page.waitForFunction(() => /Applied/.test(document.getElementById('calibrate-text').textContent));
  // The CLI, on the same file and targets.
  const cli = spawnSync(CLI, ['calibrate', SHORT, '--target', '80@45', '--target', '200@110'], { encoding: 'utf8' });
  assert.equal(cli.status, 0, cli.stderr);
  const [, scale, offset] = cli.stdout.match(/^--range-scale (\S+) --range-offset (\S+)/);
  assert.equal(await page.inputValue('#dec-range-scale'), scale);
  assert.equal(await page.inputValue('#dec-range-offset'), offset);
  assert.match(await page.textContent('#calibrate-text'), new RegExp(`--range-scale ${scale} --range-offset ${offset}$`));
  // The file is decoded again with it: the objects' ranges come out at their true distances.
  await page.waitForFunction((b) => JSON.stringify(window.sonarmap.clusters().map((c) => c.range_cm)) !== b,
    JSON.stringify(before.map((c) => c.range_cm)));
  const after = await page.evaluate(() => window.sonarmap.clusters());
  const near = (r) => after.filter((c) => c.weight >= 3).map((c) => c.range_cm).reduce((a, b) => (Math.abs(b - r) < Math.abs(a - r) ? b : a));
  assert.ok(Math.abs(near(80) - 80) < 1.0, `near can at ${near(80)}`);
  assert.ok(Math.abs(near(200) - 200) < 1.5, `far can at ${near(200)}`);
  // Kept in the settings: a share link carries it.
  assert.match(await page.evaluate(() => window.sonarmap.share_link()), new RegExp(`range_scale=${scale.replace('.', '\\.')}`));
  // And the analysis with it is the CLI's with the printed options.
  const cliRows = spawnSync(CLI, ['analyze', SHORT, '--json', '--range-scale', scale, '--range-offset', offset], { encoding: 'utf8' });
  const theirs = JSON.parse(cliRows.stdout).clusters;
  assert.deepEqual(after.map((c) => c.x_cm.toFixed(3)), theirs.map((c) => c.x_cm.toFixed(3)));
  // A pick on empty map says so; Close hides the panel.
  await page.click('#calibrate');
  await page.locator('#map').scrollIntoViewIfNeeded();
  const box = await page.locator('#map').boundingBox();
  // A corner of the fitted map: no object there.
  await page.mouse.move(box.x + 15, box.y + 15);
  await page.mouse.click(box.x + 15, box.y + 15);
  await page.waitForFunction(() => /No object there/.test(document.getElementById('calibrate-text').textContent));
  await page.click('#calibrate-close');
  assert.equal(await page.isVisible('#calibrate-panel'), false);
  assert.deepEqual(problems, []);
  await context.close();
});

test('the threshold rule, the bridge and the beam estimate give the CLI\'s clusters', async () => {
  const { page, context, problems } = await openPage(env);
  await open(page, WALL, 'wall.txt');
  const plain = (await page.evaluate(() => window.sonarmap.clusters())).length;
  await page.selectOption('#threshold-rule', 'range');
  await page.fill('#bridge', '1');
  await page.dispatchEvent('#bridge', 'change');
  await page.selectOption('#estimate', 'beam');
  await page.fill('#beam-width', '20');
  await page.dispatchEvent('#beam-width', 'change');
  await page.waitForFunction((n) => window.sonarmap.clusters().length < n, plain);
  const ours = await page.evaluate(() => window.sonarmap.clusters());
  const args = ['analyze', WALL, '--json', '--threshold-rule', 'range', '--bridge', '1', '--estimate', 'beam', '--beam-width', '20'];
  const cli = spawnSync(CLI, args, { encoding: 'utf8' });
  assert.equal(cli.status, 0, cli.stderr);
  const theirs = JSON.parse(cli.stdout).clusters;
  assert.deepEqual(ours.map((c) => [c.sweep, c.cluster, c.weight, c.x_cm.toFixed(3), c.y_cm.toFixed(3)]),
    theirs.map((c) => [c.sweep, c.cluster, c.weight, c.x_cm.toFixed(3), c.y_cm.toFixed(3)]));
  const link = await page.evaluate(() => window.sonarmap.share_link());
  assert.match(link, /rule=range&bridge=1&beam=20/);
  // A bad bridge is refused with its message; the last good value stays.
  await page.fill('#bridge', '11');
  await page.dispatchEvent('#bridge', 'change');
  assert.match(await page.textContent('#error'), /bridge must be a whole number of particles from 0 \(none\) to 10/);
  assert.equal((await page.evaluate(() => window.sonarmap.clusters())).length, ours.length);
  // Explain mode tells the range rule's numbers.
  await page.click('#explain-panel summary');
  await page.waitForFunction(() => /^Step 1 of/.test(document.getElementById('explain-count').textContent));
  await page.click('#explain-step');
  const words = await page.textContent('#explain-text');
  assert.match(words, /the range rule: [\d.]+·sin [\d.]+°\/sin\(30° − [\d.]+°\) \+ 3 = [\d.]+ cm, at least the fixed 10 cm/);
  assert.deepEqual(problems.filter((p) => !/bridge must be/.test(p)), []);
  await context.close();
});
