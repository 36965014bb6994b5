// The service worker: keeps the page's own files so that after one visit sonarmap opens and
// runs with the network off, and can be installed as an app.
//
// Network first, the cache as the fallback: while the server answers, every file comes fresh
// from it (a developer's rebuild, `./scripts/demo`, is never shown stale, and the glue and the
// wasm always come from the same build); when it does not, the copy kept at the last visit is
// served. The cache's name carries the build's version (written by `build_web` into
// `pkg/build.js`, a hash of the module and its glue), so a new build installs a new worker,
// precaches that build whole, and `activate` deletes every older cache.
//
// Only same-origin GETs are handled. Nothing the page reads — files, serial data — is ever
// sent anywhere: the page makes no requests but for its own files (see tests/e2e/security).
/* global importScripts */
try {
  importScripts('pkg/build.js');
} catch {
  self.SONARMAP_BUILD = 'dev';
}
const CACHE = `sonarmap-${self.SONARMAP_BUILD || 'dev'}`;
const SHELL = [
  './',
  'index.html',
  'style.css',
  'main.js',
  'worker.js',
  'favicon.svg',
  'manifest.webmanifest',
  'icons/icon-192.png',
  'icons/icon-512.png',
  'pkg/sonarmap.js',
  'pkg/sonarmap_bg.wasm',
  'pkg/worker/sonarmap.js',
  'pkg/worker/sonarmap_bg.wasm',
  'pkg/build.js',
];
/** How long a page load may wait for the server before the kept page is shown ("lie-fi"). */
const PATIENCE_MS = 4000;

self.addEventListener('install', (event) => {
  event.waitUntil((async () => {
    const cache = await caches.open(CACHE);
    await cache.addAll(SHELL.map((p) => new Request(p, { cache: 'no-cache' })));
    await self.skipWaiting();
  })());
});

self.addEventListener('activate', (event) => {
  event.waitUntil((async () => {
    for (const name of await caches.keys()) {
      if (name.startsWith('sonarmap-') && name !== CACHE) await caches.delete(name);
    }
    await self.clients.claim();
  })());
});

self.addEventListener('fetch', (event) => {
  const { request } = event;
  const url = new URL(request.url);
  if (request.method !== 'GET' || url.origin !== self.location.origin) return;
  event.respondWith(fresh(request, event));
});

async function fresh(request, event) {
  const cache = await caches.open(CACHE);
  // Only the page itself gives up early (then its files come from the cache or the network as
  // they can): a slow module on a busy machine is still worth waiting for.
  const abort = new AbortController();
  const timer = request.mode === 'navigate' ? setTimeout(() => abort.abort(), PATIENCE_MS) : 0;
  try {
    const response = await fetch(request, { signal: abort.signal, cache: 'no-cache' });
    if (response.status === 200 && response.type === 'basic') {
      // The page's address may carry settings (`?scene=off`): keep one copy per path.
      const key = new URL(request.url);
      key.search = '';
      event.waitUntil(cache.put(key.href, response.clone()));
    }
    return response;
  } catch (e) {
    const kept = await cache.match(request, { ignoreSearch: true })
      ?? (request.mode === 'navigate' ? await cache.match('./') : undefined);
    if (kept) return kept;
    throw e;
  } finally {
    clearTimeout(timer);
  }
}
