// The 100 MB load of tests/e2e/large.test.mjs against its floor (`decodeFloor`: the same bytes
// decoded alone by the same decoder in a worker), for two checkouts side by side: both served,
// one browser, runs alternating (the order swapped every pair). A run opens a fresh page, presses
// Open a log, picks the file in the chooser a second later and times it until the load panel
// hides with the file on show (from Node, and in the page from the input's `change`), notes
// when the first batch showed, then times the floor in the same page. Prints each run, the
// medians and the ratios; with THREADS=1, each thread's CPU seconds in the load (Linux /proc).
// Usage: node scripts/large-ab.mjs DIR_A DIR_B [PAIRS]   (a DIR: a checkout with www/pkg built,
// e.g. `git worktree add --detach ../before REV` and build_web there). PAUSE_CMD and
// RESUME_CMD, if set, are shell commands run around each run's timed part (to pause other
// work on the machine; given KEEP_PID, this script's pid, whose children are its browser).
import { rmSync, readdirSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { execSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { writeLargeLog } from '../tests/e2e/large-log.mjs';
import { decodeFloor } from '../tests/e2e/harness.mjs';

const [dirA, dirB, pairsArg] = process.argv.slice(2);
const pairs = Number(pairsArg || 5);
const require = createRequire(new URL('../tests/e2e/package.json', import.meta.url));
const { chromium } = require('playwright-core');
const { serve: serveA } = await import(join(dirA, 'scripts/serve.mjs'));
const { serve: serveB } = await import(join(dirB, 'scripts/serve.mjs'));

const FILE = join(tmpdir(), `sonarmap-large-ab-${process.pid}.txt`);
const blocks = writeLargeLog(FILE);

const servers = { A: await serveA(join(dirA, 'www'), 0), B: await serveB(join(dirB, 'www'), 0) };
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
});
// CPU seconds of every thread of this process's descendants (the browser), by thread name.
function threads() {
  const parent = new Map();
  for (const d of readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try { const st = readFileSync(`/proc/${d}/stat`, 'utf8'); parent.set(Number(d), Number(st.slice(st.lastIndexOf(')') + 2).split(' ')[1])); } catch { /* gone */ }
  }
  const mine = (pid) => { for (let p = pid, k = 0; p > 1 && k < 20; p = parent.get(p) ?? 0, k += 1) if (p === process.pid) return true; return false; };
  const out = new Map();
  for (const [pid] of parent) {
    if (pid === process.pid || !mine(pid)) continue;
    let tasks = [];
    try { tasks = readdirSync(`/proc/${pid}/task`); } catch { continue; }
    for (const t of tasks) {
      try {
        const st = readFileSync(`/proc/${pid}/task/${t}/stat`, 'utf8');
        const name = st.slice(st.indexOf('(') + 1, st.lastIndexOf(')'));
        const f = st.slice(st.lastIndexOf(')') + 2).split(' ');
        out.set(`${pid}/${t}`, { name, cpu: (Number(f[11]) + Number(f[12])) / 100 });
      } catch { /* gone */ }
    }
  }
  return out;
}
function spent(before, after) {
  const by = new Map();
  for (const [k, v] of after) {
    const d = v.cpu - (before.get(k)?.cpu ?? 0);
    // The two workers' threads share a name: each is kept apart (the reader is the busier).
    const key = v.name === 'DedicatedWorker' ? `${v.name} ${k.split('/')[1]}` : v.name;
    if (d > 0) by.set(key, (by.get(key) ?? 0) + d);
  }
  return [...by].sort((a, b) => b[1] - a[1]);
}
const sh = (cmd) => { if (cmd) execSync(cmd, { stdio: 'inherit', env: { ...process.env, KEEP_PID: String(process.pid) } }); };

async function run(which) {
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
  await context.addInitScript(`(() => {
    const memories = [];
    const keep = (r) => { const i = r instanceof WebAssembly.Instance ? r : r && r.instance; if (i && i.exports && i.exports.memory instanceof WebAssembly.Memory) memories.push(i.exports.memory); return r; };
    for (const name of ['instantiate', 'instantiateStreaming']) { const o = WebAssembly[name]; if (o) WebAssembly[name] = function (...a) { return o.apply(this, a).then(keep); }; }
    window.__memory = () => memories.reduce((n, m) => n + m.buffer.byteLength, 0);
  })();`);
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  await page.goto(`${servers[which].url}?scene=off`);
  await page.waitForSelector('html[data-ready="true"]', { timeout: 30000 });
  await page.waitForTimeout(500);
  sh(process.env.PAUSE_CMD);
  try {
    // As a user opens it: Open a log pressed, the file picked in the chooser a second later.
    const chooser = page.waitForEvent('filechooser');
    await page.click('#open-file');
    const picker = await chooser;
    await page.waitForTimeout(1000);
    await page.evaluate(() => {
      window.__t = {};
      document.getElementById('open-file').addEventListener('change', () => { window.__t.change = performance.now(); }, { capture: true });
      new MutationObserver(() => {
        if (document.getElementById('load-panel').hidden && window.__t.change) window.__t.hidden ??= performance.now();
      }).observe(document.getElementById('load-panel'), { attributes: true });
      new MutationObserver(() => {
        if (Number(document.getElementById('load-progress').getAttribute('value')) > 0) window.__t.first ??= performance.now();
      }).observe(document.getElementById('load-progress'), { attributes: true });
    });
    const cpu0 = process.env.THREADS ? threads() : new Map();
    const t0 = Date.now();
    await picker.setFiles(FILE);
    const seen = new Map();
    const sample = () => { for (const [k, v] of threads()) seen.set(k, v); };
    const sampler = process.env.THREADS ? setInterval(sample, 50) : null;
    await page.waitForFunction(() => window.__t.hidden && document.getElementById('source').textContent.includes('sonarmap-large'), null, { polling: 10, timeout: 120000 });
    const seconds = (Date.now() - t0) / 1000;
    if (sampler) { clearInterval(sampler); sample(); }
    const cpu = spent(cpu0, seen);
    const [inPage, first] = await page.evaluate(() => [(window.__t.hidden - window.__t.change) / 1000, (window.__t.first - window.__t.change) / 1000]);
    const label = await page.textContent('#timeline-label');
    const memory = await page.evaluate(() => window.__memory() / 1e6);
    const floor = (await decodeFloor(page, FILE)) / 1000;
    const ok = label === `Sweep ${2 * blocks} of ${2 * blocks} (newest)` && problems.length === 0;
    return { seconds, inPage, first, floor, ok, cpu, memory };
  } finally {
    sh(process.env.RESUME_CMD);
    await context.close();
  }
}

const rows = { A: [], B: [] };
try {
  for (let p = 0; p < pairs; p += 1) {
    for (const which of p % 2 === 0 ? ['A', 'B'] : ['B', 'A']) {
      const load = execSync('cat /proc/loadavg').toString().split(' ')[0];
      const r = await run(which);
      rows[which].push(r);
      console.log(`pair ${p + 1} ${which}: load ${r.seconds.toFixed(2)} s (in page ${r.inPage.toFixed(2)}, first batch shown at ${r.first.toFixed(3)}), floor ${r.floor.toFixed(2)} s, ratio ${(r.seconds / r.floor).toFixed(2)}x, page wasm ${r.memory.toFixed(0)} MB${r.ok ? '' : ' NOT ALL THERE'} (loadavg ${load})`);
      if (process.env.THREADS) console.log(`   CPU s ${r.cpu.reduce((n, [, v]) => n + v, 0).toFixed(2)}: ${r.cpu.filter(([, v]) => v >= 0.02).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(', ')}`);
      await new Promise((res) => setTimeout(res, 2000));
    }
  }
} finally {
  await browser.close();
  await servers.A.close();
  await servers.B.close();
  rmSync(FILE, { force: true });
}
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const n = s.length; return n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2; };
for (const which of ['A', 'B']) {
  const r = rows[which];
  const f = (k) => median(r.map((x) => x[k])).toFixed(2);
  const ratios = r.map((x) => x.seconds / x.floor);
  console.log(`${which} (${which === 'A' ? dirA : dirB}): load median ${f('seconds')} s [${Math.min(...r.map((x) => x.seconds)).toFixed(2)}-${Math.max(...r.map((x) => x.seconds)).toFixed(2)}] (in page ${f('inPage')}, first batch ${median(r.map((x) => x.first)).toFixed(3)} s), floor median ${f('floor')} s, ratios ${ratios.map((x) => x.toFixed(2)).join(' ')}, median ratio ${median(ratios).toFixed(2)}x`);
}
const mA = median(rows.A.map((x) => x.seconds)); const mB = median(rows.B.map((x) => x.seconds));
console.log(`B/A load: ${(mB / mA).toFixed(3)}`);
