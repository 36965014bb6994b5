// The page connected to the emulated rig: the real firmware's bytes, captured from simavr by
// scripts/firmware-test, replayed through the fake Web Serial port at their recorded timing.
//
// The capture is target/firmware/three-cans.capture (a sonarmap recording: each line the rig
// sent, with its simulated time). It is replayed ten times faster than recorded (35 s of rig time
// in 3.5 s), with the gaps between lines kept in proportion; if it is missing, this test makes it
// by running scripts/firmware-test (never a skip). Then the live map must show the scene's
// objects: every can of the three-cans preset in every sweep, nothing else, with the clusters
// `sonarmap analyze` finds in the same capture.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, tableRows, canvasSummary, openLive, ARTIFACTS } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ROOT = join(here, '..', '..');
const CLI = join(ROOT, 'target', 'debug', 'sonarmap');
const SCENE = 'three-cans';
const CAPTURE = join(ROOT, 'target', 'firmware', `${SCENE}.capture`);
/** Replay speed: recorded milliseconds per replayed millisecond. */
const SPEED = 10;
/** A cluster is a can's when its centroid is this close to the can's outline (cm): the test of tests/firmware.rs. */
const FOUND_WITHIN_CM = 5;

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** The capture, made first if it is missing. */
function capture() {
  if (!existsSync(CAPTURE) || !existsSync(CLI)) {
    const run = spawnSync(join(ROOT, 'scripts', 'firmware-test'), [], { stdio: 'inherit' });
    assert.equal(run.status, 0, 'scripts/firmware-test failed: it makes the capture this test replays');
  }
  assert.ok(existsSync(CAPTURE), `scripts/firmware-test did not write ${CAPTURE}`);
  return readFileSync(CAPTURE, 'utf8');
}

/** The recording's chunks as [ms, bytes]: `@TIME ESCAPED` lines (see crates/core/src/recording.rs). */
function chunks(text) {
  const out = [];
  for (const line of text.split('\n')) {
    if (!line.startsWith('@')) continue;
    const space = line.indexOf(' ');
    const bytes = [];
    const s = line.slice(space + 1);
    for (let i = 0; i < s.length; i += 1) {
      if (s[i] !== '\\') { bytes.push(s.charCodeAt(i)); continue; }
      const e = s[i + 1];
      if (e === 'x') { bytes.push(parseInt(s.slice(i + 2, i + 4), 16)); i += 3; } else {
        bytes.push({ n: 10, r: 13, t: 9, '\\': 92 }[e]);
        i += 1;
      }
    }
    out.push([Number(line.slice(1, space)), bytes]);
  }
  return out;
}

/** The scene's round objects, from the same preset the page's simulator offers. */
function cans() {
  const out = spawnSync(CLI, ['simulate', '--scene', SCENE, '--print-scene'], { encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  return JSON.parse(out.stdout).objects.filter((o) => o.kind === 'round');
}

test('the page connects to the emulated rig and its live map shows the scene\'s objects', async () => {
  const text = capture();
  const recorded = chunks(text);
  const lines = recorded.map(([, b]) => String.fromCharCode(...b).trimEnd());
  const readings = lines.filter((l) => /^\d+,/.test(l)).length;
  const noEcho = lines.filter((l) => /^\d+,-$/.test(l)).length;
  const sweeps = lines.filter((l) => l.startsWith('#sweep,')).length;
  assert.ok(readings > 500 && sweeps === 4, `the capture: ${readings} readings, ${sweeps} sweeps`);

  const { page, context, problems } = await openLive(env);
  // Every sweep on the map and in the table (the default is the last 3).
  await page.selectOption('#persistence', 'all');
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));

  // The page's own timers feed the port, so the gaps are the recording's (divided by SPEED)
  // whatever the test process is doing.
  const began = Date.now();
  await page.evaluate(({ recorded, speed }) => {
    window.__fed = 0;
    window.__fedWhenShown = null;
    // How far the replay had got when the table first held three clusters (noted in the page,
    // so a slow test process cannot make the map look later than it was).
    const body = document.getElementById('clusters-body');
    new MutationObserver((_, observer) => {
      if (body.rows.length >= 3) { window.__fedWhenShown = window.__fed; observer.disconnect(); }
    }).observe(body, { childList: true, subtree: true });
    const port = window.__fakeSerial.port;
    for (const [t, bytes] of recorded) {
      setTimeout(() => { port.feed(bytes); window.__fed += 1; }, t / speed);
    }
  }, { recorded, speed: SPEED });

  // Live: the three cans are on the map while the rig is still in its first sweep.
  await page.waitForFunction(() => window.__fedWhenShown !== null, null, { timeout: 20000 });
  const fedAtSweep1 = await page.evaluate(() => window.__fedWhenShown);
  assert.ok(fedAtSweep1 < recorded.length / 2, `the map filled live (${fedAtSweep1} of ${recorded.length} lines fed)`);

  const total = recorded[recorded.length - 1][0] / SPEED;
  await page.waitForFunction((n) => window.__fed === n, recorded.length, { timeout: total + 20000 });
  await page.waitForFunction((n) => window.sonarmap.rig_status().readings === n, readings, { timeout: 5000 });
  const elapsed = Date.now() - began;
  assert.ok(elapsed >= total * 0.9, `replayed in ${elapsed} ms, the recording's timing is ${total} ms`);

  const rig = await page.evaluate(() => window.sonarmap.rig_status());
  assert.equal(rig.dialect, 'sonarmap');
  assert.equal(rig.bad, 0, JSON.stringify(rig));
  assert.equal(rig.no_echo, noEcho, 'every no-echo reading counted');
  assert.match(rig.hello, /^#sonarmap-rig,1\.0,/);
  assert.ok(rig.sweeps >= 4, JSON.stringify(rig));

  // Every can in every sweep, and every cluster is a can (no-echo readings made no particles).
  const rows = await tableRows(page);
  const objects = cans();
  const near = (r, o) => Math.hypot(Number(r[2]) - o.centre[0], Number(r[3]) - o.centre[1]) - o.radius;
  for (const r of rows) {
    assert.ok(objects.some((o) => near(r, o) <= FOUND_WITHIN_CM), `a cluster at no can: ${r.join(' ')}`);
  }
  for (let sweep = 1; sweep <= 4; sweep += 1) {
    const mine = rows.filter((r) => Number(r[0]) === sweep);
    for (const o of objects) {
      assert.equal(mine.filter((r) => near(r, o) <= FOUND_WITHIN_CM).length, 1, `${o.label} in sweep ${sweep}: ${JSON.stringify(mine)}`);
    }
  }
  // The page and the CLI find the same clusters in the emulated rig's stream.
  const out = spawnSync(CLI, ['analyze', CAPTURE], { encoding: 'utf8' });
  assert.equal(out.status, 0, out.stderr);
  const cli = out.stdout.trim().split('\n').slice(1).map((l) => l.split(','));
  assert.deepEqual(rows.map((r) => r[6]), cli.map((r) => r[6]), 'same weights');
  assert.deepEqual(rows.map((r) => r[4]), cli.map((r) => Number(r[4]).toFixed(1)), 'same ranges');

  const map = await canvasSummary(page);
  assert.ok(map.ink > 1000, 'the map is drawn');
  await page.screenshot({ path: join(ARTIFACTS, 'firmware-live.png') });
  assert.deepEqual(problems, []);
  console.log(`replayed ${recorded.length} lines (${readings} readings, ${noEcho} no echo, ${sweeps} sweeps) in ${elapsed} ms; `
    + `${rows.length} clusters; three on the map after ${fedAtSweep1} lines`);
  await context.close();
});
