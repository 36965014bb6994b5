// End-to-end figure of zooming and panning a 100,000-particle map (issue 16's "50 frames/s"): the
// real page opens a log of 553 sweeps × 181 readings (every one an echo, all sweeps shown, their
// detection lines on), then the wheel zooms the map in and out over it for about two seconds and a
// drag pans it round a circle for about two seconds, while counters count the painted frames
// (animation frames) and the blits onto the map (putImageData); the events come faster than
// frames (from a timer in the page), so the blits per second are the map's frame rate. While a
// gesture runs, a map this large is mostly previewed (its last whole frame moved and scaled, a
// whole frame every half second; see crates/web/src/frames.rs): the figures say how many blits
// were previews and how many whole frames, and once the gesture rests the map must be the whole
// frame. It PRINTS the frames and blits per second of each; it asserts only that frames came, the
// map was redrawn, the view changed and the rested map is whole, never a rate (the machine is
// shared: rates are figures to read, see the README's benchmarks).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { start, openLive, canvasSummary, wobblyWallsLog } from './harness.mjs';

const FILE = join(tmpdir(), `sonarmap-zoom-${process.pid}.txt`);
const SWEEPS = 553; // × 181 readings: 100,093 particles
/** How long each gesture lasts, ms. */
const GESTURE_MS = 2000;
let env;

/**
 * Counters, before the page's own scripts: animation frames (a callback of ours every frame)
 * and blits onto the map.
 */
const COUNTERS = `(() => {
  window.__counts = { frames: 0, blits: 0 };
  const tick = () => { window.__counts.frames += 1; requestAnimationFrame(tick); };
  requestAnimationFrame(tick);
  const put = CanvasRenderingContext2D.prototype.putImageData;
  CanvasRenderingContext2D.prototype.putImageData = function (...args) {
    if (this.canvas && this.canvas.id === 'map') window.__counts.blits += 1;
    return put.apply(this, args);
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

/** The counters now, with the page's clock and the previews marked so far. */
const counts = (page) => page.evaluate(() => ({
  ...window.__counts,
  previews: performance.getEntriesByName('sonarmap:preview').length,
  at: performance.now(),
}));

/** Waits for three more animation frames: anything a gesture left for a frame is drawn. */
const settle = (page) => page.evaluate(() => new Promise((done) => {
  let n = 0;
  const next = () => { n += 1; if (n === 3) done(); else requestAnimationFrame(next); };
  requestAnimationFrame(next);
}));

/**
 * Runs a gesture on the map for GESTURE_MS, an event every 4 ms from a timer in the page: the
 * wheel (in and out by turns every half second) or a drag round a circle of 120 px (pointer
 * down, moves, up). Resolves to the number of events sent.
 */
const gesture = (page, kind, centre) => page.evaluate(({ kind, ms, x, y }) => new Promise((done) => {
  const map = document.getElementById('map');
  const began = performance.now();
  const pointer = (type, px, py) => map.dispatchEvent(new PointerEvent(type, {
    pointerId: 1, isPrimary: true, pointerType: 'mouse', button: 0, buttons: type === 'pointerup' ? 0 : 1,
    clientX: px, clientY: py, bubbles: true, cancelable: true,
  }));
  let sent = 0;
  if (kind === 'drag') pointer('pointerdown', x, y - 120 + 120);
  const timer = setInterval(() => {
    const t = performance.now() - began;
    if (t >= ms) {
      clearInterval(timer);
      if (kind === 'drag') pointer('pointerup', x, y);
      done(sent);
      return;
    }
    sent += 1;
    if (kind === 'wheel') {
      const deltaY = Math.floor(t / 500) % 2 === 0 ? -12 : 10;
      map.dispatchEvent(new WheelEvent('wheel', { deltaY, clientX: x, clientY: y, bubbles: true, cancelable: true }));
    } else {
      const s = t / 1000;
      pointer('pointermove', x + 120 * Math.sin(s * 3), y - 120 + 120 * Math.cos(s * 3));
    }
  }, 4);
}), { kind, ms: GESTURE_MS, x: centre.x, y: centre.y });

/** Frames and blits per second between two readings of the counters, as a printable line. */
function rates(what, a, b) {
  const s = (b.at - a.at) / 1000;
  const frames = b.frames - a.frames;
  const blits = b.blits - a.blits;
  const previews = b.previews - a.previews;
  const whole = blits - previews;
  const line = `# 100k-particle ${what}: ${frames} frames, ${blits} blits (${previews} previews, ${whole} whole) ` +
    `in ${s.toFixed(2)} s: ${(frames / s).toFixed(1)} frames/s, ${(blits / s).toFixed(1)} blits/s ` +
    `(${(whole / s).toFixed(1)} whole frames/s)`;
  return { frames, blits, line };
}

test('zooming and panning a 100,000-particle map redraws it (frames/s printed)', async () => {
  const { page, context, problems } = await openLive(env, [COUNTERS]);
  await page.setInputFiles('#open-file', FILE);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('sonarmap-zoom'));
  await page.selectOption('#persistence', 'all');
  assert.match(await page.textContent('#status'), /^100,?093 particles in 553 sweeps/);
  // The objects worker catches up with the file in idle frames and its rings land one draw
  // after its answer: the map is compared with itself below, so first the memory has every sweep.
  await page.waitForFunction(() => document.getElementById('objects').dataset.sweep === '553', null, { timeout: 60000 });
  assert.ok(await page.isChecked('#show-lines'), 'the detection lines are drawn');
  const map = page.locator('#map');
  await map.scrollIntoViewIfNeeded();
  const box = await map.boundingBox();
  const centre = { x: box.x + box.width / 2, y: box.y + box.height * 0.6 };

  // Input faster than frames: events are dispatched in the page every 4 ms (driven from here,
  // each would wait for a round trip through the browser, a few per frame at most). One real
  // wheel notch and one real drag first, so that the browser's own input reaches the map too.
  await page.mouse.move(centre.x, centre.y);
  await page.mouse.wheel(0, -40);
  await page.mouse.down();
  await page.mouse.move(centre.x + 5, centre.y + 5, { steps: 3 });
  await page.mouse.up();
  await settle(page);

  // The wheel: in, then out, by turns every half second, for about two seconds.
  const zoomBefore = await page.evaluate(() => window.sonarmap.zoom());
  const z0 = await counts(page);
  const notches = await gesture(page, 'wheel', centre);
  const z1 = await counts(page);
  await settle(page);
  const zoomAfter = await page.evaluate(() => window.sonarmap.zoom());
  await settle(page); // the burst's end, a frame or two after its last draw, draws the whole frame
  const zoomed = await canvasSummary(page);
  await page.evaluate(() => window.sonarmap.render());
  assert.equal((await canvasSummary(page)).hash, zoomed.hash, 'the map at rest after the wheel is the whole frame');
  const wheel = rates(`zoom (${notches} wheel events)`, z0, z1);
  console.log(wheel.line);
  assert.ok(wheel.frames > 0, 'frames came while zooming');
  assert.ok(wheel.blits > 0, 'the map was redrawn while zooming');
  assert.notEqual(zoomAfter, zoomBefore, 'the wheel zoomed the map');

  // The drag: round a circle of 120 px, for about two seconds.
  const before = await canvasSummary(page);
  const p0 = await counts(page);
  const moves = await gesture(page, 'drag', centre);
  const p1 = await counts(page);
  await settle(page);
  const pan = rates(`pan (${moves} pointer moves)`, p0, p1);
  console.log(pan.line);
  assert.ok(pan.frames > 0, 'frames came while panning');
  assert.ok(pan.blits > 0, 'the map was redrawn while panning');
  const afterPan = await canvasSummary(page);
  assert.notEqual(afterPan.hash, before.hash, 'the drag moved the map');
  // At rest the map is the whole frame, not a preview.
  await settle(page);
  const rested = await canvasSummary(page);
  await page.evaluate(() => window.sonarmap.render());
  assert.equal((await canvasSummary(page)).hash, rested.hash, 'the rested map is the whole frame');
  assert.deepEqual(problems, []);
  await context.close();
});
