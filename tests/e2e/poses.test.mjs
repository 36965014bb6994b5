// End-to-end tests of issue 19's page half: Estimate poses in the accumulate panel places the
// stops of a log a rig carried round a room (its #stop lines) as `sonarmap analyze
// --estimate-poses` does, lists them, fuses a stop only once accepted, draws each vantage point
// (dragged, it moves and the map fuses again) and takes a typed pose; a symmetric room is
// ambiguous and never fused. The search runs in a worker (www/worker.js with `poses`): its answer
// is read as it reaches the page (a spy on Worker), the button is busy while it runs and takes
// no second click, and a worker that fails says so.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, openPage, openLive } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ROOT = join(here, '..', '..');
const CLI = join(ROOT, 'target', 'debug', 'sonarmap');
const skip = !existsSync(CLI) && 'build the CLI first';
// The options the page's accumulated view is set to below.
const OPTIONS = ['--min-weight', '3', '--method', 'linkage', '--all', '--min-neighbours', '3'];

// Run before the page's scripts: counts the workers started and keeps the numbers each answers.
const WORKER_SPY = `(() => {
  const Real = window.Worker;
  window.__workers = [];
  window.__answers = [];
  window.Worker = class extends Real {
    constructor(url, options) {
      super(url, options);
      window.__workers.push(String(url));
      this.addEventListener('message', (e) => { if (e.data && e.data.numbers) window.__answers.push(Array.from(e.data.numbers)); });
    }
  };
})();`;

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** The log `sonarmap simulate` writes for a scene (the same bytes every time). */
function simulate(scene, sweeps) {
  const out = spawnSync(CLI, ['simulate', '--scene', scene, '--sweeps', String(sweeps)], { encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  return out.stdout;
}

/** `sonarmap analyze --estimate-poses --json` with OPTIONS on `log`. */
function cli(log, extra = ['--estimate-poses']) {
  const out = spawnSync(CLI, ['analyze', '-', '--json', ...OPTIONS, ...extra], { input: log, encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  return JSON.parse(out.stdout);
}

/** Opens `log` in the page and accumulates all its sweeps with OPTIONS. */
async function open(page, name, log) {
  await page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(log) });
  await page.waitForFunction((n) => document.getElementById('source').textContent.includes(n), name);
  if (!(await page.evaluate(() => document.querySelector('.fusion').open))) await page.click('.fusion summary');
  await page.fill('#min-weight-number', '3');
  await page.fill('#min-neighbours', '3');
  await page.dispatchEvent('#min-neighbours', 'change');
  await page.selectOption('#view-mode', 'accumulate');
}

const rows = (page) => page.$$eval('#stop-list li', (lis) => lis.map((li) => li.textContent));
const clusters = (page) => page.evaluate(() => window.sonarmap.clusters().map((c) => [c.x_cm, c.y_cm, c.weight]));

test('Estimate poses places the stops as the CLI does, fuses them once accepted, and takes a drag and a typed pose', { skip }, async () => {
  const { page, context, problems } = await openLive(env, [WORKER_SPY]);
  const log = simulate('room-tour', 8);
  await open(page, 'room-tour.txt', log);
  const before = await clusters(page);
  // Busy while the worker runs: a second click starts nothing.
  const busy = await page.evaluate(() => {
    const b = document.getElementById('estimate-poses');
    b.click();
    const seen = [b.disabled, b.textContent];
    b.click();
    return seen;
  });
  assert.deepEqual(busy, [true, 'Estimating poses…']);
  await page.waitForFunction(() => document.querySelectorAll('#stop-list li').length === 4);
  // One pose search (the objects worker, www/objects.js, may start beside it with the map).
  assert.deepEqual(await page.evaluate(() => window.__workers.filter((u) => u.endsWith('worker.js'))), ['worker.js'], 'one run');
  assert.deepEqual(await page.$eval('#estimate-poses', (b) => [b.disabled, b.textContent]), [false, 'Estimate poses']);
  const listed = await rows(page);
  assert.match(listed[0], /^Stop 1 \(sweeps 1–2\): the world frame/);
  assert.match(listed[1], /^Stop 2 \(sweeps 3–4\): placed: press Accept.* · at 69\.5 cm, 11\.4 cm, 12\.1° · residual 3\.27 cm · 9 \(6 matched\) landmarks/);
  assert.match(listed[2], /^Stop 3 \(sweeps 5–6\): placed: press Accept/);
  assert.match(listed[3], /^Stop 4 \(sweeps 7–8\): not enough landmarks: only 4 of its 5 objects line up with the map.*Not fused: set its pose above \(sweeps 7–8\) or drag it on the map/);
  // Page = CLI: each stop's pose and residual as the worker answered them (7 numbers a stop:
  // first, last, placed, x, y, heading, residual), to the bit.
  const theirs = cli(log);
  const [ours] = await page.evaluate(() => window.__answers);
  assert.equal(ours.length, 7 * theirs.vantage_points.length);
  theirs.vantage_points.forEach((v, k) => {
    const want = v.pose ? [v.pose.x, v.pose.y, v.pose.heading_deg] : [NaN, NaN, NaN];
    assert.deepEqual(ours.slice(7 * k + 3, 7 * k + 7), [...want, v.residual_cm ?? NaN], `stop ${k + 1}`);
    assert.deepEqual(ours.slice(7 * k, 7 * k + 3), [...v.sweeps, v.status === 'placed' ? 1 : 0], `stop ${k + 1}`);
  });
  // Estimated, nothing fused yet.
  assert.deepEqual(await clusters(page), before);
  assert.match(await page.textContent('#pose-list'), /^No poses set/);
  // Accept stop 2: its sweeps move there, and the map's clusters change.
  await page.click('#stop-list li[data-stop="2"] button');
  await page.waitForFunction(() => document.getElementById('pose-list').textContent.startsWith('Sweeps 3–4: x '));
  const second = theirs.vantage_points[1].pose;
  assert.ok((await page.textContent('#pose-list')).startsWith(`Sweeps 3–4: x ${String(second.x).slice(0, 6)}`));
  assert.match((await rows(page))[1], /placed, and in use on the map/);
  assert.notDeepEqual(await clusters(page), before);
  // Accept all: the CLI's fused clusters.
  assert.equal(await page.isVisible('#accept-all'), true);
  await page.click('#accept-all');
  assert.equal(await page.isVisible('#accept-all'), false);
  const fused = await clusters(page);
  assert.equal(fused.length, theirs.clusters.length);
  fused.forEach(([x, y, w], k) => {
    const t = theirs.clusters[k];
    assert.ok(Math.abs(x - t.x_cm) <= 1e-6 && Math.abs(y - t.y_cm) <= 1e-6 && w === t.weight, `${k}: ${x},${y} ${t.x_cm},${t.y_cm}`);
  });
  // Drag stop 3's vantage point 40 px right: it moves (and so do its sweeps' clusters).
  const third = theirs.vantage_points[2].pose;
  const [sx, sy] = await page.evaluate(([x, y]) => window.sonarmap.css_px_of(x, y), [third.x, third.y]);
  await page.locator('#map').scrollIntoViewIfNeeded();
  const box = await page.locator('#map').boundingBox();
  await page.mouse.move(box.x + 1 + sx, box.y + 1 + sy);
  await page.mouse.down();
  for (let k = 1; k <= 4; k += 1) await page.mouse.move(box.x + 1 + sx + 10 * k, box.y + 1 + sy);
  await page.mouse.up();
  const moved = (await page.textContent('#pose-list')).split('\n').find((l) => l.startsWith('Sweeps 5–6'));
  const x = Number(moved.match(/x (-?[\d.]+) cm/)[1]);
  assert.ok(x > third.x + 5, `dragged right: ${moved}`);
  assert.ok(moved.includes(`heading ${String(third.heading_deg).slice(0, 6)}`), `the heading is kept: ${moved}`);
  assert.notDeepEqual(await clusters(page), fused);
  assert.equal(await page.evaluate(() => window.sonarmap.zoom()), 1, 'a drag of a stop does not pan the map');
  // Type stop 4's pose in the fieldset: in use at once.
  const typed = await clusters(page);
  for (const [id, v] of [['pose-first', '7'], ['pose-last', '8'], ['pose-x', '-40'], ['pose-y', '120'], ['pose-heading', '180']]) {
    await page.fill(`#${id}`, v);
  }
  await page.click('#pose-add');
  assert.match((await rows(page))[3], /In use: the pose set by hand \(listed above\) · 5 landmarks/);
  assert.match(await page.textContent('#pose-list'), /Sweeps 7–8: x -40 cm, y 120 cm, heading 180°/);
  assert.notDeepEqual(await clusters(page), typed);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a symmetric room is reported ambiguous, with what to do, and never fused', { skip }, async () => {
  const { page, context, problems } = await openPage(env);
  const log = simulate('symmetric-room', 4);
  await open(page, 'symmetric.txt', log);
  const before = await clusters(page);
  await page.click('#estimate-poses');
  await page.waitForFunction(() => document.querySelectorAll('#stop-list li').length === 2);
  const [, second] = await rows(page);
  assert.match(second, /^Stop 2 \(sweeps 3–4\): ambiguous: it fits as well at .* as at .* \(the room looks the same both ways\)\. Not fused: set its pose above \(sweeps 3–4\) or drag it on the map, or add an object that breaks the symmetry/);
  assert.equal(await page.locator('#stop-list button').count(), 0, 'nothing to accept');
  assert.equal(await page.isVisible('#accept-all'), false);
  assert.deepEqual(await clusters(page), before);
  assert.equal(cli(log).vantage_points[1].status, 'ambiguous');
  // No stops at all: the message says how to give them.
  // (The search's own message, from its worker.)
  await open(page, 'plain.txt', '0,50\n1,50\n2,50\n');
  await page.click('#estimate-poses');
  await page.waitForFunction(() => !document.getElementById('error').hidden);
  assert.match(await page.textContent('#error'), /^Estimate poses needs to know where the rig stood still: put a #stop line/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a pose search whose worker fails says so, and the button comes back', { skip }, async () => {
  // No service worker: it would answer from its cache, past the route.
  const { page, context } = await openPage(env, { serviceWorkers: 'block' });
  await context.route('**/pkg/worker/sonarmap_bg.wasm', (route) => route.fulfill({ status: 404, body: 'gone' }));
  await open(page, 'room-tour.txt', simulate('room-tour', 4));
  await page.click('#estimate-poses');
  await page.waitForFunction(() => !document.getElementById('error').hidden);
  assert.match(await page.textContent('#error'), /^Estimate poses failed: /);
  assert.deepEqual(await page.$eval('#estimate-poses', (b) => [b.disabled, b.textContent]), [false, 'Estimate poses']);
  assert.equal(await page.locator('#stop-list li').count(), 0);
  await context.close();
});
