// End-to-end tests of what a new user tripped over (issue 17): projector mode's map, the map
// fitted to the data, the clustering controls on a phone, short messages for wrong input, the
// simulated rig's classroom start, and CSV exports that any CSV reader opens.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { spawnSync } from 'node:child_process';
import { start, openPage, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const upload = (page, name, text) => page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(text) });
const box = (page, selector) => page.$eval(selector, (e) => { const r = e.getBoundingClientRect(); return { x: r.x, y: r.y, w: r.width, h: r.height }; });

/** Whether the element is wholly inside the viewport as the page first shows (no scrolling). */
async function inView(page, selector, { width, height }) {
  const b = await box(page, selector);
  const scrolled = await page.evaluate(() => window.scrollY);
  return scrolled === 0 && b.w > 0 && b.x >= 0 && b.y >= 0 && b.x + b.w <= width && b.y + b.h <= height;
}

test('projector mode: the map fills most of a 1440 × 900 screen, Threshold and Minimum weight in view', async () => {
  const viewport = { width: 1440, height: 900 };
  const { page, context, problems } = await openPage(env, { viewport });
  await page.click('#projector');
  await page.waitForFunction(() => document.documentElement.classList.contains('projector'));
  await page.waitForTimeout(300); // the layout settles, the canvas is refitted
  await page.evaluate(() => window.scrollTo(0, 0));
  const map = await box(page, '#map');
  assert.ok(map.w >= 0.65 * viewport.width, `map ${map.w} px wide of ${viewport.width}`);
  assert.ok(map.w * map.h >= 0.45 * viewport.width * viewport.height, `map ${map.w} × ${map.h}`);
  for (const s of ['#threshold', '#threshold-number', '#min-weight', '#min-weight-number']) {
    assert.ok(await inView(page, s, viewport), `${s} in view: ${JSON.stringify(await box(page, s))}`);
  }
  await page.screenshot({ path: `${ARTIFACTS}/projector-1440.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

test('on a phone (390 × 844) the clustering controls sit right under the map', async () => {
  const viewport = { width: 390, height: 844 };
  const { page, context, problems } = await openPage(env, { viewport, isMobile: true, hasTouch: true, deviceScaleFactor: 2 });
  const map = await box(page, '#map');
  assert.ok(map.x >= 0 && map.x + map.w <= viewport.width && map.w >= 0.85 * viewport.width, JSON.stringify(map));
  for (const s of ['#threshold', '#min-weight']) {
    const b = await box(page, s);
    assert.ok(b.y > map.y + map.h, `${s} below the map`);
    assert.ok(await inView(page, s, viewport), `${s} in view without scrolling: ${JSON.stringify(b)}`);
  }
  // Before the rig panels.
  const rig = await box(page, '#scene');
  assert.ok((await box(page, '#controls')).y < rig.y);
  await page.screenshot({ path: `${ARTIFACTS}/phone-390.png` });
  assert.deepEqual(problems, []);
  await context.close();
});

test('the first view and Reset view fit a desk-sized log', async () => {
  const { page, context, problems } = await openPage(env);
  // Objects between 30 and 90 cm, ahead and to the right of the rig: a desk.
  const readings = [];
  for (let a = 20; a <= 110; a += 1) readings.push([a, 30 + 60 * Math.abs(Math.sin(a / 9))]);
  await upload(page, 'desk.txt', readings.map(([a, r]) => `${a},${r.toFixed(1)}\n`).join(''));
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('desk.txt'));
  // Where the particles are drawn, from their bearings and ranges (equation 2).
  const spread = () => page.evaluate((points) => {
    const canvas = document.getElementById('map').getBoundingClientRect();
    let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
    for (const [a, r] of points) {
      const [x, y] = window.sonarmap.css_px_of(r * Math.cos(a * Math.PI / 180), r * Math.sin(a * Math.PI / 180));
      x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
    }
    return { w: (x1 - x0) / canvas.width, h: (y1 - y0) / canvas.height, x0, x1, y0, y1, cw: canvas.width, ch: canvas.height };
  }, readings);
  const first = await spread();
  // The particles span most of the map, and a metre is a good part of its width (the half-disc
  // of the rig's range about a sensor at the bottom centre gave a fraction).
  assert.ok(first.w > 0.4 && first.h > 0.4, JSON.stringify(first));
  const metre = await page.evaluate(() => window.sonarmap.css_px_of(100, 0)[0] - window.sonarmap.css_px_of(0, 0)[0]);
  assert.ok(metre > 0.4 * first.cw, `1 m is ${metre} px of ${first.cw}`);
  assert.ok(first.x0 >= 0 && first.x1 <= first.cw && first.y0 >= 0 && first.y1 <= first.ch, JSON.stringify(first));
  await page.mouse.move(640, 300);
  await page.mouse.wheel(0, -600);
  await page.waitForFunction(() => window.sonarmap.zoom() > 1.5);
  await page.click('#reset-view');
  await page.waitForFunction(() => window.sonarmap.zoom() === 1);
  assert.deepEqual(await spread(), first, 'Reset view is the fitted view again');
  assert.deepEqual(problems, []);
  await context.close();
});

test('a wrong file in Load scene, and a long value in a link, are quoted as short excerpts', async () => {
  const { page, context, problems } = await openPage(env);
  // The real rig's CSV a user picked by mistake: 70 KB.
  const row = Array.from({ length: 90 }, (_, k) => `${60 + (k % 30)}`).join(',');
  const csv = `Type,${Array.from({ length: 90 }, (_, k) => `Distance${k}`).join(',')}\n${`0,${row}\n`.repeat(300)}`;
  assert.ok(csv.length > 60000);
  await page.setInputFiles('#scene-file', { name: 'final_dataset.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await page.waitForSelector('#scene-message:not([hidden])');
  const message = await page.textContent('#scene-message');
  assert.match(message, /^final_dataset\.csv is not a scene file .* it begins `Type,Distance0,Distance1,/);
  assert.ok(message.length < 300, `${message.length} characters: ${message}`);
  await context.close();

  const long = `${'9'.repeat(3000)}x\n`;
  const { page: p2, context: c2 } = await openPage(env, { query: `?scene=off&threshold=${encodeURIComponent(long)}&method=${'z'.repeat(5000)}` });
  await p2.waitForSelector('#error:not([hidden])');
  const error = await p2.textContent('#error');
  assert.match(error, /Link setting skipped: threshold `9+…` is not a number/);
  assert.ok(error.length < 600 && !error.includes('\n'), `${error.length} characters: ${error}`);
  assert.deepEqual(problems, []);
  await c2.close();
});

test('the simulated rig starts from the classroom settings; the recorded demo keeps the paper’s', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('simulated'));
  assert.equal(await page.inputValue('#min-weight-number'), '3');
  assert.equal(await page.inputValue('#threshold-number'), '10');
  await page.waitForTimeout(1500); // a few hundred readings
  const summary = await page.textContent('#truth-summary');
  const falses = Number(summary.match(/(\d+) false cluster/)[1]);
  assert.ok(falses <= 3, summary);
  await page.screenshot({ path: `${ARTIFACTS}/first-view.png` });
  assert.deepEqual(problems, []);
  await context.close();

  const { page: p2, context: c2 } = await openPage(env);
  assert.equal(await p2.inputValue('#min-weight-number'), '1');
  await c2.close();
});

test('every CSV export opens in Python’s csv module with no options', async (t) => {
  if (spawnSync('python3', ['--version']).error) { t.skip('no python3 here'); return; }
  const { page, context, problems } = await openPage(env, { acceptDownloads: true });
  for (const [button, header] of [
    ['#export-csv', 'sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm'],
    ['#export-particles', 'sweep,particle,x_cm,y_cm,range_cm,bearing_deg,line,vantage,cluster,shown'],
  ]) {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
    const path = join(ARTIFACTS, download.suggestedFilename());
    await download.saveAs(path);
    const script = 'import csv,json,sys\nrows=list(csv.DictReader(open(sys.argv[1],newline="")))\nprint(json.dumps({"fields":list(rows[0].keys()) if rows else [],"rows":len(rows),"x":[r["x_cm"] for r in rows]}))';
    const run = spawnSync('python3', ['-c', script, path], { encoding: 'utf8' });
    assert.equal(run.status, 0, run.stderr);
    const read = JSON.parse(run.stdout);
    assert.deepEqual(read.fields, header.split(','), button);
    const lines = readFileSync(path, 'utf8').trim().split('\n');
    assert.equal(read.rows, lines.length - 1, button);
    assert.ok(read.rows > 0 && read.x.every((x) => Number.isFinite(Number(x))), button);
  }
  assert.deepEqual(problems, []);
  await context.close();
});
