// End-to-end tests of the page's lock-down: one Content-Security-Policy in the pages and from
// the server; every request the page makes is for its own files (nothing read from a file or the
// rig leaves the browser); no CSP violation while the main features run; text from files and
// the rig is shown as text, never as markup, and the SVG export escapes it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { start, tableRows, WWW } from './harness.mjs';
import { CSP } from '../../scripts/serve.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const FAKE = readFileSync(join(here, 'fake-serial.js'), 'utf8');
const LARGE = join(tmpdir(), `sonarmap-security-${process.pid}.txt`);

/** The site's own files: the only addresses the page may ask for. */
const OWN = new Set(['/', '/index.html', '/style.css', '/main.js', '/worker.js', '/favicon.svg', '/sw.js',
  '/manifest.webmanifest', '/icons/icon-192.png', '/icons/icon-512.png', '/pkg/sonarmap.js',
  '/pkg/sonarmap_bg.wasm', '/pkg/build.js', '/pkg/worker/sonarmap.js', '/pkg/worker/sonarmap_bg.wasm',
  '/pkg/ahead/sonarmap.js', '/pkg/ahead/sonarmap_bg.wasm']);

/** Markup that would run if any text were inserted as HTML. */
const XSS = '<img src=x onerror="window.__pwned=1"><script>window.__pwned=2</script>';

let env;
before(async () => {
  // Just over the size the page hands to the worker (4 MB): the worker path runs under the CSP.
  const line = Array.from({ length: 181 }, (_, a) => `${a},${a > 60 && a < 80 ? 50 : 0}\n`).join('');
  writeFileSync(LARGE, line.repeat(Math.ceil((4.2 * 1024 * 1024) / line.length)));
  env = await start();
});
after(async () => {
  await env?.close();
  rmSync(LARGE, { force: true });
});

/** A fresh profile with the fake serial port, recording requests, console errors and CSP reports. */
async function open(query = '') {
  const context = await env.browser.newContext({ viewport: { width: 1280, height: 1000 }, acceptDownloads: true });
  await context.addInitScript(FAKE);
  await context.addInitScript(() => {
    window.__csp = [];
    document.addEventListener('securitypolicyviolation', (e) => {
      window.__csp.push(`${e.violatedDirective} blocked ${e.blockedURI} (${e.sourceFile}:${e.lineNumber})`);
    });
  });
  const requests = [];
  const problems = [];
  context.on('request', (r) => requests.push({ url: r.url(), method: r.method(), body: r.postData() }));
  const page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('worker', (w) => w.on('console', (m) => { if (m.type() === 'error') problems.push(`worker: ${m.text()}`); }));
  await page.goto(`${env.url}${query}`);
  await page.waitForSelector('html[data-ready="true"]');
  return { page, context, requests, problems };
}

const download = async (page, selector) => {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  const chunks = await (await d.createReadStream()).toArray();
  return Buffer.concat(chunks).toString('utf8');
};

test('the server sends the policy the pages carry: self only, no inline code, no eval', async () => {
  for (const name of ['index.html', 'bench.html']) {
    const res = await fetch(`${env.url}${name}`);
    assert.equal(res.headers.get('content-security-policy'), CSP);
    const html = readFileSync(join(WWW, name), 'utf8');
    const meta = html.match(/<meta http-equiv="Content-Security-Policy" content="([^"]+)">/);
    assert.ok(meta, `${name} has a CSP meta`);
    // The header adds frame-ancestors, which a <meta> cannot carry.
    assert.equal(`${meta[1]}; frame-ancestors 'none'`, CSP, `${name}: the meta and the header agree`);
    assert.doesNotMatch(html, /<script(?![^>]*\bsrc=)[^>]*>|\sstyle=|\son[a-z]+=/i, `${name}: no inline script, style or handler`);
  }
  for (const directive of ["script-src 'self' 'wasm-unsafe-eval'", "style-src 'self'", "worker-src 'self'", "default-src 'self'", "object-src 'none'"]) {
    assert.ok(CSP.includes(directive), directive);
  }
  assert.doesNotMatch(CSP, /unsafe-inline|'unsafe-eval'|https?:|\*/, 'no inline, no eval, no other origin');
});

test('the main features run with no CSP violation, and every request is for the site\'s own files', async () => {
  const { page, context, requests, problems } = await open();
  const origin = new URL(env.url).origin;
  // The simulated rig plays; the help overlay, projector mode, the explainer, compare mode.
  await page.waitForTimeout(500);
  await page.keyboard.press('?');
  await page.waitForSelector('#help:not([hidden])');
  await page.keyboard.press('Escape');
  await page.click('#projector');
  await page.click('#projector');
  await page.click('#explain-panel summary');
  await page.click('#explain-step');
  await page.selectOption('#compare-mode', 'before-after');
  await page.selectOption('#compare-mode', 'off');
  // The scene editor.
  await page.check('#edit-scene');
  await page.click('#add-can');
  await page.click('#scene-bigger');
  // A small log, then a large one through the worker.
  await page.setInputFiles('#open-file', { name: 'walls.txt', mimeType: 'text/plain', buffer: Buffer.from('10,100\n11,100\n12,100\n80,60\n81,60\n') });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('walls.txt'));
  await page.setInputFiles('#open-file', LARGE);
  await page.waitForFunction((n) => document.getElementById('source').textContent.includes(n), LARGE.split('/').pop(), { timeout: 60000 });
  assert.ok((await tableRows(page)).length > 0, 'the large file was read by the worker');
  // Every export.
  for (const id of ['#export-csv', '#export-json', '#export-particles', '#export-png', '#export-svg', '#export-session']) {
    assert.ok((await download(page, id)).length > 0, `${id} gave a file`);
  }
  await page.click('#share');
  // The rig: a whole sweep over the fake port, then the recording's download.
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
  await page.evaluate(() => {
    let text = '#sonarmap-rig,1.0\n';
    for (let a = 0; a <= 180; a += 1) text += `${a},${a > 30 && a < 50 ? '70.0' : '-'}\n`;
    window.__fakeSerial.port.feed(`${text}#sweep,1\n`);
  });
  await page.waitForFunction(() => window.sonarmap.rig_status().readings >= 181);
  await page.click('#disconnect');
  assert.match(await download(page, '#download-recording'), /^# sonarmap recording v1/);
  // Once the service worker runs, a reload is served through it: still only our files.
  await page.evaluate(() => navigator.serviceWorker.ready);
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  await page.waitForTimeout(300);

  const csp = await page.evaluate(() => window.__csp);
  assert.deepEqual(csp, [], 'no CSP violation');
  assert.deepEqual(problems.filter((p) => /Content Security Policy|Refused to/i.test(p)), [], 'no CSP complaint in the console');
  assert.deepEqual(problems, []);
  const foreign = requests.filter((r) => new URL(r.url).origin !== origin);
  assert.deepEqual(foreign, [], 'no request to another origin');
  const sent = requests.filter((r) => r.method !== 'GET' || r.body);
  assert.deepEqual(sent, [], 'nothing is sent: every request is a GET without a body');
  const paths = new Set(requests.map((r) => new URL(r.url).pathname));
  const unknown = [...paths].filter((p) => !OWN.has(p));
  assert.deepEqual(unknown, [], 'only the site\'s own files are asked for');
  for (const p of ['/', '/main.js', '/pkg/sonarmap_bg.wasm', '/worker.js', '/sw.js']) assert.ok(paths.has(p), `${p} was loaded`);
  console.log(`# security: ${requests.length} requests recorded, ${paths.size} distinct files, all same-origin GETs`);
  await context.close();
});

test('text from files, scenes and the rig is shown as text; the SVG export escapes it', async () => {
  const { page, context, problems } = await open('?scene=off');
  const noMarkup = () => page.evaluate(() => ({
    pwned: window.__pwned,
    imgs: document.querySelectorAll('img').length,
    scripts: [...document.scripts].filter((s) => !s.src).length,
  }));
  // A log whose name and bad lines are markup.
  const name = `${XSS}.txt`;
  const log = `${XSS}\n10,100\n11,100\n12,100\n${XSS},5\n`;
  await page.setInputFiles('#open-file', { name, mimeType: 'text/plain', buffer: Buffer.from(log) });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('<img src=x'));
  await page.click('#bad-count');
  assert.match(await page.textContent('#bad-records'), /<img src=x onerror=/, 'the bad line is listed as text');
  assert.match(await page.textContent('#source'), /<img src=x onerror="window.__pwned=1"><script>/);
  assert.deepEqual(await noMarkup(), { pwned: undefined, imgs: 0, scripts: 0 });
  // The SVG export carries the name as its title, escaped.
  const svg = await download(page, '#export-svg');
  assert.match(svg, /&lt;img src=x onerror=&quot;window.__pwned=1&quot;&gt;&lt;script&gt;/);
  assert.doesNotMatch(svg, /<img|<script/);
  const parsed = await page.evaluate((text) => {
    const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
    return { error: !!doc.querySelector('parsererror'), foreign: doc.querySelectorAll('img, script, foreignObject').length };
  }, svg);
  assert.deepEqual(parsed, { error: false, foreign: 0 }, 'the SVG is well-formed and holds no markup from the file');

  // A scene whose object label and name are markup: the ground-truth table shows them as text.
  const scene = { name: XSS, objects: [{ kind: 'round', centre: [0, 80], radius: 10, label: XSS }] };
  await page.setInputFiles('#scene-file', { name: 'scene.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(scene)) });
  await page.waitForFunction(() => document.getElementById('truth-body').textContent.includes('<img'));
  assert.deepEqual(await noMarkup(), { pwned: undefined, imgs: 0, scripts: 0 });

  // The rig's hello and garbled records.
  await page.click('#connect');
  await page.waitForFunction(() => document.getElementById('rig-status').textContent.includes('connected'));
  await page.evaluate((x) => {
    let good = '';
    for (let a = 10; a < 30; a += 1) good += `${a},50.0\n`;
    window.__fakeSerial.port.feed(`\n#sonarmap-rig,1.0,${x}\n${good}${x}\n${good}`);
  }, XSS);
  await page.waitForFunction(() => window.sonarmap.rig_status().bad >= 1);
  await page.click('#bad-count');
  await page.waitForFunction(() => document.getElementById('bad-records').textContent.includes('<img'));
  assert.deepEqual(await noMarkup(), { pwned: undefined, imgs: 0, scripts: 0 });
  assert.deepEqual(problems, []);
  await context.close();
});
