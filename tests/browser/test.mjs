// The page of `softfold serve` in headless Chromium, as a user meets it (docs/serve.md): the
// target's preview and source, the form's checks, a design of P with its live progress, the
// result (legend, warnings, frames, Play), a reload, a failed design after it, Cancel, Escape and
// reload freeing the server, a picture of two shapes designed a chain each, the Simulate tab, and
// the page at phone width.
// Usage: node test.mjs URL [SCREENSHOT.png]   (the screenshot only when a path is given)
import { readFile } from 'node:fs/promises';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const [url, screenshot] = process.argv.slice(2);
const root = new URL('../..', import.meta.url).pathname;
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

const text = (page, selector) => page.textContent(selector);
const errorText = async (page) => (await page.isVisible('#error')) ? text(page, '#error') : '';

// Starts a design from the page as it is and waits until its progress says `stage`.
async function designUntil(page, stage) {
  await page.click('#design-button');
  await page.waitForFunction((s) => document.querySelector('#stage').textContent.startsWith(s), stage, { timeout: 120_000 });
}

// Seconds until the server takes a job again (a short fold answers 200, not 409).
async function secondsUntilFree(page) {
  return page.evaluate(async () => {
    const started = performance.now();
    const fold = { cells: [{ type: 'A', softness: 'mid' }, { type: 'B', softness: 'mid' }], sim: { fold_steps: 60 } };
    for (;;) {
      const r = await fetch('/api/simulations', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(fold) });
      if (r.status === 200) return (performance.now() - started) / 1000;
      if (r.status !== 409) throw new Error(`the probe fold was refused: ${r.status} ${await r.text()}`);
      if (performance.now() - started > 30_000) return Infinity;
      await new Promise((resolve) => setTimeout(resolve, 100));
    }
  });
}

// Opens the Search size fields if they are folded away.
async function openSearchSize(page) {
  if (!await page.evaluate(() => document.querySelector('#search-size').open)) await page.click('details summary');
}

async function download(page) {
  const [file] = await Promise.all([page.waitForEvent('download'), page.click('#download-design')]);
  return JSON.parse(await readFile(await file.path(), 'utf8'));
}

async function drawStroke(page, points) {
  const box = await page.locator('#canvas').boundingBox();
  const scale = box.width / 360;
  await page.mouse.move(box.x + points[0][0] * scale, box.y + points[0][1] * scale);
  await page.mouse.down();
  for (const [x, y] of points.slice(1)) await page.mouse.move(box.x + x * scale, box.y + y * scale);
  await page.mouse.up();
}

try {
  const page = browser.pages()[0] ?? await browser.newPage();
  page.on('pageerror', (e) => check('no script error on the page', false, e.message));
  const failures = [];
  page.on('response', (r) => { if (r.status() === 404 || r.status() >= 500) failures.push(`${r.status()} ${r.url()}`); });
  await page.goto(url);
  await page.waitForFunction(() => document.querySelectorAll('#builtin option').length > 0);

  // The preview: the target, its centreline and cells, before Design.
  await page.waitForSelector('#preview svg');
  const lPreview = await text(page, '#preview-text');
  check('the preview of L shows its cells before Design', /^L: \d+ cells along its centreline/.test(lPreview), lPreview);

  // A chosen file is the source, and its preview shows.
  await page.setInputFiles('#file', join(root, 'targets/arc.svg'));
  check('choosing a file selects the file source', await page.isChecked('input[name=source][value=file]'));
  await page.waitForFunction(() => document.querySelector('#preview-text').textContent.startsWith('arc.svg'));
  check('the preview is of the chosen file', (await text(page, '#preview-text')).startsWith('arc.svg'));
  await page.selectOption('#builtin', 'E');
  check('choosing a built-in selects it again', await page.isChecked('input[name=source][value=builtin]'));

  // A malformed upload is refused with the library's message.
  await page.setInputFiles('#file', { name: 'broken.svg', mimeType: 'image/svg+xml', buffer: Buffer.from('<svg><path d=') });
  await page.click('#design-button');
  await page.waitForSelector('#error:not([hidden])');
  const refused = await errorText(page);
  check('a malformed upload is refused on the page', refused.startsWith('broken.svg: not a valid SVG file'), refused);

  // The form's checks: the API's limits, the field named, even inside the collapsed Search size.
  await page.selectOption('#builtin', 'P');
  await page.click('details summary');
  await page.fill('#population', '1');
  await page.click('details summary');
  await page.click('#design-button');
  const population = await errorText(page);
  check('Population 1 is refused naming the field and the API limit', population.startsWith('Population: enter a whole number from 2 to'), population);
  check('the collapsed Search size opens on its error', await page.evaluate(() => document.querySelector('#search-size').open));
  check('the refused field has the focus', await page.evaluate(() => document.activeElement.id === 'population'));
  await page.fill('#population', '24');
  await page.fill('#generations', '');
  await page.click('#design-button');
  const generations = await errorText(page);
  check('an empty Generations is refused by name', generations.startsWith('Generations: enter a whole number from 0 to'), generations);
  await page.fill('#generations', '12');

  // Guidance: too thin a stroke for the cells allowed, and a drawn stroke's cells.
  await page.fill('#cells', '4');
  await page.dispatchEvent('#cells', 'change');
  await page.waitForFunction(() => document.querySelector('#preview-text').textContent.includes('needs about'));
  const thin = await text(page, '#preview-text');
  check('a stroke too thin for the cells says how much thicker and the page limit', /times thicker/.test(thin) && /at most 64/.test(thin), thin);
  await page.click('#design-button');
  await page.waitForFunction(() => !document.querySelector('#error').hidden && document.querySelector('#error').textContent.includes('Cells (most)'));
  const tooMany = await errorText(page);
  check('its design is refused with the remedy', /raise Cells \(most\) \(at most 64\)/.test(tooMany) && /thicker/.test(tooMany), tooMany);
  await page.fill('#cells', '16');
  await page.dispatchEvent('#cells', 'change');

  // A design of P: live progress, counts matching the fields, no silence over 8 s.
  await page.evaluate(() => {
    window.progressLog = [];
    // Every text the stage was given, not only the last of a batch: events that arrive in one
    // network chunk are shown in one task, and the observer runs once after it.
    new MutationObserver((records) => {
      const now = performance.now();
      for (const r of records) for (const n of r.addedNodes) window.progressLog.push([now, n.textContent]);
    }).observe(document.querySelector('#stage'), { childList: true });
  });
  const started = Date.now();
  await page.click('#design-button');
  await page.waitForFunction(() => document.querySelector('#stage').textContent.startsWith('screening'), null, { timeout: 120_000 });
  check('Cancel is offered during screening', await page.isVisible('#cancel'));
  await page.waitForSelector('#overlay svg', { timeout: 300_000 });
  console.log(`design of P: ${((Date.now() - started) / 1000).toFixed(1)} s`);
  const log = await page.evaluate(() => { window.progressLog.push([performance.now(), 'end']); return window.progressLog; });
  const gaps = log.slice(1).map(([t], i) => (t - log[i][0]) / 1000);
  check('no silence over 8 s in the design of P', Math.max(...gaps) < 8, `longest ${Math.max(...gaps).toFixed(1)} s over ${log.length} updates`);
  const searched = log.map(([, s]) => s).filter((s) => s.startsWith('search'));
  check('the search counts the Generations field at each magnet force', searched.some((s) => / generation 12 of 12;/.test(s)) && searched.every((s) => / of 12;/.test(s)), searched.at(-1));
  const folding = log.map(([, s]) => s).filter((s) => /^(screening|verification)/.test(s));
  const inside = folding.filter((s) => /: 0 of \d+ folds done, [1-9]\d* of about \d+ simulation steps; \d+ s/.test(s));
  check('screening and verification report steps inside their folds', inside.length > 0 && folding.some((s) => s.startsWith('verification')), folding.at(-1));

  check('no error is shown', await page.isHidden('#error'), await errorText(page));
  const design = await download(page);
  check('design.json is of target P', design.target.name === 'P', design.target.name);
  for (const key of ['hausdorff_pitch', 'iou', 'rmsd_pitch', 'entropy_bits']) {
    const shown = await text(page, `#scores tr[data-key=${key}] td.value`);
    const expected = design.verification[key].toFixed(3);
    check(`the page's ${key} is design.json's`, shown === expected, `${shown} vs ${expected}`);
  }
  const rows = await page.locator('#cells-table tbody tr').count();
  check('a table row per cell', rows === design.cells.length, `${rows} rows, ${design.cells.length} cells`);

  // Every mark of the overlay in the legend; warnings in plain words, marked on the picture.
  const legend = await page.$$eval('#legend li', (lis) => lis.map((li) => li.dataset.swatch));
  const overlay = await page.innerHTML('#overlay');
  const drawnMarks = { area: '#ffd699', line: '#2ca02c', circle: '#8000a0', cross: '#141414', ring: '#e6550d' };
  for (const [swatch, colour] of Object.entries(drawnMarks)) {
    const inPicture = swatch === 'cross' ? overlay.includes(`stroke="${colour}"`) : overlay.includes(colour);
    check(`the overlay's ${swatch} mark is in the legend`, !inPicture || legend.includes(swatch), legend.join(', '));
  }
  const warnings = await page.$$eval('#warnings li', (lis) => lis.map((li) => li.textContent));
  check('warnings speak no coordinates', warnings.every((w) => !/target's units|\(-?\d+\.\d, -?\d+\.\d\)/.test(w)), warnings.join(' | '));
  const met = design.verification.hausdorff_pitch <= design.parameters.hausdorff_tolerance_pitch && design.verification.iou >= design.parameters.iou_tolerance;
  check('a design that met the targets is not told it cannot be folded', !met || warnings.every((w) => !/cannot/.test(w)), warnings.join(' | '));
  const placed = await page.$$eval('#warnings li', (lis) => lis.map((li, i) => i + 1));
  const marked = await page.$$eval('#overlay .warning-mark', (gs) => gs.map((g) => Number(g.dataset.warning)));
  check('each mark on the overlay belongs to a warning', marked.every((m) => placed.includes(m)), `${marked}`);

  if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });

  // The fold's frames: in the target's frame (the last is the overlay's chain), Play and Pause.
  const frames = Number(await page.getAttribute('#design-slider', 'max'));
  check('the fold has frames', frames > 1);
  const firstCell = (html) => (html.match(/<polygon points="([^"]+)"/) || [])[1];
  check('the last frame shows the chain where the overlay does', firstCell(await page.innerHTML('#design-frame')) === firstCell(overlay));
  await page.click('#play');
  await page.waitForTimeout(700);
  const playing = Number(await page.inputValue('#design-slider'));
  check('Play runs the fold from its start', playing > 0 && playing < frames && (await text(page, '#play')) === 'Pause', `frame ${playing} of ${frames}`);
  await page.click('#play');
  const paused = await page.inputValue('#design-slider');
  await page.waitForTimeout(400);
  check('Pause stops it', (await page.inputValue('#design-slider')) === paused && (await text(page, '#play')) === 'Play');

  // A reload keeps the result; a failed design after it is labelled as not of its target.
  const title = await text(page, '#result-title');
  await page.reload();
  await page.waitForSelector('#overlay svg');
  check('a reload keeps the result', (await text(page, '#result-title')) === title, title);
  await page.selectOption('#builtin', 'L');
  await page.fill('#cells', '3');
  await page.click('#design-button');
  await page.waitForSelector('#stale:not([hidden])');
  const stale = await text(page, '#stale');
  check('after an error the earlier result says whose it is', stale.includes('earlier design of P') && stale.includes('not of L'), stale);

  // Cancel, Escape and reload free the server within 3 s, even in screening.
  await page.fill('#cells', '16');
  await openSearchSize(page);
  await page.fill('#population', '48');
  await page.fill('#generations', '40');
  await designUntil(page, 'screening');
  await page.click('#cancel');
  const afterCancel = await secondsUntilFree(page);
  check('Cancel in screening frees the server within 3 s', afterCancel < 3, `${afterCancel.toFixed(2)} s`);
  check('the page says it was cancelled', (await text(page, '#stage')) === 'cancelled' && await page.isVisible('#design-button:not([disabled])'));
  await designUntil(page, 'screening');
  await page.keyboard.press('Escape');
  const afterEscape = await secondsUntilFree(page);
  check('Escape cancels the design and frees the server within 3 s', afterEscape < 3, `${afterEscape.toFixed(2)} s`);
  await designUntil(page, 'screening');
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('#builtin option').length > 0);
  const afterReload = await secondsUntilFree(page);
  check('a reload in screening frees the server within 3 s', afterReload < 3, `${afterReload.toFixed(2)} s`);

  // A short drawn stroke: few cells, then its sequence on the Simulate tab.
  await page.fill('#cells', '6');
  await openSearchSize(page);
  await page.fill('#population', '12');
  await page.fill('#generations', '4');
  await page.selectOption('#forces', '1.5');
  await drawStroke(page, Array.from({ length: 21 }, (_, k) => [60 + 10 * k, 180 - 120 * Math.sin((k / 20) * Math.PI / 2)]));
  check('drawing selects the drawn source', await page.isChecked('input[name=source][value=draw]'));
  await page.waitForFunction(() => document.querySelector('#preview-text').textContent.startsWith('A drawn stroke has no width'));
  check('the preview tells how a drawing maps to cells', /spreads 3 to 6 cells/.test(await text(page, '#preview-text')), await text(page, '#preview-text'));
  await page.evaluate(() => { document.querySelector('#overlay').innerHTML = ''; });
  await page.click('#design-button');
  await page.waitForSelector('#overlay svg', { timeout: 300_000 });
  check('the drawn stroke is designed', await page.isHidden('#error'), await errorText(page));
  check('its target band is drawn', (await page.innerHTML('#overlay')).includes('stroke="#ffd699"'));
  const drawnDesign = await download(page);
  check('its design.json names the drawn stroke', drawnDesign.target.name === 'drawn stroke', drawnDesign.target.name);
  await page.click('#to-simulate');
  await page.click('#simulate-button');
  await page.waitForSelector('#sim-picture svg', { timeout: 120_000 });
  check('the sequence folds', await page.isHidden('#error'), await errorText(page));

  // A picture of two shapes: a chain each, said chain by chain in the progress; the assembly's
  // overlay and plan, its scores, a row per chain and per cell, and a chain's own sequence to fold.
  await page.click('.tab[data-tab=design]');
  const twoBars = Buffer.from(await page.evaluate(() => {
    const c = document.createElement('canvas');
    c.width = 160; c.height = 120;
    const g = c.getContext('2d');
    g.fillStyle = '#fff'; g.fillRect(0, 0, 160, 120);
    g.fillStyle = '#000'; g.fillRect(10, 10, 90, 20); g.fillRect(40, 80, 90, 20);
    return c.toDataURL('image/png').split(',')[1];
  }), 'base64');
  await page.fill('#cells', '8');
  await openSearchSize(page);
  await page.fill('#population', '8');
  await page.fill('#generations', '3');
  await page.setInputFiles('#file', { name: 'two.png', mimeType: 'image/png', buffer: twoBars });
  await page.waitForFunction(() => document.querySelector('#preview-text').textContent.startsWith('two.png: 2 shapes'));
  check('the preview of two shapes says a chain each', /a chain each/.test(await text(page, '#preview-text')), await text(page, '#preview-text'));
  await page.evaluate(() => {
    window.chainLog = [];
    new MutationObserver((records) => {
      for (const r of records) for (const n of r.addedNodes) window.chainLog.push(n.textContent);
    }).observe(document.querySelector('#stage'), { childList: true });
  });
  const startedTwo = Date.now();
  await page.click('#design-button');
  await page.waitForSelector('#plan-figure:not([hidden]) #plan svg', { timeout: 120_000 });
  console.log(`design of two shapes: ${((Date.now() - startedTwo) / 1000).toFixed(1)} s`);
  check('two shapes are designed', await page.isHidden('#error'), await errorText(page));
  const chainLog = await page.evaluate(() => window.chainLog);
  check('the progress says which chain', chainLog.some((s) => /^shape 2 of 2 \(two\.png#2\), chain 1 of 1 designed: verification/.test(s)), chainLog.at(-1));
  const assembly = await download(page);
  check('its design.json has two chains', assembly.chains && assembly.chains.length === 2, JSON.stringify(Object.keys(assembly)));
  for (const key of ['hausdorff_pitch', 'iou']) {
    const shownScore = await text(page, `#scores tr[data-key=${key}] td.value`);
    check(`the assembly's ${key} is design.json's`, shownScore === assembly.verification[key].toFixed(3), shownScore);
  }
  check('a row per chain', (await page.locator('#chains-table tbody tr').count()) === 2);
  const allCells = assembly.chains.reduce((n, c) => n + c.cells.length, 0);
  check('a row per cell of every chain', (await page.locator('#cells-table tbody tr').count()) === allCells, `${allCells} cells`);
  const chainFrames = Number(await page.getAttribute('#design-slider', 'max'));
  check('the plan shows beside the fold of both chains', await page.isVisible('#plan svg') && chainFrames > 1 && await page.isHidden('#download-seq'), `${chainFrames + 1} frames`);
  const chainColours = await page.$eval('#legend li[data-swatch=chains]', (li) => li.querySelectorAll('circle').length);
  check('the legend shows each chain\'s colour', chainColours === 2, `${chainColours}`);
  if (screenshot) await page.screenshot({ path: screenshot.replace(/\.png$/, '-chains.png'), fullPage: true });
  await page.click('#chains-table tbody tr:nth-child(2) button');
  const simulated = await page.locator('#sequence-table tbody tr').count();
  check('a chain\'s own sequence goes to Simulate', simulated === assembly.chains[1].cells.length, `${simulated} rows`);

  // The Simulate tab's checks name the cell as the page numbers it.
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('#sequence-table tbody tr').length > 0);
  await page.click('.tab[data-tab=simulate]');
  const softness = (row) => `#sequence-table tbody tr:nth-child(${row}) input`;
  await page.fill(softness(2), 'abc');
  await page.click('#simulate-button');
  const cellError = await errorText(page);
  check('a bad softness in row 2 is refused as cell 2', cellError.startsWith('cell 2: softness "abc"'), cellError);
  await page.fill(softness(2), '0,05');
  await page.fill('#magnet-force', '');
  await page.click('#simulate-button');
  const forceError = await errorText(page);
  check('an empty magnet force is refused, not folded at 0 N', forceError.startsWith('Magnet force (N): enter a number'), forceError);
  await page.fill('#magnet-force', '1.5');
  await page.click('#simulate-button');
  await page.waitForSelector('#sim-picture svg', { timeout: 120_000 });
  check('a decimal comma is a number', await page.isHidden('#error'), await errorText(page));
  const steps = await text(page, '#measurements tr[data-key=steps]');
  check('the starter sequence comes to rest', steps.includes('came to rest'), steps);

  // At phone width nothing scrolls sideways, before a result and with one.
  await page.setViewportSize({ width: 375, height: 800 });
  await page.click('.tab[data-tab=design]');
  const wide = () => page.evaluate(() => document.documentElement.scrollWidth);
  check('at 375 px the page is no wider than the screen', (await wide()) <= 375, `${await wide()} px`);
  const overlayBox = await page.locator('#overlay svg').boundingBox();
  check('at 375 px the overlay fits', overlayBox.x >= 0 && overlayBox.x + overlayBox.width <= 375, JSON.stringify(overlayBox));
  check('no request of the page failed (favicon included)', failures.length === 0, failures.join(', '));
} catch (err) {
  check('the browser test ran to its end', false, err.message);
} finally {
  await browser.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
