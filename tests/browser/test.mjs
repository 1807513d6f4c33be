// The page of `softfold serve` in headless Chromium: design L, check the overlay and that the
// scores shown are design.json's, design a drawn stroke, and save a screenshot.
// Usage: node test.mjs URL SCREENSHOT.png
import { readFile } from 'node:fs/promises';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const [url, screenshot] = process.argv.slice(2);
let passed = 0;
let failed = 0;
function check(name, ok, detail = '') {
  if (ok) passed += 1; else failed += 1;
  console.log(`${ok ? 'ok' : 'FAILED'}: ${name}${detail ? ` (${detail})` : ''}`);
}

const profile = mkdtempSync(join(tmpdir(), 'softfold-chromium-'));
const browser = await chromium.launchPersistentContext(profile, {
  executablePath: '/usr/bin/chromium',
  headless: true,
  acceptDownloads: true,
  viewport: { width: 1280, height: 1500 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
    '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  const page = browser.pages()[0] ?? await browser.newPage();
  page.on('pageerror', (e) => check(`no script error on the page`, false, e.message));
  await page.goto(url);
  await page.waitForFunction(() => document.querySelectorAll('#builtin option').length > 0);

  // A malformed upload is refused with the library's message on the page.
  await page.setInputFiles('#file', { name: 'broken.svg', mimeType: 'image/svg+xml', buffer: Buffer.from('<svg><path d=') });
  await page.check('input[name=source][value=file]');
  await page.click('#design-button');
  await page.waitForSelector('#error:not([hidden])');
  const refused = await page.textContent('#error');
  check('a malformed upload is refused on the page', refused.startsWith('broken.svg: not a valid SVG file'), refused);
  await page.setInputFiles('#file', []);
  await page.check('input[name=source][value=builtin]');

  // Design L with a smaller search than the default, to keep CI short.
  await page.selectOption('#builtin', 'L');
  await page.click('details summary');
  await page.fill('#population', '24');
  await page.fill('#generations', '12');
  let started = Date.now();
  await page.click('#design-button');
  await page.waitForSelector('#overlay svg', { timeout: 300_000 });
  console.log(`design of L: ${((Date.now() - started) / 1000).toFixed(1)} s`);
  check('the overlay is shown', await page.isVisible('#overlay svg'));
  check('no error is shown', await page.isHidden('#error'));
  check('the fold has frames', Number(await page.getAttribute('#design-slider', 'max')) > 1);

  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#download-design')]);
  const design = JSON.parse(await readFile(await download.path(), 'utf8'));
  check('design.json is of target L', design.target.name === 'L', design.target.name);
  for (const key of ['hausdorff_pitch', 'iou', 'rmsd_pitch', 'entropy_bits']) {
    const shown = await page.textContent(`#scores tr[data-key=${key}] td.value`);
    const expected = design.verification[key].toFixed(3);
    check(`the page's ${key} is design.json's`, shown === expected, `${shown} vs ${expected}`);
  }
  const rows = await page.locator('#cells-table tbody tr').count();
  check('a table row per cell', rows === design.cells.length, `${rows} rows, ${design.cells.length} cells`);
  await page.screenshot({ path: screenshot, fullPage: true });

  // A short stroke, few cells.
  await page.fill('#cells', '6');
  await page.fill('#population', '12');
  await page.fill('#generations', '4');
  await page.selectOption('#forces', '1.5');
  const box = await page.locator('#canvas').boundingBox();
  await page.mouse.move(box.x + 60, box.y + 180);
  await page.mouse.down();
  for (let k = 1; k <= 20; k += 1) {
    const t = k / 20;
    await page.mouse.move(box.x + 60 + 200 * t, box.y + 180 - 120 * Math.sin(t * Math.PI / 2));
  }
  await page.mouse.up();
  check('drawing selects the drawn source', await page.isChecked('input[name=source][value=draw]'));
  await page.evaluate(() => { document.querySelector('#overlay').innerHTML = ''; });
  started = Date.now();
  await page.click('#design-button');
  await page.waitForSelector('#overlay svg', { timeout: 300_000 });
  console.log(`design of the drawn stroke: ${((Date.now() - started) / 1000).toFixed(1)} s`);
  check('the drawn stroke is designed', await page.isHidden('#error'));
  const [seqDownload] = await Promise.all([page.waitForEvent('download'), page.click('#download-design')]);
  const drawnDesign = JSON.parse(await readFile(await seqDownload.path(), 'utf8'));
  check('its design.json names the drawn stroke', drawnDesign.target.name === 'drawn stroke', drawnDesign.target.name);

  // Its sequence folds on the Simulate tab.
  await page.click('#to-simulate');
  await page.click('#simulate-button');
  await page.waitForSelector('#sim-picture svg', { timeout: 120_000 });
  check('the sequence folds', await page.isHidden('#error'));
} catch (err) {
  check('the browser test ran to its end', false, err.message);
} finally {
  await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
