// End-to-end tests of a 100 MB log: read by the worker in slices with a progress bar and
// Cancel, while the page keeps drawing frames and answering.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openPage, tableRows, decodeFloor } from './harness.mjs';
import { writeLargeLog } from './large-log.mjs';

const FILE = join(tmpdir(), `sonarmap-large-${process.pid}.txt`);
let env;
let blocks = 0;

before(async () => {
  blocks = writeLargeLog(FILE);
  env = await start();
});
after(async () => {
  await env?.close();
  rmSync(FILE, { force: true });
});

/** Watches the page: long main-thread tasks, and animation frames drawn. */
const watch = (page) => page.evaluate(() => {
  window.__watch = { long: [], frames: 0 };
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) window.__watch.long.push(e.duration);
  }).observe({ type: 'longtask' });
  const tick = () => { window.__watch.frames += 1; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
});

test('a 100 MB log loads in a worker with progress; the page stays responsive; all of it is there', async () => {
  const { page, context, problems } = await openPage(env);
  await watch(page);
  // As a user opens it: Open a log pressed, the file picked in the chooser a second later; the
  // page starts the file's reader meanwhile (crates/web/src/loading.rs `prewarm`: the load
  // then takes the spare reader, which the Cancel test's load, chosen with no press, does not).
  const chooser = page.waitForEvent('filechooser');
  await page.click('#open-file');
  const picker = await chooser;
  await page.waitForTimeout(1000);
  const t0 = Date.now();
  await picker.setFiles(FILE);
  await page.waitForSelector('#load-panel:not([hidden])');
  // Progress advances while the page still answers and draws.
  const samples = [];
  while (!(await page.isHidden('#load-panel'))) {
    const s = await page.evaluate(() => ({
      value: Number(document.getElementById('load-progress').getAttribute('value')),
      label: document.getElementById('load-label').textContent,
      frames: window.__watch.frames,
      at: performance.now(),
    }));
    samples.push(s);
    await page.waitForTimeout(100);
  }
  const seconds = (Date.now() - t0) / 1000;
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('sonarmap-large'));
  const during = samples.filter((s) => s.value > 0 && s.value < 1);
  assert.ok(during.length >= 3, `progress seen mid-way: ${JSON.stringify(samples.slice(0, 5))}`);
  for (let k = 1; k < samples.length; k += 1) assert.ok(samples[k].value >= samples[k - 1].value, 'progress never goes back');
  assert.match(during[0].label, /Reading sonarmap-large-\d+\.txt: [\d.]+ of 9\d\.\d MB/);
  const span = samples[samples.length - 1].at - samples[0].at;
  const frames = samples[samples.length - 1].frames - samples[0].frames;
  assert.ok(frames > span / 1000 * 5, `frames kept coming while loading: ${frames} in ${Math.round(span)} ms`);
  const long = await page.evaluate(() => window.__watch.long);
  const longest = Math.max(0, ...long);
  // Not a timing target (those live in the benchmarks): the page must never freeze.
  assert.ok(longest < 1000, `no main-thread task froze the page: longest ${longest} ms`);
  console.log(`# 100 MB load: ${seconds.toFixed(1)} s; ${long.length} tasks over 50 ms, longest ${Math.round(longest)} ms; ${frames} frames in ${Math.round(span)} ms`);
  // The worker clustered the sweeps: the page appended them whole and clustered at most the
  // sweep still open at a batch (none unless it refused the worker's; the slice is 256 KiB).
  const [ahead, here, workerBytes] = await page.evaluate(() => window.sonarmap.load_report());
  const batches = Math.ceil(statSync(FILE).size / 262144) + 1;
  assert.ok(ahead >= 2 * blocks - batches && here <= batches, `${ahead} sweeps clustered in the worker, ${here} on the page, ${batches} batches`);
  assert.ok(workerBytes > 0 && workerBytes < 64e6, `the worker held a window, not the file: ${workerBytes} bytes`);
  console.log(`# clustered in the worker: ${ahead} of ${2 * blocks} sweeps; on the page: ${here}; the workers' memory ${(workerBytes / 1e6).toFixed(1)} MB`);
  // The load beside its floor: the same bytes decoded alone by the same decoder (a figure).
  const floor = (await decodeFloor(page, FILE)) / 1000;
  assert.ok(floor > 0, 'the floor was measured');
  console.log(`# load ${seconds.toFixed(1)} s against decoding the same bytes alone ${floor.toFixed(1)} s: ${(seconds / floor).toFixed(2)}x (target 1.5x)`);

  // Everything arrived: every sweep on the timeline, every bad line counted, the first listed.
  assert.equal(await page.textContent('#timeline-label'), `Sweep ${2 * blocks} of ${2 * blocks} (newest)`);
  assert.match(await page.getByRole('status').textContent(), new RegExp(`${blocks.toLocaleString('en-US').replace(/,/g, ',?')} bad lines`));
  await page.click('#bad-count');
  const listed = await page.textContent('#bad-records');
  assert.match(listed, /#363 .*: not a reading/);
  assert.match(listed, new RegExp(`and ${blocks - 100} more`));
  // The last sweep's two walls, and the first's (Home on the timeline), as for a small file.
  await page.selectOption('#persistence', 'current');
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['39', '40']);
  await page.focus('#timeline');
  await page.keyboard.press('Home');
  assert.equal(await page.textContent('#timeline-label'), `Sweep 1 of ${2 * blocks}`);
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['40', '39']);
  assert.deepEqual(problems, []);
  await context.close();
});

test('Cancel stops a large load and leaves the map as it was', async () => {
  const { page, context, problems } = await openPage(env);
  const before = await page.textContent('#source');
  const rowsBefore = await tableRows(page);
  await page.setInputFiles('#open-file', FILE);
  await page.waitForFunction(() => Number(document.getElementById('load-progress').getAttribute('value')) > 0.05);
  await page.click('#load-cancel');
  assert.ok(await page.isHidden('#load-panel'));
  assert.match(await page.textContent('#rig-message'), /Loading cancelled/);
  // The worker is gone: nothing replaces the map afterwards.
  await page.waitForTimeout(3000);
  assert.equal(await page.textContent('#source'), before);
  assert.deepEqual(await tableRows(page), rowsBefore);
  assert.deepEqual(problems, []);
  await context.close();
});
