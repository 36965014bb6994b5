// The 100 MB load's floor alone (`decodeFloor`: the same bytes decoded by the same decoder in a
// worker) for two checkouts with www/pkg built, alternating: the wall time each reports and the
// browser's CPU seconds over it. Usage: node scripts/floor-ab.mjs DIR_A DIR_B [PAIRS]
import { readdirSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
const [dirA, dirB, n] = process.argv.slice(2);
const require = createRequire(new URL('../tests/e2e/package.json', import.meta.url));
const { chromium } = require('playwright-core');
const { serve } = await import('./serve.mjs');
const { writeLargeLog } = await import('../tests/e2e/large-log.mjs');
const { chooseFloorFile, timeFloor } = await import('../tests/e2e/harness.mjs');
const FILE = join(tmpdir(), 'sonarmap-floor-ab.txt');
writeLargeLog(FILE);
const servers = { A: await serve(join(dirA, 'www'), 0), B: await serve(join(dirB, 'www'), 0) };
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'] });
const res = { A: [], B: [] }; const cpu = { A: [], B: [] };
function workerCpu() {
  // Every chromium process's CPU (a process's count keeps its ended threads': the floor's worker).
  let total = 0;
  for (const d of readdirSync('/proc')) {
    if (!/^\d+$/.test(d)) continue;
    try { const st = readFileSync(`/proc/${d}/stat`, 'utf8'); const name = st.slice(st.indexOf('(') + 1, st.lastIndexOf(')')); if (!name.startsWith('chrom')) continue; const f = st.slice(st.lastIndexOf(')') + 2).split(' '); total += (Number(f[11]) + Number(f[12])) / 100; } catch {}
  }
  return total;
}
for (let i = 0; i < Number(n || 6); i++) {
  for (const w of i % 2 ? ['B', 'A'] : ['A', 'B']) {
    const page = await browser.newPage();
    await page.goto(`${servers[w].url}bench.html`);
    await chooseFloorFile(page, FILE);
    const c0 = workerCpu();
    const floor = await timeFloor(page);
    res[w].push(floor / 1000); cpu[w].push(workerCpu() - c0);
    await page.close();
  }
}
const med = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];
console.log('A', res.A.map((x) => x.toFixed(2)).join(' '), 'median', med(res.A).toFixed(3));
console.log('B', res.B.map((x) => x.toFixed(2)).join(' '), 'median', med(res.B).toFixed(3));
console.log('B/A', (med(res.B) / med(res.A)).toFixed(3));
console.log('CPU A', cpu.A.map((x) => x.toFixed(2)).join(' '), 'median', med(cpu.A).toFixed(3));
console.log('CPU B', cpu.B.map((x) => x.toFixed(2)).join(' '), 'median', med(cpu.B).toFixed(3), 'B/A', (med(cpu.B) / med(cpu.A)).toFixed(3));
await browser.close(); await servers.A.close(); await servers.B.close();
