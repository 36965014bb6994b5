// End-to-end accessibility tests: axe-core (from node_modules, injected by the test — no CDN) finds
// no violation of WCAG 2.x A/AA or its best practices in the page's main states; every control is
// reached with Tab and shows a focus ring; the cluster count is announced politely; a system's
// reduced-motion setting is respected.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { start, openPage, tableRows } from './harness.mjs';

const AXE = readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');
const TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa', 'best-practice'];

let env;
before(async () => { env = await start(); });
after(async () => { await env?.close(); });

/** Runs axe on the page as it is; returns the violations (readable) and how many rules ran. */
async function audit(page) {
  // Evaluated through the DevTools protocol, so the page's CSP (no inline script) still holds.
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.evaluate(AXE);
  return page.evaluate(async (tags) => {
    const r = await window.axe.run(document, { runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'] });
    return {
      rules: r.passes.length + r.violations.length + r.incomplete.length + r.inapplicable.length,
      violations: r.violations.map((v) => `${v.id} (${v.impact}): ${v.help} — ${v.nodes.slice(0, 5).map((n) => n.target.join(' ')).join(', ')}`),
    };
  }, TAGS);
}

test('axe-core finds no violation in the main states of the page', async () => {
  const { page, context, problems } = await openPage(env, { query: '' });
  const states = {};
  const check = async (name) => {
    const r = await audit(page);
    states[name] = r.rules;
    assert.deepEqual(r.violations, [], `${name}: ${r.violations.join('\n')}`);
  };
  await check('first view (the simulated rig playing)');

  // Every folded panel open, so their controls are checked too.
  for (const s of ['.fusion summary', '#explain-panel summary', '.commands summary', '#decoder-settings summary']) await page.click(s);
  await page.check('#edit-scene');
  await page.click('#add-box');
  await check('the scene editor, every panel open');

  await page.setInputFiles('#open-file', [
    { name: 'walls.txt', mimeType: 'text/plain', buffer: Buffer.from('10,100\n11,100\n12,oops\n13,100\n80,60\n81,60\n82,60\n') },
    { name: 'other.txt', mimeType: 'text/plain', buffer: Buffer.from('40,80\n41,80\n') },
  ]);
  await page.waitForFunction(() => document.getElementById('source').textContent.includes('walls.txt'));
  await page.click('#bad-count');
  await page.selectOption('#compare-mode', 'params');
  await check('a loaded file, its bad lines listed, two maps compared');
  await page.selectOption('#compare-mode', 'off');

  await page.click('#help-button');
  await page.waitForSelector('#help:not([hidden])');
  await check('the help overlay');
  await page.keyboard.press('Escape');
  await page.waitForSelector('#help', { state: 'hidden' });

  await page.click('#projector');
  await page.waitForFunction(() => document.documentElement.classList.contains('projector'));
  await check('projector mode');
  await page.click('#projector');
  await page.setInputFiles('#open-file', { name: 'empty.txt', mimeType: 'text/plain', buffer: Buffer.from('') });
  await page.waitForSelector('#rig-message:not([hidden])');
  await check('an error message shown');
  console.log(`# axe: ${Object.keys(states).length} states, ${Math.max(...Object.values(states))} rules (${TAGS.join(', ')}), 0 violations`);
  assert.deepEqual(problems, []);
  await context.close();
});

test('every control is reached with Tab, shows a focus ring, and works from the keyboard', async () => {
  const { page, context } = await openPage(env);
  for (const s of ['.fusion summary', '#explain-panel summary', '.commands summary', '#decoder-settings summary']) await page.click(s);
  // The controls a pointer could use: visible and enabled.
  const controls = await page.evaluate(() => [...document.querySelectorAll('button, input, select, summary, textarea, a[href], [tabindex]')]
    .filter((e) => e.getClientRects().length > 0 && !e.disabled && e.tabIndex >= 0)
    .map((e) => e.id || `${e.tagName.toLowerCase()}:${e.textContent.trim().slice(0, 30)}`));
  await page.evaluate(() => document.activeElement?.blur());
  const reached = [];
  const rings = [];
  for (let k = 0; k < controls.length + 5; k += 1) {
    await page.keyboard.press('Tab');
    const f = await page.evaluate(() => {
      const e = document.activeElement;
      if (!e || e === document.body) return null;
      const s = getComputedStyle(e);
      return {
        name: e.id || `${e.tagName.toLowerCase()}:${e.textContent.trim().slice(0, 30)}`,
        ring: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2,
        outline: `${s.outlineStyle} ${s.outlineWidth} ${s.outlineColor}`,
      };
    });
    if (!f) continue;
    if (reached.includes(f.name)) break;
    reached.push(f.name);
    if (!f.ring) rings.push(`${f.name}: ${f.outline}`);
  }
  assert.deepEqual(controls.filter((c) => !reached.includes(c)), [], 'every control is in the Tab order');
  assert.deepEqual(rings, [], 'every focused control shows a ring of at least 2 px');
  console.log(`# keyboard: ${reached.length} controls reached with Tab, each with a focus ring`);

  // Operable: the help overlay opens with Enter and closes with Escape; a checkbox toggles
  // with Space; the threshold slider moves with the arrow keys.
  await page.focus('#help-button');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#help:not([hidden])');
  await page.keyboard.press('Escape');
  await page.waitForSelector('#help', { state: 'hidden' });
  await page.focus('#show-particles');
  await page.keyboard.press('Space');
  assert.equal(await page.isChecked('#show-particles'), false);
  await page.focus('#threshold');
  const t0 = Number(await page.inputValue('#threshold'));
  await page.keyboard.press('ArrowRight');
  assert.equal(Number(await page.inputValue('#threshold')), t0 + 0.5);
  // A Clusters row, the text alternative to the map, finds its cluster with Enter, as a click
  // does, and keeps the focus while the table is rewritten.
  await page.focus('#clusters-body tr[data-cluster="2"]');
  await page.keyboard.press('Enter');
  await page.waitForSelector('#clusters-body tr.highlight[data-cluster="2"]');
  assert.ok(await page.isVisible('#card'), 'the cluster card is shown');
  assert.equal(await page.evaluate(() => document.activeElement?.dataset.cluster), '2');
  await context.close();
});

test('the cluster count is announced politely, and reduced motion keeps the demo still', async () => {
  const { page, context } = await openPage(env);
  const announce = await page.$eval('#announce', (e) => ({ live: e.getAttribute('aria-live'), text: e.textContent }));
  assert.equal(announce.live, 'polite');
  assert.equal(announce.text, `${(await tableRows(page)).length} clusters found`);
  // The busy status line is not read out at every reading.
  assert.equal(await page.getAttribute('#status', 'aria-live'), 'off');
  await page.setInputFiles('#open-file', { name: 'one.txt', mimeType: 'text/plain', buffer: Buffer.from('10,100\n11,100\n12,100\n') });
  await page.waitForFunction(() => document.getElementById('announce').textContent === '1 cluster found');
  await context.close();

  const still = await openPage(env, { query: '', reducedMotion: 'reduce' });
  assert.equal(await still.page.textContent('#sim-pause'), 'Resume', 'the simulated rig starts paused');
  const r0 = await still.page.evaluate(() => window.sonarmap.rig_status().readings);
  await still.page.waitForTimeout(1000);
  assert.equal(await still.page.evaluate(() => window.sonarmap.rig_status().readings), r0, 'nothing moves');
  assert.ok((await tableRows(still.page)).length > 0, 'the first sweep is on the map');
  await still.page.click('#sim-pause');
  await still.page.waitForFunction((n) => window.sonarmap.rig_status().readings > n, r0);
  await still.context.close();
});
