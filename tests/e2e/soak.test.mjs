// A rig streaming for a long time, replayed fast through the fake serial port: memory stays flat
// after the warm-up (the wasm module's memory plus the JS heap, sampled through the run), frames
// keep coming, and the stored recording and the download are byte-exact against what was sent.
//
// The suite runs a short soak (20 minutes of rig time, ~15 s of wall time); scripts/soak runs the
// same test for hours of rig time (SOAK_HOURS). Figures are printed, not asserted, except the
// bounds that flat means (see FLAT_BYTES_PER_READING).
//
// Environment: SOAK_HOURS (rig time, default 1/3), SOAK_SPEED (times real time, default 120),
// SOAK_WARMUP_MIN (rig minutes left out of the slope, default 5, 15 for runs of 2 h or more),
// SOAK_SAMPLE_S (wall seconds between samples, default 1, 5 for runs of 2 h or more).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { start, openLive, FAKE_SERIAL, PAGE_PROBE, ARTIFACTS } from './harness.mjs';

const HOURS = Number(process.env.SOAK_HOURS || 1 / 3);
const SPEED = Number(process.env.SOAK_SPEED || 120);
const LONG = HOURS >= 2;
const WARMUP_MIN = Number(process.env.SOAK_WARMUP_MIN || (LONG ? 15 : 5));
const SAMPLE_S = Number(process.env.SOAK_SAMPLE_S || (LONG ? 5 : 1));
/** The rig's pace: one reading every ~28 ms (a settle time of 28 ms a step). */
const READINGS_PER_S = 35;
const READINGS_PER_HOUR = READINGS_PER_S * 3600;
const SEED = 16;

/**
 * Flat, in bytes a reading: the bound on the slope of the wasm module's memory (least squares)
 * after the warm-up. A live source keeps its last 50 sweeps in memory (the state crate's
 * LIVE_SWEEPS: about 9,000 readings here, full after 4.3 minutes of rig time) and its
 * recording's unstored tail; older sweeps and the stored recording live in IndexedDB. What
 * still grows for good is a vantage index of 4 bytes a sweep (0.02 bytes a reading). The wasm
 * memory grows in 64 KB pages and never shrinks: one page more late in the short soak's 31,500
 * readings after its warm-up is a slope of about 2 bytes a reading. 8 is a sixth of the 49 bytes
 * a reading that keeping everything cost (the log, every sweep's particles and clusters, the
 * recording in memory). The JS heap is not in this bound: it moves by a few hundred KB from
 * sample to sample even after a collection (±6 bytes a reading over the short soak); it is
 * held to JS_HEAP_GROWTH instead.
 */
const FLAT_BYTES_PER_READING = 8;
/** The JS heap after the warm-up ends within this of where it began, bytes (it holds no stream). */
const JS_HEAP_GROWTH = 2 * 1024 * 1024;

/**
 * The stream of a sonarmap rig (the firmware's dialect): its hello, then readings `angle,cm` (one
 * decimal) or `angle,-` (no echo), sweeping 0..180 and back with a `#sweep,N` marker at each end.
 * The room: four still objects and a person walking to and fro at 100–107°; ±3 cm of noise, a
 * missed echo now and then on an object, a stray echo now and then elsewhere. Deterministic from
 * `seed`, and self-contained: the page runs it from its source text.
 */
function soakStream(seed) {
  let s = seed >>> 0;
  const rnd = () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const objects = [[20, 50, 150], [75, 95, 60], [120, 126, 95], [150, 170, 250]];
  let angle = 0;
  let dir = 1;
  let sweep = 1;
  let hello = true;
  return {
    /** The next reading's text, with the hello before the first and a marker after a sweep's end. */
    next() {
      let out = '';
      if (hello) {
        hello = false;
        out += '#sonarmap-rig,1.0,step=1,settle_ms=28,max_cm=400,baud=115200\n';
      }
      const a = angle;
      let range = null;
      for (const [lo, hi, r] of objects) if (a >= lo && a <= hi) range = r;
      if (a >= 100 && a <= 107) range = 120 + 60 * Math.sin(sweep / 20);
      if (range !== null && rnd() < 0.03) range = null;
      else if (range === null && rnd() < 0.02) range = 20 + rnd() * 360;
      if (range !== null) range += (rnd() + rnd() + rnd() - 1.5) * 2;
      out += range === null ? `${a},-\n` : `${a},${range.toFixed(1)}\n`;
      if ((dir > 0 && a === 180) || (dir < 0 && a === 0)) {
        out += `#sweep,${sweep}\n`;
        sweep += 1;
        dir = -dir;
      }
      angle += dir;
      return out;
    },
  };
}

/**
 * Runs in the page: feeds `total` readings of soakStream(seed) to the fake port at `perMs`
 * readings a wall millisecond, cut into chunks of 1–24 bytes (seeded) as a serial port cuts
 * them, holding back while the page has more than `maxBacklog` chunks unread.
 */
function startFeeder({ total, perMs, seed, chunkSeed, maxBacklog }) {
  const gen = window.soakStream(seed);
  let c = chunkSeed >>> 0;
  const crnd = () => { c = (Math.imul(c, 1103515245) + 12345) >>> 0; return c / 4294967296; };
  const port = window.__fakeSerial.port;
  const feeder = { sent: 0, chunks: 0, stalls: 0, done: false, t0: performance.now(), wallMs: 0, pausedMs: 0 };
  // The rig pauses while the test takes a sample (a garbage collection and the probes take
  // seconds on a loaded machine): so the samples fall every SAMPLE_S of streaming whatever the
  // machine's load, and a step of the memory has samples after it to show it flat.
  let pausedAt = null;
  window.__soakPause = (on) => {
    const now = performance.now();
    if (on && pausedAt === null) pausedAt = now;
    if (!on && pausedAt !== null) { feeder.pausedMs += now - pausedAt; pausedAt = null; }
  };
  let carry = '';
  let id = 0;
  const tick = () => {
    if (pausedAt !== null) return;
    if (port.backlog() > maxBacklog) { feeder.stalls += 1; return; }
    const due = Math.min(total, Math.floor((performance.now() - feeder.t0 - feeder.pausedMs) * perMs));
    let text = carry;
    for (let n = Math.min(due - feeder.sent, 4000); n > 0; n -= 1) { text += gen.next(); feeder.sent += 1; }
    let i = 0;
    while (i < text.length) {
      const len = 1 + Math.floor(crnd() * 24);
      if (i + len > text.length && feeder.sent < total) break;
      port.feed(text.slice(i, i + len));
      feeder.chunks += 1;
      i += len;
    }
    carry = text.slice(i);
    if (feeder.sent >= total && carry === '') {
      feeder.done = true;
      feeder.wallMs = performance.now() - feeder.t0 - feeder.pausedMs;
      clearInterval(id);
    }
  };
  id = setInterval(tick, 8);
  window.__soakFeeder = feeder;
}

/** FNV-1a (32 bits) of `bytes`, as the fake port digests what it sends. */
function fnv1a(bytes) {
  let h = 0x811c9dc5;
  for (const b of bytes) h = Math.imul(h ^ b, 16777619) >>> 0;
  return h;
}

/** The raw bytes of a sonarmap recording's chunk lines (`@TIME escaped`), in order. */
function recordingBytes(text) {
  const parts = [];
  let restarts = 0;
  for (const line of text.split('\n')) {
    if (line.startsWith('!')) restarts += 1;
    if (!line.startsWith('@')) continue;
    const body = line.slice(line.indexOf(' ') + 1);
    const out = [];
    for (let i = 0; i < body.length; i += 1) {
      const ch = body.charCodeAt(i);
      if (ch !== 0x5c) { out.push(ch); continue; }
      const e = body[i + 1];
      if (e === 'x') { out.push(parseInt(body.slice(i + 2, i + 4), 16)); i += 3; } else {
        out.push({ n: 10, r: 13, t: 9, '\\': 0x5c }[e]);
        i += 1;
      }
    }
    parts.push(Buffer.from(out));
  }
  return { bytes: Buffer.concat(parts), chunks: parts.length, restarts };
}

/** Least-squares slope of ys over xs. */
function slope(xs, ys) {
  const n = xs.length;
  const mx = xs.reduce((a, b) => a + b, 0) / n;
  const my = ys.reduce((a, b) => a + b, 0) / n;
  let num = 0; let den = 0;
  for (let i = 0; i < n; i += 1) { num += (xs[i] - mx) * (ys[i] - my); den += (xs[i] - mx) ** 2; }
  return den ? num / den : 0;
}

const MB = 1024 * 1024;
const mb = (b) => (b / MB).toFixed(1);

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

test(`a rig streaming ${HOURS.toFixed(2)} h at ${SPEED}x: flat memory, frames all along, a byte-exact recording`, async () => {
  const total = Math.round(HOURS * READINGS_PER_HOUR);
  const warmup = Math.round((WARMUP_MIN / 60) * READINGS_PER_HOUR);
  const { page, context, problems } = await openLive(env, [FAKE_SERIAL, PAGE_PROBE, `window.soakStream = ${soakStream};`]);
  await page.selectOption('#persistence', 'last10');
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
  const cdp = await context.newCDPSession(page);
  await cdp.send('Performance.enable');

  const samples = [];
  const sample = async () => {
    await page.evaluate(() => window.__soakPause?.(true));
    await cdp.send('HeapProfiler.collectGarbage');
    const heap = await cdp.send('Runtime.getHeapUsage');
    const { metrics } = await cdp.send('Performance.getMetrics');
    const m = Object.fromEntries(metrics.map((x) => [x.name, x.value]));
    const p = await page.evaluate(() => ({
      wasm: window.__probe.memory(),
      frames: window.__probe.frames,
      blits: window.__probe.blits,
      readings: window.sonarmap.rig_status().readings,
      sent: window.__soakFeeder ? window.__soakFeeder.sent : 0,
      backlog: window.__fakeSerial.port.backlog(),
      perfMemory: performance.memory ? performance.memory.usedJSHeapSize : null,
      now: performance.now(),
    }));
    const s = { ...p, jsHeap: m.JSHeapUsedSize, heapUsage: heap.usedSize, nodes: m.Nodes, listeners: m.JSEventListeners };
    s.total = s.wasm + s.jsHeap;
    const prev = samples[samples.length - 1];
    s.windowFrames = prev ? s.frames - prev.frames : 0;
    s.windowBlits = prev ? s.blits - prev.blits : 0;
    s.windowS = prev ? (s.now - prev.now) / 1000 : 0;
    samples.push(s);
    await page.evaluate(() => window.__soakPause?.(false));
    const rigMin = s.readings / READINGS_PER_S / 60;
    console.log(`  rig ${rigMin.toFixed(1).padStart(6)} min  readings ${String(s.readings).padStart(8)}  `
      + `wasm ${mb(s.wasm).padStart(6)} MB  JS heap ${mb(s.jsHeap).padStart(5)} MB  total ${mb(s.total).padStart(6)} MB  `
      + `nodes ${s.nodes}  listeners ${s.listeners}  backlog ${s.backlog}  `
      + (prev ? `frames ${(s.windowFrames / s.windowS).toFixed(1)}/s blits ${(s.windowBlits / s.windowS).toFixed(1)}/s` : ''));
  };

  await sample();
  const perMs = (READINGS_PER_S * SPEED) / 1000;
  await page.evaluate(startFeeder, { total, perMs, seed: SEED, chunkSeed: SEED * 7919, maxBacklog: 2000 });
  for (;;) {
    await page.waitForTimeout(SAMPLE_S * 1000);
    await sample();
    const last = samples[samples.length - 1];
    if (last.readings >= total) break;
  }
  const feeder = await page.evaluate(() => window.__soakFeeder);
  const status = await page.evaluate(() => window.sonarmap.rig_status());
  const port = await page.evaluate(() => ({ bytes: window.__fakeSerial.port.sentBytes, hash: window.__fakeSerial.port.sentHash }));

  // The figures.
  const after = samples.filter((s) => s.readings >= warmup);
  const xs = after.map((s) => s.readings);
  const per = (key) => slope(xs, after.map((s) => s[key]));
  const [total_, wasm, js] = [per('total'), per('wasm'), per('jsHeap')];
  // The wasm memory only grows, and in steps: one step after the warm-up is the allocator
  // settling (from run to run it comes just before or just after the warm-up's end), a leak
  // keeps stepping. So one step is allowed when the memory is flat from it on.
  const stepAt = after.map((s, i) => i > 0 && s.wasm > after[i - 1].wasm);
  const steps = stepAt.filter(Boolean).length;
  const settled = after.slice(Math.max(0, stepAt.lastIndexOf(true)));
  const wasmSettled = settled.length >= 3 ? slope(settled.map((s) => s.readings), settled.map((s) => s.wasm)) : wasm;
  const first = after[0];
  const last = samples[samples.length - 1];
  const grown = (last.total - first.total) / Math.max(1, last.readings - first.readings);
  const windows = samples.slice(1);
  const rates = windows.map((s) => s.windowBlits / s.windowS);
  const wallS = feeder.wallMs / 1000;
  console.log(`soak: ${total} readings (${HOURS.toFixed(2)} h of rig time at ${READINGS_PER_S}/s), ${port.bytes} bytes in ${feeder.chunks} chunks, `
    + `${wallS.toFixed(1)} s of streaming (the pauses for the samples left out): ${((total / READINGS_PER_S) / wallS).toFixed(0)}x real time (asked ${SPEED}x; ${feeder.stalls} stalls)`);
  console.log(`memory: wasm ${mb(first.wasm)} -> ${mb(last.wasm)} MB, JS heap ${mb(first.jsHeap)} -> ${mb(last.jsHeap)} MB `
    + `from the warm-up's end (${WARMUP_MIN} min of rig time) to the end; DOM nodes ${first.nodes} -> ${last.nodes}, listeners ${first.listeners} -> ${last.listeners}`);
  console.log(`slope after the warm-up (least squares over ${after.length} samples): total ${total_.toFixed(1)} bytes/reading `
    + `= ${mb(total_ * READINGS_PER_HOUR)} MB an hour of rig time (wasm ${wasm.toFixed(1)}, JS heap ${js.toFixed(1)} bytes/reading); `
    + `end minus warm-up: ${grown.toFixed(1)} bytes/reading; the wasm memory grew in ${steps} step(s) after the warm-up, `
    + `${wasmSettled.toFixed(1)} bytes/reading from the last one on`);
  console.log(`frames: blits per second in each window min ${Math.min(...rates).toFixed(1)}, median `
    + `${rates.slice().sort((a, b) => a - b)[Math.floor(rates.length / 2)].toFixed(1)}, rAF callbacks ${last.frames}, blits ${last.blits}`);
  console.log('memory measured as: the wasm memory\'s byte length (WebAssembly.Memory kept by an init script) + CDP Performance.getMetrics JSHeapUsedSize after HeapProfiler.collectGarbage'
    + ` (Runtime.getHeapUsage ${mb(last.heapUsage)} MB; performance.memory ${last.perfMemory === null ? 'absent' : `${mb(last.perfMemory)} MB (quantised)`})`);

  assert.equal(status.readings, total, 'every reading sent was decoded');
  assert.equal(status.bad, 0, 'no bad records');
  assert.equal(status.bytes, port.bytes, 'the recording holds as many bytes as were sent');
  for (const s of windows) assert.ok(s.windowBlits > 0 && s.windowFrames > 0, `frames in every window: ${JSON.stringify(s)}`);
  assert.ok(after.length >= 3, `enough samples after the warm-up: ${after.length}`);
  assert.ok(wasm < FLAT_BYTES_PER_READING || (steps <= 1 && wasmSettled < FLAT_BYTES_PER_READING),
    `wasm memory grew ${wasm.toFixed(1)} bytes a reading after the warm-up in ${steps} steps (flat: under ${FLAT_BYTES_PER_READING}, or one step and flat after it)`);
  assert.ok(last.jsHeap - first.jsHeap < JS_HEAP_GROWTH, `the JS heap grew ${mb(last.jsHeap - first.jsHeap)} MB after the warm-up`);
  // The older sweeps are in the recording: the timeline says so and offers it whole.
  const label = await page.textContent('#timeline-label');
  assert.equal(await page.isVisible('#timeline-whole'), true, 'the whole recording is offered');
  assert.equal(await page.getAttribute('#timeline', 'min'), String(status.sweeps - 49), 'the scrubber starts at the first sweep kept');
  console.log(`timeline: ${label}, from sweep ${await page.getAttribute('#timeline', 'min')}; "${await page.textContent('#timeline-whole')}"`);

  // What was sent, made again here: the port's digest says it is what the page got.
  const gen = soakStream(SEED);
  const sentText = Array.from({ length: total }, () => gen.next()).join('');
  const sent = Buffer.from(sentText, 'latin1');
  assert.equal(sent.length, port.bytes);
  assert.equal(fnv1a(sent), port.hash, 'the stream made again is what the port sent');

  // IndexedDB: the stored recording, once the last batch is written.
  const readStored = () => page.evaluate(() => new Promise((resolve, reject) => {
    const open = indexedDB.open('sonarmap', 1);
    open.onerror = () => reject(open.error);
    open.onsuccess = () => {
      const tx = open.result.transaction(['recording'], 'readonly');
      const store = tx.objectStore('recording');
      const header = store.get('header');
      const all = store.getAll();
      tx.oncomplete = () => {
        const batches = all.result.filter((v) => typeof v === 'string' && (v.startsWith('@') || v.startsWith('!')));
        open.result.close();
        resolve({ text: header.result + batches.join(''), batches: batches.length });
      };
      tx.onerror = () => reject(tx.error);
    };
  }));
  let stored;
  let batches = 0;
  for (let k = 0; k < 100; k += 1) {
    const read = await readStored();
    stored = recordingBytes(read.text);
    batches = read.batches;
    if (stored.bytes.length >= sent.length) break;
    await page.waitForTimeout(200);
  }
  assert.equal(stored.restarts, 0);
  assert.ok(stored.bytes.equals(sent), `IndexedDB's recording is byte-exact (${stored.bytes.length} of ${sent.length} bytes)`);

  // The download (its text is made in the wasm module's memory, which never shrinks).
  const wasmBefore = await page.evaluate(() => window.__probe.memory());
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-recording')]);
  const file = join(ARTIFACTS, 'soak-recording.txt');
  await download.saveAs(file);
  const downloadedText = readFileSync(file, 'latin1');
  rmSync(file);
  const wasmAfter = await page.evaluate(() => window.__probe.memory());
  console.log(`download: wasm memory ${mb(wasmBefore)} -> ${mb(wasmAfter)} MB for a recording of `
    + `${mb(downloadedText.length)} MB of text (${mb(sent.length)} MB of bytes)`);
  const downloaded = recordingBytes(downloadedText);
  // The download, made in pieces, is the recording's text as the API (and the CLI's reader) has it.
  assert.ok(downloadedText === await page.evaluate(() => window.sonarmap.recording_text()), 'the download is the recording\'s text');
  assert.ok(downloaded.bytes.equals(sent), `the download is byte-exact (${downloaded.bytes.length} of ${sent.length} bytes)`);
  console.log(`byte-exact: ${sent.length} bytes sent = IndexedDB's ${stored.chunks} chunk lines (in ${batches} batches) = the download's ${downloaded.chunks} chunk lines`);
  assert.deepEqual(problems, []);
  await context.close();
});
