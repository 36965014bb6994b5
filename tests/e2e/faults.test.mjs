// End-to-end tests of a rig misbehaving, over the fake serial port: 10 MB of noise, a 1 MB record
// with no terminator, a flood of 10,000 readings a second, a reload mid-recording, a replug, and a
// full storage quota. The page never freezes, the map keeps up, and no received byte is lost.
// (Unplug mid-sweep, glitches and a wrong baud rate are in serial.test.mjs.)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, tableRows, openLive as openLiveIn, FAKE_SERIAL } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** The page with the fake serial port and a storage quota the test can fill: puts of
 * recording batches (numeric keys) then fail. */
function openLive() {
  const quota = () => {
    const put = IDBObjectStore.prototype.put;
    IDBObjectStore.prototype.put = function (value, key) {
      if (window.__quotaFull && typeof key === 'number') throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
      return put.call(this, value, key);
    };
  };
  return openLiveIn(env, [FAKE_SERIAL, quota]);
}

async function connect(page) {
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('· connected'));
}

const rig = (page) => page.evaluate(() => window.sonarmap.rig_status());

/** One sweep, 0–180°, with two objects, in the sonarmap dialect. */
const SWEEP = (() => {
  let s = '';
  for (let a = 0; a <= 180; a += 1) s += a >= 60 && a <= 80 ? `${a},50.0\n` : a >= 120 && a <= 140 ? `${a},80.0\n` : `${a},-\n`;
  return `${s}#sweep,1\n`;
})();

/** After a reload, the restore offer's byte count. */
async function reloadAndOffer(page) {
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  await page.waitForFunction(() => !document.getElementById('restore').hidden, null, { timeout: 10000 });
  return Number((await page.textContent('#restore-text')).match(/\((\d+) bytes\)/)[1]);
}

test('10 MB of random bytes: the page stays responsive, says the baud looks wrong, keeps every byte and resynchronises', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  const MB10 = 10 * 1024 * 1024;
  const t0 = Date.now();
  await page.evaluate((total) => {
    let s = 12345;
    window.__fakeSerial.port.feedMany(total, 65536, (_, n) => {
      const b = new Uint8Array(n);
      for (let k = 0; k < n; k += 1) { s = (s * 1103515245 + 12345) >>> 0; b[k] = s >>> 24; }
      return b;
    });
  }, MB10);
  await page.waitForFunction((n) => window.sonarmap.rig_status().bytes >= n, MB10, { timeout: 60000, polling: 250 });
  const noiseMs = Date.now() - t0;
  // Still answering, and the garbage is recognised for what it is.
  await page.waitForFunction(() => /garbled/.test(document.getElementById('rig-message').textContent), null, { timeout: 5000 });
  const after = await rig(page);
  assert.ok(after.bad > 1000, `noise is bad records: ${after.bad}`);
  // Then a real sweep: decoding resynchronises at the next newline and the map fills.
  await page.evaluate((t) => window.__fakeSerial.port.feed(`\n#sonarmap-rig,1.0\n${t}`), SWEEP);
  await page.waitForFunction(() => [...document.querySelectorAll('#clusters-body tr')].some((tr) => tr.cells[6]?.textContent === '21'), null, { timeout: 20000 });
  const total = MB10 + 1 + '#sonarmap-rig,1.0\n'.length + SWEEP.length;
  assert.equal((await rig(page)).bytes, total, 'every byte received is counted');
  // The recording holds them all (stored, offered back after a reload).
  await page.waitForTimeout(500);
  assert.equal(await reloadAndOffer(page), total);
  console.log(`# faults: 10 MB of noise taken in ${noiseMs} ms, ${after.bad} bad records`);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a 1 MB record with no terminator is cut, counted once, and decoding resumes', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  await page.evaluate(() => window.__fakeSerial.port.feed('#sonarmap-rig,1.0\n10,50.0\n'));
  await page.evaluate(() => window.__fakeSerial.port.feedMany(1 << 20, 16384, (_, n) => new Uint8Array(n).fill(0x37)));
  await page.evaluate((t) => window.__fakeSerial.port.feed(`\n${t}`), SWEEP);
  // The reading before the long record is sweep 1; the sweep after it has both objects whole.
  await page.waitForFunction(() => [...document.querySelectorAll('#clusters-body tr')].filter((tr) => tr.cells[6]?.textContent === '21').length === 2, null, { timeout: 20000 });
  assert.deepEqual((await tableRows(page)).map((r) => r[6]), ['1', '21', '21']);
  const status = await rig(page);
  assert.equal(status.bad, 1, 'the over-long record is one bad record');
  await page.click('#bad-count');
  // The decoder keeps 4096 bytes of a record (DEFAULT_MAX_LINE) and counts the rest as cut off.
  assert.match(await page.textContent('#bad-records'), new RegExp(`record too long \\(${(1 << 20) - 4096} bytes cut off\\)`));
  assert.deepEqual(problems, []);
  await context.close();
});

test('a flood of 10,000 readings a second: the map keeps up and the recording drops nothing, even across a reload', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  await page.evaluate(() => window.__fakeSerial.port.feed('#sonarmap-rig,1.0\n'));
  const flood = await page.evaluate(async () => {
    const RATE = 10000; // readings a second
    const SECONDS = 3;
    const lines = [];
    for (let a = 0; a <= 180; a += 1) lines.push(a >= 60 && a <= 80 ? `${a},50.0\n` : `${a},-\n`);
    let sent = 0; let bytes = '#sonarmap-rig,1.0\n'.length; let frames = 0; let longest = 0;
    let last = performance.now();
    const frame = (t) => { frames += 1; longest = Math.max(longest, t - last); last = t; if (sent < RATE * SECONDS) requestAnimationFrame(frame); };
    requestAnimationFrame(frame);
    const t0 = performance.now();
    await new Promise((done) => {
      const tick = () => {
        const due = Math.min(RATE * SECONDS, Math.floor(((performance.now() - t0) / 1000) * RATE));
        let chunk = '';
        for (; sent < due; sent += 1) chunk += lines[sent % lines.length];
        if (chunk) { window.__fakeSerial.port.feed(chunk); bytes += chunk.length; }
        if (sent >= RATE * SECONDS) done(); else setTimeout(tick, 5);
      };
      tick();
    });
    const ms = performance.now() - t0;
    return { sent, bytes, ms, fps: (frames * 1000) / ms, longest };
  });
  await page.waitForFunction((n) => window.sonarmap.rig_status().readings >= n, flood.sent, { timeout: 20000 });
  const status = await rig(page);
  assert.equal(status.readings, flood.sent, 'every reading decoded');
  assert.equal(status.bytes, flood.bytes, 'every byte received');
  assert.equal(status.bad, 0);
  const rate = flood.sent / (flood.ms / 1000);
  assert.ok(rate >= 9000, `fed at ${rate.toFixed(0)} readings/s`);
  assert.ok(flood.fps >= 10, `the map kept drawing: ${flood.fps.toFixed(1)} frames/s`);
  assert.ok((await tableRows(page)).length >= 1, 'the Clusters table is current');
  // A reload mid-recording (still connected, no pause): the stored recording is whole.
  const offered = await reloadAndOffer(page);
  assert.equal(offered, flood.bytes, 'the reload lost nothing');
  await page.click('#restore-button');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('restored recording'));
  // The last partial sweep stays partial; every reading is there.
  assert.equal((await rig(page)).readings, flood.sent);
  console.log(`# faults: flood ${rate.toFixed(0)} readings/s for ${(flood.ms / 1000).toFixed(1)} s, ${flood.fps.toFixed(1)} frames/s (longest frame gap ${flood.longest.toFixed(0)} ms), ${flood.sent} readings kept, restored whole after a reload`);
  assert.deepEqual(problems, []);
  await context.close();
});

test('unplugged mid-record and plugged back: the page says so, and the session goes on', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  await page.evaluate((t) => window.__fakeSerial.port.feed(t.slice(0, 500) + '101,4'), SWEEP);
  await page.waitForFunction(() => window.sonarmap.rig_status().readings > 50);
  await page.evaluate(() => window.__fakeSerial.port.unplug());
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('unplugged'));
  const before = await rig(page);
  assert.equal(before.partial, 1, 'the cut record is partial, not a wrong reading');
  await page.evaluate(() => window.__fakeSerial.port.replug());
  await page.waitForFunction(() => document.getElementById('rig-message').textContent.includes('plugged in again'));
  await page.click('#reconnect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('· connected'));
  await page.evaluate((t) => window.__fakeSerial.port.feed(`#sonarmap-rig,1.0\n${t}`), SWEEP);
  await page.waitForFunction((n) => window.sonarmap.rig_status().readings >= n + 181, before.readings);
  assert.equal((await rig(page)).bad, 0);
  assert.deepEqual(problems, []);
  await context.close();
});

test('a full storage quota: a clear warning, the recording goes on in memory, and downloads whole', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  await page.evaluate(() => window.__fakeSerial.port.feed('#sonarmap-rig,1.0\n10,50.0\n11,50.0\n'));
  await page.waitForTimeout(300);
  await page.evaluate(() => { window.__quotaFull = true; });
  await page.evaluate((t) => window.__fakeSerial.port.feed(t), SWEEP);
  await page.waitForFunction(() => /storage is full/.test(document.getElementById('rig-message').textContent), null, { timeout: 5000 });
  assert.match(await page.textContent('#rig-message'), /in memory only.*download it/);
  // Recording goes on.
  await page.evaluate(() => window.__fakeSerial.port.feed('12,77.7\n13,77.7\n'));
  await page.waitForFunction(() => window.sonarmap.rig_status().readings >= 2 + 181 + 2);
  assert.equal(await page.isEnabled('#download-recording'), true, 'the download is offered');
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-recording')]);
  const text = Buffer.concat(await (await download.createReadStream()).toArray()).toString('utf8');
  assert.match(text, /^# sonarmap recording v1\n/);
  const got = await page.evaluate(() => window.sonarmap.recording_text());
  assert.equal(text, got, 'the download is the whole recording');
  assert.match(text, /12,77\.7/, 'with what came after the quota filled');
  assert.match(text, /10,50\.0/, 'and what came before');
  assert.deepEqual(problems, []);
  await context.close();
});
