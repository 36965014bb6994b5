// End-to-end tests of the offline page: after one visit the service worker holds the page's files
// (a cache named by the build), a rebuild is shown at once while the server runs and replaces the
// old cache, the page is installable, and with the server stopped a reload still runs the demo.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { WWW } from './harness.mjs';
import { serve } from '../../scripts/serve.mjs';

// A copy of the built site, so "rebuilding" it here never touches www/ under the other tests.
const TMP = mkdtempSync(join(tmpdir(), 'sonarmap-offline-'));
const SITE = join(TMP, 'site');
const PROFILE = join(TMP, 'profile');
const build = () => readFileSync(join(SITE, 'pkg', 'build.js'), 'utf8').match(/SONARMAP_BUILD = '([^']+)'/)[1];

let server;
let context;
before(async () => {
  cpSync(WWW, SITE, { recursive: true });
  server = await serve(SITE, 0);
  // A real (persistent) profile: installability is not judged in an incognito-like context.
  context = await chromium.launchPersistentContext(PROFILE, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
    viewport: { width: 1280, height: 900 },
  });
});
after(async () => {
  await context?.close();
  await server?.close().catch(() => {});
  rmSync(TMP, { recursive: true, force: true });
});

const cacheState = (page) => page.evaluate(async () => {
  const out = {};
  for (const name of await caches.keys()) {
    out[name] = (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname).sort();
  }
  return out;
});

test('after one visit the page is installable, keeps its files per build, and runs with the server stopped', async () => {
  const page = context.pages()[0] ?? await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  await page.goto(server.url);
  await page.waitForSelector('html[data-ready="true"]');
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 20000 });

  // The cache is named by the build and holds the whole shell, the module and its glue.
  const v1 = build();
  let caches = await cacheState(page);
  assert.deepEqual(Object.keys(caches), [`sonarmap-${v1}`]);
  for (const p of ['/', '/index.html', '/main.js', '/worker.js', '/style.css', '/manifest.webmanifest',
    '/icons/icon-192.png', '/icons/icon-512.png', '/pkg/sonarmap.js', '/pkg/sonarmap_bg.wasm', '/pkg/build.js']) {
    assert.ok(caches[`sonarmap-${v1}`].includes(p), `${p} is kept: ${caches[`sonarmap-${v1}`]}`);
  }

  // Installable: Chromium's own check finds nothing missing.
  const cdp = await context.newCDPSession(page);
  const { installabilityErrors } = await cdp.send('Page.getInstallabilityErrors');
  assert.deepEqual(installabilityErrors, [], JSON.stringify(installabilityErrors));
  const manifest = await cdp.send('Page.getAppManifest');
  assert.deepEqual(manifest.errors, []);
  assert.match(manifest.url, /manifest\.webmanifest$/);

  // A rebuild: a reload shows the new files at once (network first), and the new build's worker
  // replaces the old cache.
  writeFileSync(join(SITE, 'index.html'), readFileSync(join(SITE, 'index.html'), 'utf8').replace('<title>sonarmap', '<title>sonarmap (rebuilt)'));
  writeFileSync(join(SITE, 'pkg', 'build.js'), `self.SONARMAP_BUILD = '${v1}-next';\n`);
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]');
  assert.match(await page.title(), /\(rebuilt\)/, 'a developer never sees the page before the rebuild');
  // Chromium may hold an update check back until the old worker has been idle a while (30-60 s
  // seen here, with update() resolving at once or only then): the new cache is waited for.
  const checked = Date.now();
  await page.evaluate(async () => (await navigator.serviceWorker.getRegistration()).update());
  for (; Date.now() - checked < 120000; await page.waitForTimeout(200)) {
    if (Object.keys(await cacheState(page)).join() === `sonarmap-${v1}-next`) break;
  }
  caches = await cacheState(page);
  assert.deepEqual(Object.keys(caches), [`sonarmap-${v1}-next`], 'the old build\'s cache is gone');

  // The server goes away: the page still reloads, and the simulated rig plays.
  await server.close();
  await assert.rejects(fetch(server.url), 'the server is down');
  await page.reload();
  await page.waitForSelector('html[data-ready="true"]', { timeout: 20000 });
  assert.match(await page.title(), /\(rebuilt\)/);
  assert.match(await page.textContent('#source'), /simulated rig/);
  const r0 = await page.evaluate(() => window.sonarmap.rig_status().readings);
  await page.waitForFunction((n) => window.sonarmap.rig_status().readings > n + 20, r0, { timeout: 10000 });
  await page.waitForFunction(() => document.querySelectorAll('#clusters-body tr').length > 0);
  // A log opens offline too.
  await page.setInputFiles('#open-file', { name: 'offline.txt', mimeType: 'text/plain', buffer: Buffer.from('10,100\n11,100\n12,100\n') });
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('offline.txt'));
  assert.deepEqual(problems, []);
});
