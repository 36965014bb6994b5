// Renders www/favicon.svg into the web app manifest's PNG icons (www/icons/icon-192.png and
// icon-512.png) with Debian's Chromium. Run it after changing the favicon, and commit the PNGs:
//   node scripts/make-icons.mjs
import { readFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from '../tests/e2e/node_modules/playwright-core/index.mjs';

const www = join(dirname(fileURLToPath(import.meta.url)), '..', 'www');
const svg = readFileSync(join(www, 'favicon.svg'), 'utf8');
mkdirSync(join(www, 'icons'), { recursive: true });
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu'],
});
try {
  for (const size of [192, 512]) {
    const page = await browser.newPage({ viewport: { width: size, height: size } });
    // The icon fills the square; the favicon's rounded corners stay transparent.
    await page.setContent(`<body style="margin:0">${svg.replace('<svg ', `<svg width="${size}" height="${size}" `)}</body>`);
    await page.screenshot({ path: join(www, 'icons', `icon-${size}.png`), omitBackground: true });
    await page.close();
  }
} finally {
  await browser.close();
}
