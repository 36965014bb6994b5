// End-to-end tests of the page's exports, and of page/CLI agreement on the same log.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { spawnSync } from 'node:child_process';
import { start, openPage, tableRows, ARTIFACTS } from './harness.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const ROOT = join(here, '..', '..');
const CLI = join(ROOT, 'target', 'debug', 'sonarmap');

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

async function save(page, button) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(button)]);
  const path = join(ARTIFACTS, download.suggestedFilename());
  await download.saveAs(path);
  return { path, name: download.suggestedFilename(), bytes: readFileSync(path) };
}

test('every export opens and matches the table', async () => {
  const { page, context, problems } = await openPage(env, { acceptDownloads: true });
  const rows = await tableRows(page);

  const csv = await save(page, '#export-csv');
  assert.equal(csv.name, 'built-in-demo-sweep-clusters.csv');
  const lines = csv.bytes.toString().trim().split('\n');
  // The header first (issue 17: the `#` provenance line that came first was read as the header
  // by pandas and csv.DictReader); the provenance is in the JSON export (newuser.test.mjs reads
  // every CSV export with Python's csv module).
  assert.equal(lines[0], 'sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm');
  assert.deepEqual(lines.slice(1).map((l) => l.split(',')[6]), rows.map((r) => r[6]));

  const json = JSON.parse((await save(page, '#export-json')).bytes.toString());
  assert.equal(json.source, 'built-in demo sweep');
  assert.equal(json.parameters.threshold_cm, 10);
  assert.equal(json.parameters.min_weight, 1);
  assert.equal(json.parameters.method, 'sweep');
  assert.match(json.generator, /^sonarmap /);
  assert.deepEqual(json.clusters.map((c) => c.x_cm.toFixed(1)), rows.map((r) => r[2]));

  const particles = (await save(page, '#export-particles')).bytes.toString().trim().split('\n');
  const status = await page.getByRole('status').textContent();
  assert.equal(particles.length - 1, Number(status.match(/^(\d+) particles/)[1]));
  assert.equal(particles[0], 'sweep,particle,x_cm,y_cm,range_cm,bearing_deg,line,vantage,cluster,shown');

  await page.selectOption('#export-size', '2400x1800');
  const png = await save(page, '#export-png');
  assert.deepEqual([...png.bytes.subarray(1, 4)].map((b) => String.fromCharCode(b)).join(''), 'PNG');
  assert.equal(png.bytes.readUInt32BE(16), 2400);
  assert.equal(png.bytes.readUInt32BE(20), 1800);
  // Decoded by the browser: it shows the orange centroid of cluster 1.
  const orange = await page.evaluate(async (b64) => {
    const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
    const bmp = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const ctx = c.getContext('2d');
    ctx.drawImage(bmp, 0, 0);
    const d = ctx.getImageData(0, 0, bmp.width, bmp.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] === 0xe6 && d[i + 1] === 0x9f && d[i + 2] === 0x00) n += 1;
    return n;
  }, png.bytes.toString('base64'));
  assert.ok(orange > 100, `orange centroid pixels: ${orange}`);

  const svg = (await save(page, '#export-svg')).bytes.toString();
  const parsed = await page.evaluate((text) => {
    const doc = new DOMParser().parseFromString(text, 'image/svg+xml');
    return {
      error: doc.querySelector('parsererror') !== null,
      width: doc.documentElement.getAttribute('width'),
      texts: [...doc.querySelectorAll('text')].map((t) => t.textContent),
      desc: doc.querySelector('desc')?.textContent,
    };
  }, svg);
  assert.equal(parsed.error, false);
  assert.equal(parsed.width, '2400');
  for (const r of rows) assert.ok(parsed.texts.includes(r[6]), `weight ${r[6]} written as text`);
  assert.ok(parsed.texts.includes('90°'));
  assert.match(parsed.desc, /threshold 10 cm/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('the page and the CLI give the same clusters for the same log, to 1e-6 cm', { skip: !existsSync(CLI) && 'build the CLI first' }, async () => {
  const file = join(ROOT, 'tests', 'fixtures', 'there-and-back', 'input.txt');
  const { page, context } = await openPage(env);
  await page.setInputFiles('#open-file', file);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('input.txt'));
  for (const [method, threshold] of [['sweep', '10'], ['linkage', '3'], ['linkage', '40']]) {
    await page.selectOption('#method', method);
    await page.fill('#threshold-number', threshold);
    await page.selectOption('#persistence', 'all');
    const ours = await page.evaluate(() => window.sonarmap.clusters());
    const out = spawnSync(CLI, ['analyze', file, '--json', '--method', method, '--threshold', threshold], { encoding: 'utf8' });
    assert.equal(out.status, 0, out.stderr);
    const theirs = JSON.parse(out.stdout).clusters;
    assert.equal(ours.length, theirs.length, `${method} ${threshold}`);
    ours.forEach((c, k) => {
      const t = theirs[k];
      assert.equal(c.sweep, t.sweep);
      assert.equal(c.cluster, t.cluster);
      assert.equal(c.weight, t.weight);
      for (const f of ['x_cm', 'y_cm', 'range_cm', 'spread_cm']) assert.ok(Math.abs(c[f] - t[f]) <= 1e-6, `${f}: ${c[f]} vs ${t[f]}`);
    });
  }
  await context.close();
});
