// The page's weight as a first visit downloads it: every file the server is asked for while the
// page loads, shows its first map and installs its service worker, each gzipped (zlib, level 9,
// as a static server would precompress it); what a worker started on demand loads is listed
// apart (`ON_DEMAND`). bench.test.mjs asserts the page at load within its
// budget (250 kB gzipped).
//
// Run alone (after `build_web`) with `node tests/e2e/weight.mjs`; bench.test.mjs prints it too.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { gzipSync } from 'node:zlib';
import { WWW, start } from './harness.mjs';

/** The file a served path names ('/' is index.html). */
const fileOf = (path) => (path.endsWith('/') ? `${path}index.html` : path).replace(/^\//, '');

/**
 * Loads the page in a fresh profile and measures what it fetched. Returns { rows, page, all, readyMs }:
 * `rows` one per distinct file as { file, raw, gz, by, atLoad } (`by` is 'page' for what the page asks for
 * before it registers its service worker, 'sw' for the worker script and what it alone precaches
 * for offline use); `page` sums the page's files plus the worker script, the build version it
 * imports and the manifest (what every first visit runs or links); `all` adds the offline precache's extra files (icons,
 * worker.js); `readyMs` is when the first map was drawn, in ms after navigation (a cold load:
 * the module compiled from the network, nothing cached).
 */
export async function measureWeight(env) {
  env.served.length = 0;
  const context = await env.browser.newContext({ viewport: { width: 1280, height: 900 } });
  // When the app reports ready (main.js, right after App.mount has drawn the first map).
  await context.addInitScript(() => {
    new MutationObserver((_, observer) => {
      if (document.documentElement?.dataset.ready === 'true') {
        window.__readyMs = performance.now();
        observer.disconnect();
      }
    }).observe(document, { subtree: true, attributes: true, attributeFilter: ['data-ready'] });
  });
  const page = await context.newPage();
  await page.goto(env.url);
  await page.waitForSelector('html[data-ready="true"]', { timeout: 30_000 });
  const readyMs = await page.evaluate(() => window.__readyMs);
  // The worker is ready once it has precached every file (its install waits for them).
  await page.evaluate(() => navigator.serviceWorker?.ready.then(() => true));
  // Any straggler (the manifest, an icon) has a moment to arrive.
  let seen = -1;
  while (seen !== env.served.length) {
    seen = env.served.length;
    await page.waitForTimeout(500);
  }
  await context.close();
  const firstWorker = env.served.findIndex((r) => r.dest === 'serviceworker');
  const byFile = new Map();
  env.served.forEach((r, i) => {
    const file = fileOf(r.path);
    // The worker's precache asks with no destination ('empty'); the page's own links (a late
    // favicon, say) carry theirs. The page's wasm fetch is 'empty' too, but comes first.
    const own = firstWorker < 0 || i < firstWorker || !['', 'empty'].includes(r.dest);
    if (own || !byFile.has(file)) byFile.set(file, own ? 'page' : 'sw');
  });
  const rows = [];
  for (const [file, by] of byFile) {
    let body;
    try {
      body = readFileSync(join(WWW, file));
    } catch {
      continue; // a 404 (say a browser's /favicon.ico guess) weighs nothing worth counting
    }
    rows.push({ file, raw: body.length, gz: gzipSync(body, { level: 9 }).length, by });
  }
  // The worker script and the build version it imports run on every first visit; the manifest is
  // the page's own link (a browser reads it when it offers to install, headless Chromium never).
  const ALSO = ['sw.js', 'pkg/build.js', 'manifest.webmanifest'];
  // Scripts a worker the page starts on demand loads, after the first map: the objects worker
  // (www/objects.js, with the first sweep to track: at once on the simulated rig's first visit)
  // in the large-file worker's module (its wasm is in the offline precache). Listed apart, not
  // in the page at load.
  const ON_DEMAND = ['objects.js', 'pkg/worker/sonarmap.js'];
  for (const r of rows) if (ON_DEMAND.includes(r.file)) r.by = 'demand';
  const atLoad = (r) => r.by === 'page' || ALSO.includes(r.file);
  const sum = (list) => list.reduce((s, r) => ({ raw: s.raw + r.raw, gz: s.gz + r.gz }), { raw: 0, gz: 0 });
  for (const r of rows) r.atLoad = atLoad(r);
  return { rows, page: sum(rows.filter(atLoad)), all: sum(rows), readyMs };
}

/** The figure as printable lines ('# ' first, as node:test shows diagnostics). */
export function weightLines({ rows, page, all, readyMs }) {
  // kB of 1000 bytes, as the target counts them.
  const kb = (n) => `${(n / 1000).toFixed(1)} kB`.padStart(9);
  const out = ['page weight (gzip -9), first visit:'];
  for (const r of [...rows].sort((a, b) => b.gz - a.gz)) {
    const note = r.atLoad ? '' : r.by === 'demand' ? '(on demand, after the first map)' : '(offline precache)';
    out.push(`  ${r.file.padEnd(24)} ${kb(r.raw)} raw ${kb(r.gz)} gz  ${note}`);
  }
  out.push(`  ${'page at load'.padEnd(24)} ${kb(page.raw)} raw ${kb(page.gz)} gz  (${page.gz} bytes; target 250 kB)`);
  out.push(`  ${'+ offline precache'.padEnd(24)} ${kb(all.raw)} raw ${kb(all.gz)} gz`);
  if (readyMs !== undefined) out.push(`first map drawn ${Math.round(readyMs)} ms after navigation (target 1 s)`);
  return out.map((l) => `# ${l}`);
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  const env = await start();
  try {
    for (const line of weightLines(await measureWeight(env))) console.log(line);
  } finally {
    await env.close();
  }
}
