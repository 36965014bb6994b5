// End-to-end tests of the timeline (scrubber, keyboard, playback) and of fusing vantage points.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, tableRows } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const upload = (page, name, text) => page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(text) });

/** Four sweeps; sweep k sees one object at bearing 20k..20k+10, 50 cm away. */
function fourSweeps() {
  let text = '';
  for (let k = 1; k <= 4; k += 1) {
    const angles = Array.from({ length: 91 }, (_, i) => (k % 2 ? i : 90 - i));
    for (const a of angles) text += `${a},${a >= 20 * k - 10 && a <= 20 * k ? 50 : 0}\n`;
  }
  return text;
}

/** Two vantage points of the same two objects at world (0,100) and (60,100). */
function twoPoses() {
  const objects = [[0, 100], [60, 100]];
  const poses = [[0, 0, 0], [100, 0, 90]];
  let text = '';
  poses.forEach(([px, py, h], k) => {
    text += `#pose,${px},${py},${h}\n`;
    const angles = Array.from({ length: 181 }, (_, i) => (k % 2 ? 180 - i : i));
    for (const a of angles) {
      let d = 0;
      for (const [ox, oy] of objects) {
        const dx = ox - px; const dy = oy - py;
        const r = (-h * Math.PI) / 180;
        const lx = Math.cos(r) * dx - Math.sin(r) * dy; const ly = Math.sin(r) * dx + Math.cos(r) * dy;
        let b = (Math.atan2(ly, lx) * 180) / Math.PI; if (b < 0) b += 360;
        if (Math.abs(b - a) < 1) d = Math.round(Math.hypot(lx, ly) * 10) / 10;
      }
      text += `${a},${d}\n`;
    }
  });
  return text;
}

test('the timeline scrubs with the mouse and the keyboard, and plays', async () => {
  const { page, context, problems } = await openPage(env);
  await upload(page, 'four.txt', fourSweeps());
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('four.txt'));
  await page.selectOption('#persistence', 'current');
  assert.equal(await page.textContent('#timeline-label'), 'Sweep 4 of 4 (newest)');
  const bearing = async () => (await tableRows(page)).map((r) => Math.round(Number(r[5])));
  assert.deepEqual(await bearing(), [75]);
  await page.focus('#timeline');
  await page.keyboard.press('Home');
  assert.equal(await page.textContent('#timeline-label'), 'Sweep 1 of 4');
  assert.deepEqual(await bearing(), [15]);
  await page.keyboard.press('ArrowRight');
  assert.deepEqual(await bearing(), [35]);
  assert.match(await page.getByRole('status').textContent(), /in 1 of 4 sweeps/);
  await page.keyboard.press('End');
  assert.equal(await page.textContent('#timeline-label'), 'Sweep 4 of 4 (newest)');
  // Play at full speed from the start to the end.
  await page.keyboard.press('Home');
  await page.selectOption('#speed', 'max');
  await page.click('#play');
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play' && document.getElementById('timeline-label').textContent.startsWith('Sweep 4'));
  assert.deepEqual(await bearing(), [75]);
  assert.deepEqual(problems, []);
  await context.close();
});

test('two vantage points of the same objects fuse into clusters seen from both', async () => {
  const { page, context, problems } = await openPage(env);
  await upload(page, 'two-poses.txt', twoPoses());
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('two-poses.txt'));
  await page.click('.fusion summary');
  await page.fill('#threshold-number', '5');
  await page.selectOption('#view-mode', 'accumulate');
  assert.equal(await page.inputValue('#method'), 'linkage', 'accumulating switches to linkage');
  let rows = await tableRows(page);
  assert.equal(rows.length, 2, JSON.stringify(rows));
  for (const r of rows) {
    assert.equal(r[0], '1-2');
    assert.deepEqual([r[7], r[8]], ['2', '2'], 'seen in 2 sweeps from 2 vantage points');
    const [x, y] = [Number(r[2]), Number(r[3])];
    assert.ok([[0, 100], [60, 100]].some(([ox, oy]) => Math.hypot(x - ox, y - oy) < 2), `${x},${y}`);
  }
  // Put sweep 2 at the origin by hand: the views no longer agree, each object splits in two.
  await page.fill('#pose-first', '2');
  await page.fill('#pose-last', '2');
  await page.click('#pose-add');
  assert.match(await page.textContent('#pose-list'), /Sweeps 2–2: x 0 cm, y 0 cm, heading 0°/);
  rows = await tableRows(page);
  assert.ok(rows.every((r) => r[8] === '1'), JSON.stringify(rows));
  await page.click('#pose-clear');
  assert.equal((await tableRows(page)).length, 2);
  // The density rule keeps a sparse chain from joining clusters; 1 is plain linkage.
  await page.fill('#min-neighbours', '3');
  await page.dispatchEvent('#min-neighbours', 'change');
  assert.match(await page.getByRole('status').textContent(), /together/);
  await page.selectOption('#view-mode', 'sweep');
  assert.equal((await tableRows(page)).every((r) => r[0] === '1' || r[0] === '2'), true);
  assert.deepEqual(problems, []);
  await context.close();
});
