// Shared set-up for the end-to-end tests: serve www/ on a free loopback port and drive Debian's
// Chromium through playwright-core (which never downloads a browser).
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../../scripts/serve.mjs';

const here = dirname(fileURLToPath(import.meta.url));
export const WWW = join(here, '..', '..', 'www');
export const ARTIFACTS = join(here, 'artifacts');
/** The fake `navigator.serial` (fake-serial.js), as a script to inject before the page's own. */
export const FAKE_SERIAL = readFileSync(join(here, 'fake-serial.js'), 'utf8');

/**
 * A probe for long runs, injected before the page's scripts: keeps the wasm module's memory
 * (`window.__probe.memory()`, its byte length; the page does not expose it) and counts the
 * animation frames that ran a callback of the page's and the map's blits (`putImageData`), so
 * a test can tell that frames keep coming.
 */
export const PAGE_PROBE = `(() => {
  const probe = { memories: [], frames: 0, blits: 0 };
  probe.memory = () => probe.memories.reduce((n, m) => n + m.buffer.byteLength, 0);
  const keep = (result) => {
    const instance = result instanceof WebAssembly.Instance ? result : result && result.instance;
    const memory = instance && instance.exports && instance.exports.memory;
    if (memory instanceof WebAssembly.Memory) probe.memories.push(memory);
    return result;
  };
  for (const name of ['instantiate', 'instantiateStreaming']) {
    const original = WebAssembly[name];
    if (original) WebAssembly[name] = function (...args) { return original.apply(this, args).then(keep); };
  }
  const raf = window.requestAnimationFrame.bind(window);
  window.requestAnimationFrame = (cb) => raf((t) => { probe.frames += 1; cb(t); });
  const put = CanvasRenderingContext2D.prototype.putImageData;
  CanvasRenderingContext2D.prototype.putImageData = function (...args) {
    if (this.canvas && this.canvas.id === 'map') probe.blits += 1;
    return put.apply(this, args);
  };
  window.__probe = probe;
})();`;

const CHROMIUM_FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic',
];

/** Starts the server and the browser; returns { url, browser, server, served, close }
 * (`server.close()` takes the site offline while the browser runs; `served` lists every request
 * the server answered, as { path, dest } with the browser's `Sec-Fetch-Dest`, oldest first). */
/**
 * The 100,000-particle log the redraw and zoom tests share: `sweeps` sweeps up and down in 1°
 * steps, every reading an echo, walls at steps of the angle that wobble from sweep to sweep (so
 * the clusters change all along the threshold's range). 553 sweeps give 100,093 particles.
 */
export function wobblyWallsLog(sweeps) {
  const lines = [];
  for (let s = 0; s < sweeps; s += 1) {
    for (let k = 0; k <= 180; k += 1) {
      const a = s % 2 === 0 ? k : 180 - k;
      const r = 60 + 25 * Math.floor(a / 15) + ((a * 7 + s * 3) % 11) * 0.8;
      lines.push(`${a},${r.toFixed(1)}`);
    }
  }
  return `${lines.join('\n')}\n`;
}

export async function start() {
  if (!existsSync(join(WWW, 'pkg', 'sonarmap_bg.wasm'))) {
    throw new Error('www/pkg is missing: build the page first (scripts/test does it)');
  }
  mkdirSync(ARTIFACTS, { recursive: true });
  const served = [];
  const server = await serve(WWW, 0, {
    onRequest: (path, req) => served.push({ path, dest: req.headers['sec-fetch-dest'] ?? '' }),
  });
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: CHROMIUM_FLAGS,
  });
  return {
    url: server.url,
    browser,
    server,
    served,
    close: async () => { await browser.close(); await server.close(); },
  };
}

/**
 * Opens the page in a fresh context; collects console errors, page errors and every request.
 * Resolves when the wasm app reports ready. `query` is the page address's query: by default
 * `?scene=off`, the recorded demo sweep, a still map the older tests describe; pass `''` for
 * the page as a newcomer sees it (the simulated rig, live).
 */
export async function openPage(env, { query = '?scene=off', ...options } = {}) {
  const context = await env.browser.newContext({ viewport: { width: 1280, height: 900 }, ...options });
  const page = await context.newPage();
  const problems = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(`${env.url}${query}`);
  await page.waitForSelector('html[data-ready="true"]', { timeout: 15000 });
  return { page, context, problems, requests };
}

/**
 * Opens the page (`?scene=off`) in a fresh 1280 × 1000 context that accepts downloads, with the
 * `scripts` (by default the fake serial port) run before the page's own; collects page errors
 * and console errors. Resolves when the app reports ready.
 */
export async function openLive(env, scripts = [FAKE_SERIAL]) {
  const context = await env.browser.newContext({ viewport: { width: 1280, height: 1000 }, acceptDownloads: true });
  for (const s of scripts) await context.addInitScript(s);
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  await page.goto(`${env.url}?scene=off`);
  await page.waitForSelector('html[data-ready="true"]');
  return { page, context, problems };
}

/** The Clusters table's body rows as arrays of cell texts. */
export function tableRows(page) {
  return page.$$eval('#clusters-body tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));
}

/** A digest of the canvas pixels, and how many differ from the top-left (background) pixel. */
export function canvasSummary(page) {
  return page.$eval('#map', (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let ink = 0; let hash = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] !== d[0] || d[i + 1] !== d[1] || d[i + 2] !== d[2]) ink += 1;
      hash = (hash * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
    }
    return { width: c.width, height: c.height, cssWidth: c.clientWidth, ink, hash };
  });
}

/**
 * The floor of loading `file` (a path): the same file decoded alone, nothing kept, by the
 * benchmark module's decoder in a worker like the load's (`www/worker.js` with `floor: true`).
 * Resolves to milliseconds.
 */
export async function decodeFloor(page, file) {
  await chooseFloorFile(page, file);
  return timeFloor(page);
}

/** Puts `file` in the page's hidden input for the floor (setting a 100 MB file costs the browser seconds of CPU). */
export async function chooseFloorFile(page, file) {
  await page.evaluate(() => {
    if (document.getElementById('floor-file')) return;
    const input = Object.assign(document.createElement('input'), { type: 'file', id: 'floor-file', hidden: true });
    document.body.append(input);
  });
  await page.setInputFiles('#floor-file', file);
}

/** The floor of the file [`chooseFloorFile`] put in the page, milliseconds. */
export function timeFloor(page) {
  return page.evaluate(() => new Promise((resolve, reject) => {
    const worker = new Worker('worker.js', { type: 'module' });
    worker.onmessage = ({ data }) => {
      worker.terminate();
      if (data.floor !== undefined) resolve(data.floor); else reject(new Error(data.error));
    };
    worker.postMessage({ floor: true, file: document.getElementById('floor-file').files[0], config: '' });
  }));
}
