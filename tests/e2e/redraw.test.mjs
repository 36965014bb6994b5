// End-to-end test of coalesced redraws: on a 100,000-particle map, a dragged Threshold slider, a
// burst of input events, and a burst that moves two controls at once re-cluster and redraw at most
// once per animation frame (the page has one frame queue for every redraw), and the table and
// status line end on the last values. No rate is asserted (timings live in the benchmarks); the
// frames per second seen during the drag are printed, with Sweeps = all, last 10 and this sweep.
// The Clusters table, virtual, writes a few dozen of its thousands of rows.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openLive, tableRows, wobblyWallsLog } from './harness.mjs';

const FILE = join(tmpdir(), `sonarmap-redraw-${process.pid}.txt`);
const SWEEPS = 553; // × 181 readings, every one an echo: 100,093 particles
let env;

/**
 * Counters, before the page's own scripts: animation frames, blits onto the map, re-clusters, and
 * both per painted frame. Every animation frame callback (the page's too) is wrapped to know when
 * one runs: a re-cluster or blit made inside a frame's callbacks shows in that frame, one made by
 * an event in the next.
 */
const COUNTERS = `(() => {
  window.__counts = { frames: 0, blits: 0 };
  const perFrame = new Map();
  let frame = 0, inFrame = false, lastTs = -1;
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => raf((ts) => {
    if (ts !== lastTs) { lastTs = ts; frame += 1; }
    inFrame = true;
    try { cb(ts); } finally { inFrame = false; }
  });
  const note = (kind) => {
    const f = inFrame ? frame : frame + 1;
    const c = perFrame.get(f) ?? { reclusters: 0, blits: 0 };
    c[kind] += 1;
    perFrame.set(f, c);
  };
  window.__frame = () => frame;
  // The most re-clusters and blits any one painted frame of frames first..last carried.
  window.__mostPerFrame = (first, last) => {
    const most = { reclusters: 0, blits: 0 };
    for (const [f, c] of perFrame) {
      if (f < first || f > last) continue;
      most.reclusters = Math.max(most.reclusters, c.reclusters);
      most.blits = Math.max(most.blits, c.blits);
    }
    return most;
  };
  const tick = () => { window.__counts.frames += 1; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
  const put = CanvasRenderingContext2D.prototype.putImageData;
  CanvasRenderingContext2D.prototype.putImageData = function (...args) {
    if (this.canvas && this.canvas.id === 'map') { window.__counts.blits += 1; note('blits'); }
    return put.apply(this, args);
  };
  const mark = performance.mark.bind(performance);
  performance.mark = (name, ...rest) => {
    if (name === 'sonarmap:recluster') note('reclusters');
    return mark(name, ...rest);
  };
})();`;

before(async () => {
  writeFileSync(FILE, wobblyWallsLog(SWEEPS));
  env = await start();
});
after(async () => {
  await env?.close();
  rmSync(FILE, { force: true });
});

/** The counters now, with the page's clock and the re-clusters marked so far. */
const counts = (page) => page.evaluate(() => ({
  ...window.__counts,
  reclusters: performance.getEntriesByName('sonarmap:recluster').length,
  at: performance.now(),
  frame: window.__frame(),
}));

/** The most re-clusters and blits one painted frame carried between two readings of the counters. */
const mostPerFrame = (page, a, b) => page.evaluate(([first, last]) => window.__mostPerFrame(first, last), [a.frame, b.frame + 1]);

/** Waits for three more animation frames: anything a burst left for a frame is applied. */
const settle = (page) => page.evaluate(() => new Promise((done) => {
  let n = 0;
  const next = () => { n += 1; if (n === 3) done(); else requestAnimationFrame(next); };
  requestAnimationFrame(next);
}));

/** What happened between two readings of the counters. */
const between = (a, b) => ({
  frames: b.frames - a.frames,
  blits: b.blits - a.blits,
  reclusters: b.reclusters - a.reclusters,
  ms: b.at - a.at,
});

/** The table and status as they are, then as a fresh re-cluster at `cm` makes them. */
async function shownAndFresh(page, cm) {
  const shown = { rows: await tableRows(page), status: await page.textContent('#status') };
  await page.evaluate((t) => window.sonarmap.set_threshold(t), cm);
  const fresh = { rows: await tableRows(page), status: await page.textContent('#status') };
  return { shown, fresh };
}

/** Drags the Threshold slider across its whole range, right to left to right: many input
 * events. Resolves with the counters before, at the release, and after the page settled. */
async function drag(page) {
  const slider = page.locator('#threshold');
  await slider.scrollIntoViewIfNeeded();
  const box = await slider.boundingBox();
  const y = box.y + box.height / 2;
  await settle(page);
  const c0 = await counts(page);
  await page.mouse.move(box.x + box.width * (9 / 99), y);
  await page.mouse.down();
  await page.mouse.move(box.x - 10, y, { steps: 20 });
  await page.mouse.move(box.x + box.width + 10, y, { steps: 80 });
  await page.mouse.up();
  const c1 = await counts(page);
  await settle(page);
  return [c0, c1, await counts(page)];
}

/** Frames per second between two readings of the counters. */
const fpsOf = (a, b) => (between(a, b).frames * 1000) / between(a, b).ms;

test('a dragged slider on a 100,000-particle map re-clusters at most once per frame and ends on its last value', async () => {
  const { page, context, problems } = await openLive(env, [COUNTERS]);
  await page.setInputFiles('#open-file', FILE);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('sonarmap-redraw'));
  await page.selectOption('#persistence', 'all');
  assert.match(await page.textContent('#status'), /^100,?093 particles in 553 sweeps/);

  // The Clusters table is virtual: thousands of clusters listed, a few dozen rows written, and
  // the end of its scroll box shows the last of them.
  const total = Number((await page.textContent('#announce')).match(/^\d+/)[0]);
  const written = await page.$$eval('#clusters-body tr', (trs) => trs.length);
  assert.ok(total > 1000 && written < 80, `${written} rows written of ${total}`);
  assert.equal(await page.getAttribute('#clusters', 'aria-rowcount'), String(total + 1));
  const rowIndexIs = ([which, n]) => document.querySelector(`#clusters-body tr:${which}`)?.getAttribute('aria-rowindex') === n;
  await page.$eval('#clusters-box', (b) => { b.scrollTop = b.scrollHeight; });
  await page.waitForFunction(rowIndexIs, ['last-child', String(total + 1)]);
  await page.$eval('#clusters-box', (b) => { b.scrollTop = 0; });
  await page.waitForFunction(rowIndexIs, ['first-child', '2']);

  // A drag across the whole range, right to left to right: many input events.
  const [c0, c1, c2] = await drag(page);
  const dragged = between(c0, c2);
  console.log(`# 100k-particle drag (Sweeps: all): ${dragged.reclusters} re-clusters, ${dragged.blits} redraws in ${dragged.frames} frames; ${fpsOf(c0, c1).toFixed(1)} frames/s while dragging`);
  assert.ok(dragged.reclusters >= 2, `the drag re-clustered: ${JSON.stringify(dragged)}`);
  assert.ok(dragged.reclusters <= dragged.frames, `at most one re-cluster per frame: ${JSON.stringify(dragged)}`);
  assert.ok(dragged.blits <= dragged.frames, `at most one redraw per frame: ${JSON.stringify(dragged)}`);
  assert.deepEqual(await mostPerFrame(page, c0, c2), { reclusters: 1, blits: 1 }, 'never two in one frame');
  assert.equal(await page.inputValue('#threshold'), '100');
  assert.equal(await page.inputValue('#threshold-number'), '100', 'the number box follows the slider');
  assert.equal((await page.evaluate(() => window.sonarmap.params())).threshold_cm, 100);
  const afterDrag = await shownAndFresh(page, 100);
  assert.deepEqual(afterDrag.shown, afterDrag.fresh, 'the table and status show the last value');

  // A burst in one task (199 values, 1 → 100 cm and back to 7): the first applies at once, the
  // rest wait for a frame and only the last is applied. A refusal in the middle is said at once.
  await settle(page);
  const b0 = await counts(page);
  const refused = await page.evaluate(() => {
    const s = document.getElementById('threshold');
    const n = document.getElementById('threshold-number');
    const fire = (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input', { bubbles: true })); };
    for (let v = 1; v <= 100; v += 1) fire(s, v);
    fire(n, 0);
    const said = { text: document.getElementById('error').textContent, hidden: document.getElementById('error').hidden };
    for (let v = 99; v >= 7; v -= 1) fire(n, v);
    return said;
  });
  assert.match(refused.text, /Threshold: enter a distance from 1 to 100 cm/);
  assert.equal(refused.hidden, false, 'the refusal is shown at once');
  await settle(page);
  const b1 = await counts(page);
  const burst = between(b0, b1);
  console.log(`# 100k-particle burst of 193 values: ${burst.reclusters} re-clusters, ${burst.blits} redraws in ${burst.frames} frames`);
  assert.ok(burst.reclusters >= 1 && burst.reclusters <= 3, `a burst re-clusters once or twice: ${JSON.stringify(burst)}`);
  assert.ok(burst.reclusters <= burst.frames && burst.blits <= burst.frames, JSON.stringify(burst));
  assert.deepEqual(await mostPerFrame(page, b0, b1), { reclusters: 1, blits: 1 }, 'never two in one frame');
  assert.equal(await page.inputValue('#threshold'), '7');
  assert.equal(await page.isHidden('#error'), true, 'a good value after the refusal clears it');
  assert.equal((await page.evaluate(() => window.sonarmap.params())).threshold_cm, 7);
  const afterBurst = await shownAndFresh(page, 7);
  assert.deepEqual(afterBurst.shown, afterBurst.fresh, 'the table and status show the last value');
  assert.notDeepEqual(afterBurst.shown.rows, afterDrag.shown.rows, 'the map changed with the threshold');

  // Two controls in one burst (one task): the threshold and the minimum weight, many values
  // each. The first change applies at once; the rest wait, and one re-cluster in a later frame
  // applies both controls' last values.
  await settle(page);
  const t0 = await counts(page);
  const atOnce = await page.evaluate(() => {
    const fire = (id, v) => {
      const el = document.getElementById(id);
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
    };
    fire('threshold', 30);
    const first = performance.getEntriesByName('sonarmap:recluster').length;
    for (let k = 1; k <= 40; k += 1) {
      fire(k % 2 ? 'threshold-number' : 'threshold', 30 + k);
      fire(k % 2 ? 'min-weight' : 'min-weight-number', 1 + (k % 9));
    }
    fire('min-weight', 5);
    return { first, last: performance.getEntriesByName('sonarmap:recluster').length };
  });
  await settle(page);
  const t1 = await counts(page);
  const both = between(t0, t1);
  console.log(`# 100k-particle burst on two controls: ${both.reclusters} re-clusters, ${both.blits} redraws in ${both.frames} frames`);
  assert.equal(atOnce.first - t0.reclusters, 1, 'the first change re-clusters at once');
  assert.equal(atOnce.last, atOnce.first, 'the rest of the burst waits for a frame');
  assert.equal(both.reclusters, 2, `one more re-cluster for both controls: ${JSON.stringify(both)}`);
  assert.deepEqual(await mostPerFrame(page, t0, t1), { reclusters: 1, blits: 1 }, 'never two in one frame');
  assert.equal(await page.inputValue('#threshold-number'), '70');
  assert.equal(await page.inputValue('#min-weight-number'), '5');
  const p = await page.evaluate(() => window.sonarmap.params());
  assert.deepEqual([p.threshold_cm, p.min_weight], [70, 5]);
  const afterBoth = await shownAndFresh(page, 70);
  assert.deepEqual(afterBoth.shown, afterBoth.fresh, 'the table and status show both last values');

  // The same drag with fewer sweeps on show: printed, and the table ends on the last value.
  for (const [choice, name] of [['last10', 'last 10'], ['current', 'this sweep']]) {
    await page.selectOption('#persistence', choice);
    const [d0, d1, d2] = await drag(page);
    const d = between(d0, d2);
    console.log(`# 100k-particle drag (Sweeps: ${name}): ${d.reclusters} re-clusters, ${d.blits} redraws in ${d.frames} frames; ${fpsOf(d0, d1).toFixed(1)} frames/s while dragging`);
    assert.deepEqual(await mostPerFrame(page, d0, d2), { reclusters: 1, blits: 1 }, `never two in one frame (${name})`);
    const ended = await shownAndFresh(page, 100);
    assert.deepEqual(ended.shown, ended.fresh, `the table and status show the last value (${name})`);
  }
  assert.deepEqual(problems, []);
  await context.close();
});
