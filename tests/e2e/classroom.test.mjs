// End-to-end tests of the teaching views: the object estimate, explain mode, the beam cone,
// projector mode and the keyboard shortcuts with their help overlay.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, tableRows, canvasSummary, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const upload = (page, name, text) => page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(text) });

// One object on a 31° arc at 100 cm, another at 50 cm.
const ARC_LOG = Array.from({ length: 181 }, (_, a) => `${a},${a >= 45 && a <= 75 ? 100 : a >= 120 && a <= 130 ? 50 : 0}\n`).join('');

test('the object estimate: the arc estimate puts objects on their echo arcs', async () => {
  const { page, context, problems } = await openPage(env);
  await upload(page, 'arc.txt', ARC_LOG);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('arc.txt'));
  const ranges = async () => (await tableRows(page)).map((r) => Number(r[4]));
  const mean = await ranges();
  assert.ok(mean[0] < 99 && mean[1] < 50, `means fall inside the arcs: ${mean}`);
  await page.selectOption('#estimate', 'arc');
  assert.deepEqual(await ranges(), [100, 50]);
  // Kept in a shared link.
  assert.match(await page.evaluate(() => window.sonarmap.share_link()), /estimate=arc/);
  assert.deepEqual(problems, []);
  await context.close();
});

/** The map once two looks a quarter of a second apart agree (at most five seconds). */
async function steady(page) {
  let last = await canvasSummary(page);
  for (let k = 0; k < 20; k += 1) {
    await page.waitForTimeout(250);
    const now = await canvasSummary(page);
    if (now.hash === last.hash) return now;
    last = now;
  }
  return last;
}

test('explain mode steps through a sweep with equation (2) filled in, from the keyboard too', async () => {
  const { page, context, problems } = await openPage(env);
  await upload(page, 'three.txt', '90,100\n91,100\n120,100\n');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('three.txt'));
  // The objects worker's answer draws its rings one draw after the map: the map once it rests.
  const before = await steady(page);
  await page.click('#explain-panel summary');
  await page.waitForFunction(() => document.getElementById('explain-count').textContent === 'Step 1 of 3');
  assert.match(await page.textContent('#explain-text'), /starts cluster 1/);
  await page.click('#explain-step');
  assert.equal(await page.textContent('#explain-count'), 'Step 2 of 3');
  assert.match(await page.textContent('#explain-text'), /d = √\(100² \+ 100² − 2·100·100·cos\(91° − 90°\)\) = 1\.75 cm ≤ 10 cm: it joins cluster 1/);
  assert.notEqual((await canvasSummary(page)).hash, before.hash, 'the map shows the step');
  await page.focus('body');
  await page.keyboard.press('.');
  assert.match(await page.textContent('#explain-text'), /> 10 cm: it starts cluster 2/);
  await page.keyboard.press(',');
  assert.equal(await page.textContent('#explain-count'), 'Step 2 of 3');
  // Play runs to the end and stops.
  await page.click('#explain-play');
  await page.waitForFunction(() => document.getElementById('explain-count').textContent === 'Step 3 of 3');
  await page.waitForFunction(() => document.getElementById('explain-play').textContent === 'Play', null, { timeout: 5000 });
  // Closing shows the finished clustering again.
  await page.keyboard.press('e');
  await page.waitForFunction(() => document.getElementById('explain-text').textContent === '');
  assert.equal((await canvasSummary(page)).hash, before.hash);
  assert.deepEqual(problems, []);
  await context.close();
});

test('the beam cone shows where a hovered particle came from', async () => {
  const { page, context } = await openPage(env);
  await upload(page, 'one.txt', '90,100\n');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('one.txt'));
  await page.check('#show-beam');
  const plain = await canvasSummary(page);
  // The particle's place on the page, from the core's own view.
  await page.locator('#map').scrollIntoViewIfNeeded();
  const [x, y] = await page.evaluate(() => window.sonarmap.css_px_of(0, 100));
  const box = await page.locator('#map').boundingBox();
  await page.mouse.move(box.x + x, box.y + y);
  const hovered = await canvasSummary(page);
  assert.ok(hovered.ink > plain.ink + 200, `a cone is drawn: ${plain.ink} → ${hovered.ink}`);
  await page.mouse.move(box.x + 5, box.y + 5);
  assert.equal((await canvasSummary(page)).ink, plain.ink);
  await context.close();
});

test('projector mode and the help overlay work from the keyboard alone', async () => {
  const { page, context, problems } = await openPage(env);
  await page.focus('body');
  await page.keyboard.press('?');
  assert.ok(await page.isVisible('#help'));
  const keys = await page.$$eval('#help-keys tr', (rows) => rows.map((r) => r.cells[0].textContent));
  for (const k of ['?', 'f', 't', 'T', 'e', '.', ',', 'p', '[', ']']) assert.ok(keys.includes(k), `help lists ${k}`);
  assert.equal(await page.evaluate(() => document.activeElement.id), 'help-close');
  await page.keyboard.press('Escape');
  assert.ok(await page.isHidden('#help'));

  const size = await page.evaluate(() => getComputedStyle(document.querySelector('h1')).fontSize);
  const before = await canvasSummary(page);
  await page.keyboard.press('f');
  assert.ok(await page.evaluate(() => document.documentElement.classList.contains('projector')));
  assert.equal(await page.getAttribute('#projector', 'aria-pressed'), 'true');
  const bigger = await page.evaluate(() => getComputedStyle(document.querySelector('h1')).fontSize);
  assert.ok(parseFloat(bigger) >= 1.4 * parseFloat(size), `${size} → ${bigger}`);
  const bg = await page.evaluate(() => getComputedStyle(document.documentElement).backgroundColor);
  assert.equal(bg, 'rgb(0, 0, 0)');
  await page.waitForTimeout(300); // the layout settles, the canvas is refitted
  const after = await canvasSummary(page);
  const density = (s) => s.ink / (s.width * s.height);
  assert.ok(density(after) > 1.2 * density(before), `larger marks on the map: ${JSON.stringify([before, after])}`);
  await page.screenshot({ path: `${ARTIFACTS}/projector.png` });

  // Threshold and minimum weight from the keyboard.
  const t0 = Number(await page.inputValue('#threshold-number'));
  await page.keyboard.press('T');
  assert.equal(Number(await page.inputValue('#threshold-number')), t0 + 1);
  await page.keyboard.press('W');
  assert.equal(await page.inputValue('#min-weight-number'), '2');
  await page.keyboard.press('f');
  assert.ok(!(await page.evaluate(() => document.documentElement.classList.contains('projector'))));
  // Typing in a field is not a shortcut.
  await page.focus('#threshold-number');
  await page.keyboard.press('f');
  assert.ok(!(await page.evaluate(() => document.documentElement.classList.contains('projector'))));
  assert.deepEqual(problems, []);
  await context.close();
});
