// sonarmap's service worker; notes: www/README.md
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
  'objects.js',
  'favicon.svg',
  'manifest.webmanifest',
  'icons/icon-192.png',
  'icons/icon-512.png',
  'pkg/sonarmap.js',
  'pkg/sonarmap_bg.wasm',
  'pkg/worker/sonarmap.js',
  'pkg/worker/sonarmap_bg.wasm',
  'pkg/ahead/sonarmap.js',
  'pkg/ahead/sonarmap_bg.wasm',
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
  const abort = new AbortController();
  const timer = request.mode === 'navigate' ? setTimeout(() => abort.abort(), PATIENCE_MS) : 0;
  try {
    const response = await fetch(request, { signal: abort.signal, cache: 'no-cache' });
    if (response.status === 200 && response.type === 'basic') {
      const key = new URL(request.url);
      key.search = '';
      event.waitUntil(keep(key.href, response.clone()));
    }
    return response;
  } catch (e) {
    const from = { cacheName: CACHE, ignoreSearch: true };
    const kept = await caches.match(request, from)
      ?? (request.mode === 'navigate' ? await caches.match('./', from) : undefined);
    if (kept) return kept;
    throw e;
  } finally {
    clearTimeout(timer);
  }
}

async function keep(url, response) {
  const gone = () => self.serviceWorker?.state === 'redundant';
  if (gone() || !(await caches.has(CACHE))) return;
  await (await caches.open(CACHE)).put(url, response);
  if (gone()) await caches.delete(CACHE);
}
