// End-to-end tests of the simulated rig: the live default view, the scene editor, the ground
// truth panel and the paper's trade-off on the two-close scene.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { start, openPage, tableRows, canvasSummary, ARTIFACTS } from './harness.mjs';

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

const truthRows = (page) => page.$$eval('#truth-body tr', (trs) => trs.map((tr) => [...tr.cells].map((td) => td.textContent)));

test('on first open the simulated rig runs: the map moves and the truth is shown (how soon is printed)', async () => {
  const t0 = Date.now();
  const { page, context, problems, requests } = await openPage(env, { query: '' });
  assert.match(await page.textContent('#source'), /simulated rig · demo/);
  assert.ok((await tableRows(page)).length >= 3, 'the first sweep is clustered at once');
  const first = await canvasSummary(page);
  await page.waitForFunction((h) => {
    const c = document.getElementById('map');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let hash = 0;
    for (let i = 0; i < d.length; i += 4) hash = (hash * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
    return hash !== h;
  }, first.hash, { timeout: 15000, polling: 100 });
  console.log(`# first moving map ${Date.now() - t0} ms after navigation (page load included)`);
  assert.equal(await page.inputValue('#scene-preset'), 'demo');
  assert.ok(await page.isVisible('#truth-panel'));
  const truth = await truthRows(page);
  assert.ok(truth.length >= 4, JSON.stringify(truth));
  // Found, or split (a spurious near echo can cut an arc in two: the sweep method's weakness).
  assert.ok(truth.filter((r) => /found|split/.test(r[1])).length >= 3, JSON.stringify(truth));
  assert.match(await page.textContent('#truth-summary'), /objects · .* merged cluster.* · mean error: mean [\d.]+ cm, arc [\d.]+ cm/);
  // The truth can be hidden.
  await page.click('#sim-pause');
  const shown = await canvasSummary(page);
  await page.uncheck('#show-truth');
  assert.ok((await canvasSummary(page)).ink < shown.ink);
  await page.screenshot({ path: `${ARTIFACTS}/simulated.png` });
  assert.ok(requests.every((u) => u.startsWith(env.url)), 'only the page\'s own files');
  assert.deepEqual(problems, []);
  await context.close();
});

test('the paper\'s trade-off on two-close: 10 cm keeps two cans apart, 20 cm merges them', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  await page.selectOption('#scene-preset', 'two-close');
  await page.click('#sim-pause');
  await page.waitForTimeout(200);
  const summary = () => page.textContent('#truth-summary');
  assert.match(await summary(), /^2 objects · 0 merged clusters/);
  assert.ok((await truthRows(page)).every((r) => /found|split/.test(r[1])), JSON.stringify(await truthRows(page)));
  await page.fill('#threshold-number', '20');
  await page.dispatchEvent('#threshold-number', 'input');
  assert.match(await summary(), /^2 objects · 1 merged cluster /);
  const fates = (await truthRows(page)).map((r) => r[1]);
  assert.ok(fates.includes('merged') && fates.some((f) => /found|split/.test(f)), JSON.stringify(fates));
  assert.deepEqual(problems, []);
  await context.close();
});

test('the scene editor adds and drags an object, and the clusters follow; scenes save and share', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  await page.selectOption('#scene-preset', 'empty-room');
  const objects = async () => (await truthRows(page)).length;
  await page.click('#add-can');
  await page.click('#sim-pause');
  assert.equal(await objects(), 1, 'one object to find in the room');
  assert.deepEqual((await truthRows(page)).map((r) => r[1]), ['found']);
  // Where is it? The first can goes at 70 cm, bearing 60°.
  const can = [70 * Math.cos(Math.PI / 3), 70 * Math.sin(Math.PI / 3)];
  const near = (rows, [x, y]) => rows.some((r) => Math.hypot(Number(r[2]) - x, Number(r[3]) - y) < 8);
  assert.ok(near(await tableRows(page), can), `a cluster at the can: ${JSON.stringify(await tableRows(page))}`);

  // Drag it 40 cm to the left.
  await page.check('#edit-scene');
  await page.locator('#map').scrollIntoViewIfNeeded();
  const box = await page.locator('#map').boundingBox();
  const [x0, y0] = await page.evaluate(([x, y]) => window.sonarmap.css_px_of(x, y), can);
  const [x1] = await page.evaluate(([x, y]) => window.sonarmap.css_px_of(x - 40, y), can);
  await page.mouse.move(box.x + x0, box.y + y0);
  await page.mouse.down();
  await page.mouse.move(box.x + x1, box.y + y0, { steps: 8 });
  await page.mouse.up();
  await page.click('#sim-pause'); // the drag restarted the rig: pause it again
  const moved = [can[0] - 40, can[1]];
  const rows = await tableRows(page);
  assert.ok(near(rows, moved) && !near(rows, can), `the cluster followed the can: ${JSON.stringify(rows)}`);
  assert.match(await page.textContent('#source'), /custom scene/);

  // Bigger, then delete.
  await page.click('#scene-bigger');
  await page.click('#scene-delete');
  // The truth panel is rewritten with the map, at the next animation frame.
  await page.waitForFunction(() => document.querySelectorAll('#truth-body tr').length === 0, null, { timeout: 2000 })
    .catch(() => {});
  assert.equal(await objects(), 0);

  // Save and share: the scene travels as JSON.
  await page.click('#add-person');
  const download = page.waitForEvent('download');
  await page.click('#scene-save');
  const file = await download;
  const scene = JSON.parse(await (await file.createReadStream()).toArray().then((c) => Buffer.concat(c).toString()));
  assert.equal(scene.objects.filter((o) => o.kind === 'round' && o.radius === 20).length, 1);
  const link = await page.evaluate(() => window.sonarmap.share_link());
  assert.match(link, /scene=%7B/);
  const other = await openPage(env, { query: link.slice(link.indexOf('?')) });
  // A link's scene starts once the objects worker has read its JSON (the parser is in the
  // worker's module, not the page's): the demo sweep is on show until then.
  await other.page.waitForFunction(() => /custom scene/.test(document.getElementById('source').textContent));
  assert.equal((await truthRows(other.page)).length, 1);
  await other.context.close();

  // A broken scene file says what is wrong.
  await page.setInputFiles('#scene-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"objects":[{"kind":"round","centre":[0,50],"radius":-2}]}') });
  await page.waitForSelector('#scene-message:not([hidden])');
  assert.match(await page.textContent('#scene-message'), /objects\[0\] \(round\): `radius` must be greater than 0/);
  assert.deepEqual(problems, []);
  await context.close();
});

test('two scene files loaded back to back: the later one runs (the objects worker reads both, in order)', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  const scene = (name, x) => JSON.stringify({ name, objects: [{ kind: 'round', centre: [x, 100], radius: 5 }] });
  // Every scene the status line names from now on (the demo first).
  await page.evaluate(() => {
    const source = document.getElementById('source');
    const named = () => (source.textContent.match(/simulated rig · (\w+)/) || [])[1];
    window.__scenes = [named()];
    new MutationObserver(() => {
      const name = named();
      if (name && window.__scenes.at(-1) !== name) window.__scenes.push(name);
    }).observe(source, { subtree: true, childList: true, characterData: true });
  });
  // What goes to the objects worker and back: scenes posted (strings), scenes answered.
  await page.evaluate(() => {
    window.__wire = [];
    const post = Worker.prototype.postMessage;
    Worker.prototype.postMessage = function (data, ...rest) {
      if (!this.__watched) {
        this.__watched = true;
        this.addEventListener('message', (e) => { if (e.data && ('scene' in e.data || 'sceneError' in e.data)) window.__wire.push('answer'); });
      }
      if (typeof data === 'string') window.__wire.push('post');
      return post.call(this, data, ...rest);
    };
  });
  // Both change events in one task: the second file is read before the worker answers the first.
  await page.evaluate(([a, b]) => {
    const input = document.getElementById('scene-file');
    for (const [name, text] of [['first', a], ['second', b]]) {
      const files = new DataTransfer();
      files.items.add(new File([text], `${name}.json`, { type: 'application/json' }));
      input.files = files.files;
      input.dispatchEvent(new Event('change'));
    }
  }, [scene('first', -50), scene('second', 50)]);
  // A third read is answered after both.
  await page.waitForFunction(() => window.__scenes.length > 1);
  await page.setInputFiles('#scene-file', { name: 'third.json', mimeType: 'application/json', buffer: Buffer.from(scene('third', 0)) });
  await page.waitForFunction(() => window.__scenes.at(-1) === 'third');
  assert.deepEqual((await page.evaluate(() => window.__wire)).slice(0, 2), ['post', 'post'], 'both were asked for before an answer came');
  assert.deepEqual(await page.evaluate(() => window.__scenes), ['demo', 'second', 'third'], 'the first file\'s late answer is dropped');
  assert.deepEqual(problems, []);
  await context.close();
});
