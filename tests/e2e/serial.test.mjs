// End-to-end tests of the live rig over a fake Web Serial port injected before the page loads.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, tableRows, openLive as openLiveIn, FAKE_SERIAL, ARTIFACTS } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const CLI = join(here, '..', '..', 'target', 'debug', 'sonarmap');

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** The page with the fake serial port, or (`noSerial`) in a browser without Web Serial. */
function openLive(options = {}) {
  const noSerial = () => {
    Object.defineProperty(Navigator.prototype, 'serial', { configurable: true, get() { return undefined; } });
  };
  return openLiveIn(env, [options.noSerial ? noSerial : FAKE_SERIAL]);
}

const feed = (page, data) => page.evaluate((d) => window.__fakeSerial.port.feed(d), data);
const status = (page) => page.textContent('#rig-status');
const message = (page) => page.textContent('#rig-message');

async function connect(page) {
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
}

/** A scene: objects at 60–80° (50 cm) and 120–140° (80 cm); no echo elsewhere. */
function scene() {
  const out = [];
  for (let a = 0; a <= 180; a += 1) {
    const d = a >= 60 && a <= 80 ? 50 : a >= 120 && a <= 140 ? 80 : 0;
    out.push([a, d]);
  }
  return out;
}

/** The scene in each dialect, with a partial record first (as when a port is joined mid-stream). */
const DIALECTS = {
  sonarmap: () => '.4\n#sonarmap-rig,1.0,step=1,settle_ms=40,max_cm=400,baud=115200\n'
    + scene().map(([a, d]) => (d ? `${a},${d}.0\n` : `${a},-\n`)).join('') + '#sweep,1\n',
  lines: () => '5\r\n' + scene().map(([a, d]) => `${a},${d}\r\n`).join(''),
  period: () => '7.' + scene().map(([a, d]) => `${a},${d}.`).join(''),
  star: () => '9#' + scene().map(([a, d]) => `${a}*${d}#`).join(''),
  semicolon: () => '2;' + scene().map(([a, d]) => `${a},${d};`).join(''),
  colon: () => '1\n' + scene().map(([a, d]) => `${a}:${d}\n`).join(''),
  paren: () => '5)\n' + scene().map(([a, d]) => `(${a}, ${d})\n`).join(''),
  labelled: () => 'cm\n' + scene().map(([a, d]) => `Angle: ${a}°, Distance: ${d}cm\n`).join(''),
  'per-sweep': () => '80,0\n' + `1,${scene().map(([, d]) => d).join(',')}\n`.repeat(2),
};

/** Splits a string into random chunks (seeded, so failures repeat). */
function chunks(text, seed) {
  let s = seed;
  const rnd = () => { s = (s * 1103515245 + 12345) % 2147483648; return s / 2147483648; };
  const out = [];
  let i = 0;
  while (i < text.length) {
    const n = 1 + Math.floor(rnd() * 23);
    out.push(text.slice(i, i + n));
    i += n;
  }
  return out;
}

test('every dialect, streamed in random chunks, fills the Clusters table', async () => {
  const { page, context, problems } = await openLive();
  for (const [name, make] of Object.entries(DIALECTS)) {
    // A fresh connection per dialect: the chooser, then the stream.
    if (await page.isEnabled('#disconnect')) {
      await page.click('#disconnect');
      await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('disconnected'));
    }
    await page.evaluate(() => { window.__fakeSerial.nextPort = new window.__FakePort({ usbVendorId: 0x0403, usbProductId: 0x6001 }); });
    await connect(page);
    for (const c of chunks(make(), name.length * 7919)) await feed(page, c);
    const sweeps = name === 'per-sweep' ? 2 : 1;
    await page.waitForFunction((n) => document.querySelectorAll('#clusters-body tr').length === n, 2 * sweeps, { timeout: 5000 })
      .catch(() => {});
    const rows = await tableRows(page);
    assert.equal(rows.length, 2 * sweeps, `${name}: ${JSON.stringify(rows)}`);
    for (const r of rows) assert.equal(r[6], '21', `${name}: each object is 21 particles: ${JSON.stringify(rows)}`);
    const rig = await page.evaluate(() => window.sonarmap.rig_status());
    assert.equal(rig.dialect, name, `${name} detected`);
    assert.equal(rig.bad, 0, `${name}: no bad records`);
    // The status line refreshes once a second.
    await page.waitForFunction((n) => document.getElementById('rig-status').textContent.endsWith(`format ${n}`), name);
  }
  assert.deepEqual(problems, []);
  await context.close();
});

test('the port chooser is filtered to USB-serial chips, opens at the chosen baud, and the choice is remembered', async () => {
  const { page, context } = await openLive();
  await page.selectOption('#baud', '9600');
  await connect(page);
  const req = await page.evaluate(() => window.__fakeSerial.requests[0]);
  assert.deepEqual(req.filters.map((f) => f.usbVendorId), [0x2341, 0x1a86, 0x0403, 0x10c4]);
  assert.equal(await page.evaluate(() => window.__fakeSerial.port.baud), 9600);
  assert.ok(await page.evaluate(() => window.__fakeSerial.port.bufferSize) >= 4096);
  assert.match(await status(page), /Arduino \(2341:0043\) · 9600 baud · connected/);
  await page.check('#all-ports');
  await page.click('#disconnect');
  await page.evaluate(() => { window.__fakeSerial.nextPort = new window.__FakePort({}); });
  await page.click('#connect');
  await page.waitForFunction(() => window.__fakeSerial.requests.length === 2);
  assert.equal(await page.evaluate(() => window.__fakeSerial.requests[1].filters), undefined, 'show all ports: no filters');
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  assert.equal(await page.inputValue('#baud'), '9600');
  await context.close();
});

test('a dismissed chooser, a port in use and a browser without Web Serial each explain themselves', async () => {
  const { page, context } = await openLive();
  await page.evaluate(() => { window.__fakeSerial.dismiss = true; });
  await page.click('#connect');
  await page.waitForFunction(() => !document.getElementById('rig-message').hidden);
  assert.match(await message(page), /No port was chosen/);
  await page.evaluate(() => {
    window.__fakeSerial.dismiss = false;
    const p = new window.__FakePort({ usbVendorId: 0x2341, usbProductId: 0x0043 });
    p.openError = { name: 'NetworkError', message: 'Failed to open serial port.' };
    window.__fakeSerial.nextPort = p;
  });
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-message').textContent.includes('another program'));
  assert.match(await message(page), /Serial Monitor/);
  await context.close();

  const bare = await openLive({ noSerial: true });
  assert.match(await bare.page.textContent('#rig-message'), /no Web Serial.*Chrome, Edge or Opera/s);
  assert.ok((await tableRows(bare.page)).length >= 5, 'the demo still runs');
  await bare.context.close();
});

test('unplugging mid-sweep keeps the data; reconnect resumes the same session; glitches are survived', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  const text = DIALECTS.sonarmap();
  const half = text.indexOf('100,-');
  await feed(page, text.slice(0, half));
  await page.waitForFunction(() => document.querySelectorAll('#clusters-body tr').length === 1);
  // A recoverable error: the stream is replaced and reading goes on.
  await page.evaluate(() => window.__fakeSerial.port.glitch('BufferOverrunError'));
  await page.waitForFunction(() => document.getElementById('rig-message').textContent.includes('BufferOverrunError'));
  await page.waitForTimeout(100);
  await feed(page, text.slice(half, half + 200));
  await page.evaluate(() => window.__fakeSerial.port.unplug());
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('unplugged'));
  assert.match(await message(page), /disconnected.*Everything received is kept.*Reconnect/s);
  const kept = await tableRows(page);
  assert.ok(kept.length >= 1, 'clusters kept after unplug');
  assert.equal(await page.isVisible('#reconnect'), true);
  await page.click('#reconnect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('· connected'));
  // The board resets on open: it starts again with its hello.
  await feed(page, text.slice(2));
  await page.waitForFunction(() => window.sonarmap.rig_status().readings > 181);
  const rig = await page.evaluate(() => window.sonarmap.rig_status());
  assert.equal(rig.bad, 0, JSON.stringify(rig));
  const rec = await page.evaluate(() => window.sonarmap.recording_text());
  assert.match(rec, /^# sonarmap recording v1\n/);
  assert.match(rec, /\n![\d.]+ restart\n/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('commands and host-paced requests are written to the port', async () => {
  const { page, context } = await openLive();
  await connect(page);
  await page.click('.commands summary');
  await page.click('#cmd-pause');
  await page.fill('#cmd-step', '3');
  await page.click('#cmd-step-send');
  await page.fill('#cmd-settle', '60');
  await page.click('#cmd-settle-send');
  await page.waitForFunction(() => window.__fakeSerial.port.written.includes('settle 60'));
  assert.equal(await page.evaluate(() => window.__fakeSerial.port.written), 'pause\nstep 3\nsettle 60\n');
  await page.fill('#cmd-step', '99');
  await page.click('#cmd-step-send');
  assert.match(await message(page), /step: enter a whole number from 1 to 30/);
  await feed(page, '#sonarmap-rig,1.0\n#ack,pause\n');
  await page.fill('#host-byte', 'P');
  await page.check('#host-paced');
  await feed(page, '10,50\n11,51\n12,52\n');
  await page.waitForFunction(() => window.__fakeSerial.port.written.endsWith('PPP'));
  await context.close();
});

test('a wrong baud rate and a silent rig are explained', async () => {
  const { page, context } = await openLive();
  await page.selectOption('#baud', '9600');
  await connect(page);
  const noise = Array.from({ length: 300 }, (_, i) => 0x80 | ((i * 37) % 128));
  await feed(page, noise);
  await page.waitForFunction(() => document.getElementById('rig-message').textContent.includes('garbled'), null, { timeout: 4000 });
  assert.match(await message(page), /Try 115200/);
  await page.click('#disconnect');
  await page.evaluate(() => { window.__fakeSerial.nextPort = new window.__FakePort({ usbVendorId: 0x2341, usbProductId: 1 }); });
  await connect(page);
  await page.waitForFunction(() => document.getElementById('rig-message').textContent.includes('No data for 5 s'), null, { timeout: 9000 });
  await context.close();
});

test('the recording is stored as it grows, restored after a reload, and downloads for the CLI', async () => {
  const { page, context, problems } = await openLive();
  await connect(page);
  const text = DIALECTS.sonarmap();
  for (const c of chunks(text, 42)) await feed(page, c);
  await page.waitForFunction(() => document.querySelectorAll('#clusters-body tr').length === 2);
  const live = await tableRows(page);
  // The download is what the page recorded; the CLI reads it to the same clusters.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-recording')]);
  const file = join(ARTIFACTS, 'recording.txt');
  await download.saveAs(file);
  const saved = readFileSync(file, 'utf8');
  assert.match(saved, /^# sonarmap recording v1\n/);
  assert.match(saved, /# hello: #sonarmap-rig,1.0/);
  if (existsSync(CLI)) {
    const out = spawnSync(CLI, ['analyze', file], { encoding: 'utf8' });
    assert.equal(out.status, 0, out.stderr);
    const cli = out.stdout.trim().split('\n').slice(1).map((l) => l.split(','));
    assert.deepEqual(cli.map((r) => r[6]), live.map((r) => r[6]), 'same weights');
    assert.deepEqual(cli.map((r) => Number(r[4]).toFixed(1)), live.map((r) => r[4]), 'same ranges');
  }
  // Reload (as after a crash): the page offers the stored recording, complete.
  await page.waitForTimeout(800);
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  await page.waitForFunction(() => !document.getElementById('restore').hidden, null, { timeout: 5000 });
  assert.match(await page.textContent('#restore-text'), new RegExp(`\\(${Buffer.byteLength(text)} bytes\\)`));
  await page.click('#restore-button');
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('restored recording'));
  assert.deepEqual(await tableRows(page), live);
  const restored = await page.evaluate(() => window.sonarmap.recording_text());
  assert.equal(restored.split('\n').filter((l) => l.startsWith('@')).join(''), saved.split('\n').filter((l) => l.startsWith('@')).join(''));
  assert.deepEqual(problems, []);
  await page.screenshot({ path: join(ARTIFACTS, 'live.png') });
  await context.close();
});

test('a port granted before is offered for one-click reconnect on load', async () => {
  const { page, context } = await openLive();
  await page.evaluate(() => sessionStorage.setItem('fake-serial-granted', '1'));
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  await page.waitForFunction(() => !document.getElementById('reconnect').hidden);
  assert.match(await status(page), /CH340 \(1a86:7523\) was used before/);
  await page.click('#reconnect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
  assert.equal(await page.evaluate(() => window.__fakeSerial.requests.length), 0, 'no chooser');
  await context.close();
});
