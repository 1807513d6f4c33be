'use strict';
// The page of `softfold serve`: every request is the JSON API of docs/serve.md.

const $ = (id) => document.getElementById(id);
let drawn = [];          // the stroke on the canvas, canvas px
let designing = null;    // the AbortController of the running design
let simSettings = {};    // `sim` of the sequence being edited (a design's, to fold it as verified)
let limits = null;       // GET /api/limits
let defaults = null;     // GET /api/defaults
let shown = null;        // the design on screen: { result, at }

function showError(message) {
  $('error').textContent = message;
  $('error').hidden = false;
}
function clearError() {
  $('error').hidden = true;
  document.querySelectorAll('[aria-invalid=true]').forEach((el) => el.removeAttribute('aria-invalid'));
}

// A field the page refuses: the message names it as the page labels it.
class FieldError extends Error {
  constructor(field, message) { super(message); this.field = field; }
}
function refuse(error) {
  showError(error.message);
  if (error.field) {
    const details = error.field.closest('details');
    if (details) details.open = true;
    error.field.setAttribute('aria-invalid', 'true');
    error.field.focus();
  }
}

// An answer that is not 2xx carries {"error": "..."}; say that, or the status.
async function failure(response) {
  try { return (await response.json()).error; } catch { return `${response.status} ${response.statusText}`; }
}

function fmt(x, digits = 3) { return typeof x === 'number' ? x.toFixed(digits) : String(x); }
const clock = (t) => new Date(t).toLocaleTimeString();

function downloadLink(a, value) {
  if (a.href.startsWith('blob:')) URL.revokeObjectURL(a.href);
  a.href = URL.createObjectURL(new Blob([JSON.stringify(value, null, 2) + '\n'], { type: 'application/json' }));
}

// A slider over SVG frames, with Play and Pause if `play` is given.
function frames(slider, view, label, svgs, play) {
  slider.max = String(Math.max(svgs.length - 1, 0));
  const show = () => { view.innerHTML = svgs[slider.value] || ''; label.textContent = `${Number(slider.value) + 1} / ${svgs.length}`; };
  let timer = null;
  const pause = () => { clearInterval(timer); timer = null; if (play) play.textContent = 'Play'; };
  slider.oninput = () => { pause(); show(); };
  if (play) {
    play.textContent = 'Play';
    play.onclick = () => {
      if (timer) return pause();
      if (slider.value === slider.max) slider.value = '0';
      play.textContent = 'Pause';
      timer = setInterval(() => {
        if (slider.value === slider.max) return pause();
        slider.value = String(Number(slider.value) + 1);
        show();
      }, 120);
    };
  }
  slider.value = slider.max;
  show();
}

function row(tbody, cells, classes = [], labels = []) {
  const tr = tbody.insertRow();
  cells.forEach((c, i) => {
    const td = tr.insertCell();
    td.textContent = c;
    if (classes[i]) td.className = classes[i];
    if (labels[i]) td.dataset.label = labels[i];
  });
  return tr;
}

// ---- tabs ----
document.querySelectorAll('.tab').forEach((tab) => tab.addEventListener('click', () => {
  document.querySelectorAll('.tab').forEach((t) => t.classList.toggle('active', t === tab));
  document.querySelectorAll('.panel').forEach((p) => { p.hidden = p.id !== tab.dataset.tab; });
}));

// ---- the form's choices, from the server ----
async function init() {
  const get = (path) => fetch(path).then((r) => r.json());
  const [targets, d, l] = await Promise.all([get('/api/targets'), get('/api/defaults'), get('/api/limits')]);
  defaults = d;
  limits = l;
  for (const t of targets) {
    const option = new Option(t.name, t.name);
    option.title = t.description;
    $('builtin').add(option);
  }
  $('builtin').value = 'L';
  $('cells').value = defaults.max_cells;
  $('seed').value = defaults.seed;
  $('population').value = defaults.population;
  $('generations').value = defaults.generations;
  // The design's own simulation settings: folded until the chain has come to rest.
  setSequence({ cells: ['A', 'A', 'A', 'B', 'B', 'B'].map((type) => ({ type, softness: 'mid' })), magnet_force_n: 1.5, sim: defaults.sim });
  schedulePreview();
  const saved = await loadDesign();
  if (saved && !shown) {
    showDesign(saved.result, saved.at);
    $('restored').textContent = `Restored from your last visit (designed at ${clock(saved.at)}).`;
    $('restored').hidden = false;
  }
}

// ---- the target: whatever the user touched last ----
function setSource(value) {
  document.querySelector(`input[name=source][value=${value}]`).checked = true;
  schedulePreview();
}
$('builtin').addEventListener('change', () => setSource('builtin'));
$('builtin').addEventListener('click', () => setSource('builtin'));
$('file').addEventListener('change', () => setSource('file'));
document.querySelectorAll('input[name=source]').forEach((r) => r.addEventListener('change', schedulePreview));
$('cells').addEventListener('change', schedulePreview);

const canvas = $('canvas');
const ctx = canvas.getContext('2d');
function redraw() {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.lineWidth = 3; ctx.lineCap = 'round'; ctx.strokeStyle = '#2c7';
  ctx.beginPath();
  drawn.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
  ctx.stroke();
}
function canvasPoint(e) {
  const r = canvas.getBoundingClientRect();
  return [(e.clientX - r.left) * canvas.width / r.width, (e.clientY - r.top) * canvas.height / r.height];
}
canvas.addEventListener('pointerdown', (e) => {
  canvas.setPointerCapture(e.pointerId);
  drawn = [canvasPoint(e)];
  document.querySelector('input[name=source][value=draw]').checked = true;
  redraw();
});
canvas.addEventListener('pointermove', (e) => {
  if (!canvas.hasPointerCapture(e.pointerId)) return;
  const p = canvasPoint(e);
  const last = drawn[drawn.length - 1];
  // Points closer than a few px add nothing to the shape but length to the request.
  if (Math.hypot(p[0] - last[0], p[1] - last[1]) >= 4) { drawn.push(p); redraw(); }
});
canvas.addEventListener('pointerup', (e) => { canvas.releasePointerCapture(e.pointerId); setSource('draw'); });
$('clear').addEventListener('click', () => { drawn = []; redraw(); schedulePreview(); });

function readFile(file) {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(reader.result.slice(reader.result.indexOf(',') + 1));
    reader.onerror = () => reject(new Error(`cannot read ${file.name}`));
    reader.readAsDataURL(file);
  });
}

const sourceOfForm = () => document.querySelector('input[name=source]:checked').value;

async function targetOfForm() {
  const source = sourceOfForm();
  if (source === 'builtin') return { builtin: $('builtin').value };
  if (source === 'file') {
    const file = $('file').files[0];
    if (!file) throw new FieldError($('file'), 'File: choose a target file first');
    return { file: { name: file.name, base64: await readFile(file) } };
  }
  if (drawn.length < 2) throw new FieldError(canvas, 'Draw a stroke: draw it on the canvas first');
  // Canvas y runs down; targets are y up.
  return { polyline: { points: drawn.map(([x, y]) => [x, -y]), closed: false } };
}

// ---- the preview: the target as the design will see it ----
let previewTimer = null;
let previewCount = 0;
function schedulePreview() {
  clearTimeout(previewTimer);
  previewTimer = setTimeout(preview, 250);
}
async function preview() {
  const count = ++previewCount;
  const text = $('preview-text');
  let target;
  try { target = await targetOfForm(); } catch (err) {
    $('preview').innerHTML = '';
    text.textContent = err.message;
    return;
  }
  const cells = Number.parseInt($('cells').value, 10);
  const parameters = Number.isInteger(cells) ? { max_cells: cells } : {};
  text.textContent = 'reading the target…';
  const response = await fetch('/api/previews', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ target, parameters }) });
  if (count !== previewCount) return;
  if (!response.ok) {
    $('preview').innerHTML = '';
    text.textContent = await failure(response);
    return;
  }
  const p = await response.json();
  $('preview').innerHTML = p.svg;
  text.textContent = previewWords(p);
  text.dataset.cells = p.cells;
}
function previewWords(p) {
  const most = limits ? limits.design.max_cells.max : 64;
  if (p.stroke_width == null) {
    return `A drawn stroke has no width: the design spreads ${p.tried[0]} to ${p.tried[1]} cells (Cells (most)) along it, `
      + `whatever its size; drawn here are ${p.cells} cells, about ${Math.round(p.pitch)} px apart on the canvas.`;
  }
  const width = `stroke width ${fmt(p.stroke_width, 1)} units`;
  if (p.shapes > 1) {
    const tried = p.tried ? `; one chain each, the design tries ${p.tried[0]} to ${p.tried[1]} cells in all` : '; a shape needs more cells than Cells (most): Chains (most) may cut it';
    return `${p.name}: ${p.shapes} shapes, a chain each at least (Chains (most) allows more); ${p.cells} cells along their centrelines (green), one per ${width}${tried}.`;
  }
  if (p.tried) {
    return `${p.name}: ${p.cells} cells along its centreline (green), one per ${width}; the design tries ${p.tried[0]} to ${p.tried[1]} cells.`;
  }
  return `${p.name} needs about ${p.cells} cells at its ${width}, more than Cells (most) = ${p.max_cells}. `
    + `Raise Cells (most) (at most ${most}) or make the stroke about ${(Math.ceil((10 * p.cells) / p.max_cells) / 10).toFixed(1)} times thicker `
    + '(a larger stroke-width in an SVG, bolder lines in a PNG).';
}

// ---- the design's parameters, checked with the API's limits ----
function integerField(id, range) {
  const field = $(id);
  const text = field.value.trim();
  const name = field.dataset.label;
  const n = Number(text);
  if (!/^\d+$/.test(text) || n < range.min || n > range.max) {
    throw new FieldError(field, `${name}: enter a whole number from ${range.min} to ${range.max}${text === '' ? '' : `, not "${text}"`}`);
  }
  return n;
}

function parametersOfForm() {
  const l = limits.design;
  return {
    max_cells: integerField('cells', l.max_cells),
    softness: $('softness').value,
    // The default leaves the forces to the server: 0.5 and 1.5 N, and 3 N where they fall short.
    magnet_forces_n: $('forces').value === '' ? undefined : $('forces').value.split(',').map(Number),
    seed: integerField('seed', l.seed),
    population: integerField('population', l.population),
    generations: integerField('generations', l.generations),
  };
}
const chainsOfForm = () => integerField('chains', limits.design.chains);

// Server-sent events from a fetch body (EventSource cannot POST).
async function readEvents(response, onEvent) {
  const reader = response.body.getReader();
  const decoder = new TextDecoder();
  let buffer = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buffer += decoder.decode(value, { stream: true });
    let end;
    while ((end = buffer.indexOf('\n\n')) >= 0) {
      const block = buffer.slice(0, end);
      buffer = buffer.slice(end + 2);
      let name = 'message';
      const data = [];
      for (const line of block.split('\n')) {
        if (line.startsWith('event:')) name = line.slice(6).trim();
        else if (line.startsWith('data:')) data.push(line.slice(5).replace(/^ /, ''));
      }
      if (data.length) onEvent(name, JSON.parse(data.join('\n')));
    }
  }
}

// A progress event of the design (docs/serve.md): the search's generations at each magnet
// force, then the folds and simulation steps of screening and verification.
function showProgress(p) {
  const bar = $('progress-bar');
  // A design of several chains: which one, of which shape, and whether it is predicted or designed.
  const c = p.chain;
  const chain = c ? `shape ${c.shape} of ${c.shapes} (${c.piece}), chain ${c.chain} of ${c.chains} ${c.designed ? 'designed' : 'predicted by the fold table'}: ` : '';
  const at = p.magnet_force_n ? ` at ${p.magnet_force_n} N` : '';
  const left = p.remaining_s == null ? '' : `, about ${Math.ceil(p.remaining_s)} s left`;
  const time = `${Math.floor(p.elapsed_s)} s${left}`;
  if (p.stage === 'search') {
    const per = p.total / Math.max(p.forces, 1);
    const generation = p.done - (Math.max(p.force || 1, 1) - 1) * per;
    const force = p.forces > 1 && p.force ? ` (magnet force ${p.force} of ${p.forces})` : '';
    bar.value = p.done / Math.max(p.total, 1);
    $('stage').textContent = `${chain}search${at}${force}: generation ${Math.max(generation, 0)} of ${per}; ${time}`;
  } else {
    bar.value = p.steps / Math.max(p.expected_steps, 1);
    $('stage').textContent = `${chain}${p.stage}${at}: ${p.done} of ${p.total} folds done, ${p.steps} of about ${p.expected_steps} simulation steps; ${time}`;
  }
}

function setDesigning(running) {
  $('design-button').disabled = running;
  $('cancel').hidden = !running;
  $('progress').hidden = !running;
}

// POST /api/designs; while the server is still stopping the last job (409), ask again for a few
// seconds.
async function startDesign(body, signal) {
  const until = Date.now() + 8000;
  for (;;) {
    const response = await fetch('/api/designs', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body, signal });
    if (response.status !== 409 || Date.now() > until) return response;
    $('stage').textContent = 'waiting for the server to finish stopping the last job…';
    await new Promise((resolve) => setTimeout(resolve, 400));
  }
}

$('design-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  if (designing) return;
  clearError();
  let target;
  let parameters;
  let chains;
  try {
    parameters = parametersOfForm();
    chains = chainsOfForm();
    target = await targetOfForm();
  } catch (err) {
    if (err instanceof FieldError) return refuse(err);
    throw err;
  }
  designing = new AbortController();
  setDesigning(true);
  $('progress-bar').value = 0;
  $('stage').textContent = 'starting…';
  let finished = false;
  const failed = (message) => { showError(message); markStale(target); };
  try {
    const response = await startDesign(JSON.stringify({ target, parameters, chains }), designing.signal);
    if (!response.ok) throw new Error(await failure(response));
    await readEvents(response, (name, data) => {
      if (name === 'progress') showProgress(data);
      else if (name === 'result') { finished = true; showDesign(data, Date.now()); saveDesign(data); }
      else if (name === 'error') { finished = true; failed(data.error); }
    });
    if (!finished) throw new Error('the design stopped without a result');
  } catch (err) {
    if (err.name === 'AbortError') $('stage').textContent = 'cancelled';
    else failed(err.message);
  } finally {
    designing = null;
    setDesigning(false);
  }
});
function cancelDesign() { if (designing) designing.abort(); }
$('cancel').addEventListener('click', cancelDesign);
document.addEventListener('keydown', (e) => { if (e.key === 'Escape') cancelDesign(); });

// After a failed design, the one on screen is another target's: say so.
function markStale(target) {
  if (!shown) return;
  const tried = target.builtin || (target.file && target.file.name) || 'the drawn stroke';
  $('stale').textContent = `Shown below is the earlier design of ${shown.result.design.target.name} (${clock(shown.at)}), `
    + `not of ${tried}: that design failed (the message above).`;
  $('stale').hidden = false;
  $('design-result').classList.add('stale');
}

// ---- the result ----
const SVG_NS = 'http://www.w3.org/2000/svg';
function svgElement(name, attributes, parent) {
  const el = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attributes)) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
}

// A legend swatch, drawn as the overlay draws its mark.
function swatch(entry) {
  const svg = svgElement('svg', { width: 22, height: 22, viewBox: '0 0 22 22' });
  const [a, b] = entry.colours;
  const draw = {
    area: () => svgElement('rect', { x: 2, y: 5, width: 18, height: 12, fill: a }, svg),
    cell: () => { svgElement('circle', { cx: 11, cy: 11, r: 8, fill: a, stroke: b, 'stroke-width': 1.5 }, svg); svgElement('circle', { cx: 11, cy: 11, r: 2.5, fill: '#fff', stroke: b, 'stroke-width': 0.6 }, svg); },
    poles: () => { svgElement('circle', { cx: 7, cy: 11, r: 3.5, fill: a }, svg); svgElement('circle', { cx: 15, cy: 11, r: 3.5, fill: b }, svg); },
    line: () => { svgElement('polyline', { points: '2,16 11,7 20,13', fill: 'none', stroke: a, 'stroke-width': 2 }, svg); svgElement('circle', { cx: 11, cy: 7, r: 2.2, fill: a }, svg); },
    circle: () => { svgElement('circle', { cx: 11, cy: 11, r: 8, fill: 'none', stroke: a, 'stroke-width': 1.2 }, svg); svgElement('circle', { cx: 11, cy: 11, r: 2, fill: a }, svg); },
    cross: () => svgElement('path', { d: 'M5 5L17 17M17 5L5 17', stroke: a, 'stroke-width': 2.2 }, svg),
    ring: () => svgElement('circle', { cx: 11, cy: 11, r: 8, fill: 'none', stroke: a, 'stroke-width': 2 }, svg),
    chains: () => entry.colours.slice(0, 4).forEach((c, i) => svgElement('circle', { cx: 5 + 4 * i, cy: 11, r: 4, fill: c, stroke: '#777', 'stroke-width': 0.5 }, svg)),
    number: () => { svgElement('circle', { cx: 11, cy: 11, r: 9, fill: '#fff', stroke: a, 'stroke-width': 1.5 }, svg); svgElement('text', { x: 11, y: 15, 'text-anchor': 'middle', 'font-size': 11, 'font-weight': 'bold', fill: a }, svg).textContent = '1'; },
  };
  (draw[entry.swatch] || draw.area)();
  return svg;
}

// Numbered marks on the overlay where the warnings say, in its own coordinates.
function markWarnings(svg, warnings) {
  if (!svg) return;
  const [, , w] = svg.getAttribute('viewBox').split(' ').map(Number);
  const r = 0.03 * w;
  warnings.forEach((warning, i) => {
    for (const [x, y] of warning.marks) {
      const g = svgElement('g', { class: 'warning-mark', 'data-warning': i + 1 }, svg);
      svgElement('circle', { cx: x, cy: y, r, fill: '#fff', 'fill-opacity': 0.85, stroke: '#141414', 'stroke-width': r * 0.15 }, g);
      svgElement('text', { x, y: y + r * 0.4, 'text-anchor': 'middle', 'font-size': r * 1.2, 'font-weight': 'bold', fill: '#141414' }, g).textContent = String(i + 1);
    }
  });
}

// What a design and a design of several chains show alike: the title, the overlay with its
// legend and warning marks, the warnings, design.json.
function showCommon(result, at, title) {
  shown = { result, at };
  const d = result.design;
  const several = Boolean(d.chains);
  $('design-result').hidden = false;
  $('design-result').classList.remove('stale');
  $('stale').hidden = true;
  $('restored').hidden = true;
  $('result-title').textContent = `${title} (${clock(at)})`;
  $('overlay').innerHTML = result.overlay_svg;
  markWarnings($('overlay').querySelector('svg'), result.warnings);
  const legend = $('legend');
  legend.innerHTML = '';
  for (const entry of result.legend) {
    const li = legend.appendChild(document.createElement('li'));
    li.dataset.swatch = entry.swatch;
    li.appendChild(swatch(entry));
    li.appendChild(document.createElement('span')).textContent = entry.label;
  }
  const warnings = $('warnings');
  warnings.innerHTML = '';
  for (const w of result.warnings) {
    const li = warnings.appendChild(document.createElement('li'));
    li.dataset.kind = w.kind;
    li.textContent = w.text;
  }
  $('plan-figure').hidden = !several;
  $('chains-box').hidden = !several;
  $('download-seq').hidden = several;
  $('to-simulate').hidden = several;
  downloadLink($('download-design'), d);
  const scores = $('scores').tBodies[0];
  scores.innerHTML = '';
  $('cells-table').tBodies[0].innerHTML = '';
  return scores;
}

// A score against a tolerance, as a row of the scores table.
function judged(scores, key, label, value, ok, tolerance) {
  const tr = row(scores, [label, fmt(value), tolerance, ok ? 'within' : 'outside'], ['', 'value', '', ok ? 'pass' : 'fail']);
  tr.dataset.key = key;
  return tr;
}
function judgedFit(scores, v, p, prefix = '') {
  judged(scores, 'hausdorff_pitch', `${prefix}Hausdorff distance (pitch: cell spacings)`, v.hausdorff_pitch, v.hausdorff_pitch <= p.hausdorff_tolerance_pitch, `≤ ${p.hausdorff_tolerance_pitch}`);
  judged(scores, 'iou', `${prefix}IoU with the target region`, v.iou, v.iou >= p.iou_tolerance, `≥ ${p.iou_tolerance}`);
}

// The cells of a chain, what to build, numbered `prefix` + their index from 1.
function cellRows(chain, prefix = '') {
  const cells = $('cells-table').tBodies[0];
  const labels = [...$('cells-table').tHead.rows[0].cells].map((th) => th.textContent);
  chain.fabrication.forEach((f, i) => {
    const mm = (m) => fmt(m * 1000, 2);
    row(cells, [`${prefix}${i + 1}`, f.type, f.poles.upper_front, f.poles.upper_back, f.poles.lower_back, f.poles.lower_front,
      fmt(chain.cells[i].softness, 5), f.preset, fmt(f.ring.wall_thickness_mm, 2), `${mm(f.ring.inner_radius_m)} / ${mm(f.ring.outer_radius_m)}`], [], labels);
  });
}

// The fold frame by frame, every chain at once for several; none in a result kept from before
// the page showed the fold of several chains.
function showFrames(result) {
  const svgs = result.frames_svg || [];
  $('frames-figure').hidden = svgs.length === 0;
  frames($('design-slider'), $('design-frame'), $('design-frame-no'), svgs, $('play'));
}

function showDesign(result, at) {
  const d = result.design;
  if (d.chains) return showAssembly(result, at);
  const scores = showCommon(result, at, `Design of ${d.target.name}: ${d.cells.length} cells, magnets of ${d.magnet_force_n} N`);
  $('scores-title').textContent = 'Scores (verified by full simulation)';
  showFrames(result);
  const v = d.verification;
  judgedFit(scores, v, d.parameters);
  row(scores, ['RMSD (pitch)', fmt(v.rmsd_pitch), '', ''], ['', 'value']).dataset.key = 'rmsd_pitch';
  row(scores, ['curvature entropy (bits)', fmt(v.entropy_bits), '', ''], ['', 'value']).dataset.key = 'entropy_bits';
  row(scores, ['time (s)', `${fmt(d.timing.total_s, 1)} (search ${fmt(d.timing.search_s, 1)}, screening ${fmt(d.timing.screening_s, 1)}, verification ${fmt(d.timing.verification_s, 1)})`, '', '']);
  cellRows(d);
  downloadLink($('download-seq'), result.sequence);
}

// A design of several chains (docs/serve.md): the assembly's overlay and plan, its scores
// against the whole target, each shape's and each chain's, and every chain's cells.
function showAssembly(result, at) {
  const d = result.design;
  const cells = d.chains.reduce((n, c) => n + c.cells.length, 0);
  const scores = showCommon(result, at, `Design of ${d.target.name}: ${d.chains.length} chains (at most ${d.chains_max}), ${cells} cells`);
  $('scores-title').textContent = 'Scores of the assembly (every chain verified by full simulation, laid where the assembly lays it)';
  $('plan').innerHTML = result.assembly_svg;
  showFrames(result);
  const v = d.verification;
  const p = d.parameters;
  judgedFit(scores, v, p, 'assembly: ');
  const gap = v.deepest_uncovered;
  row(scores, ['deepest gap: the target farthest outside every cell (pitch)', gap ? fmt(gap.depth_pitch) : 'none', '', ''], ['', 'value']).dataset.key = 'gap';
  const overlap = v.overlap;
  row(scores, ['deepest overlap between two chains (pitch)', overlap ? `${fmt(overlap.depth_pitch)} (chains ${overlap.chains[0] + 1} and ${overlap.chains[1] + 1})` : 'none', '', ''], ['', 'value']).dataset.key = 'overlap';
  for (const s of d.shapes) {
    const n = s.chains.length;
    judgedFit(scores, s.verification, p, `shape ${s.name} (${n} chain${n === 1 ? '' : 's'}): `);
  }
  row(scores, ['time (s)', fmt(d.timing.total_s, 1), '', '']);

  const table = $('chains-table').tBodies[0];
  table.innerHTML = '';
  const labels = [...$('chains-table').tHead.rows[0].cells].map((th) => th.textContent);
  const pair = (s) => `${fmt(s.hausdorff_pitch, 2)} / ${fmt(s.iou, 2)}`;
  d.chains.forEach((c, k) => {
    const placed = c.placed.score;
    const ok = placed.hausdorff_pitch <= p.hausdorff_tolerance_pitch && placed.iou >= p.iou_tolerance;
    const piece = c.piece === c.shape ? c.shape : `${c.shape} (${c.piece})`;
    const tr = row(table, [k + 1, c.laid ? `${piece}, laid: too short to fold` : piece, c.cells.length, c.magnet_force_n,
      pair(c.verification), pair(placed), ok ? 'within' : 'outside', ''], ['', '', '', '', '', '', ok ? 'pass' : 'fail'], labels);
    const simulate = tr.cells[7].appendChild(document.createElement('button'));
    simulate.type = 'button';
    simulate.textContent = 'Edit and simulate';
    simulate.onclick = () => { setSequence(result.sequences[k]); document.querySelector('.tab[data-tab=simulate]').click(); };
    cellRows(c, `${k + 1}.`);
  });
}

// The last result, kept across reloads (IndexedDB: a result with its frames can pass
// localStorage's few MiB).
function database() {
  return new Promise((resolve, reject) => {
    const open = indexedDB.open('softfold', 1);
    open.onupgradeneeded = () => open.result.createObjectStore('designs');
    open.onsuccess = () => resolve(open.result);
    open.onerror = () => reject(open.error);
  });
}
async function saveDesign(result) {
  try {
    const db = await database();
    db.transaction('designs', 'readwrite').objectStore('designs').put({ result, at: shown.at }, 'last');
  } catch { /* a page without storage keeps its result until reloaded */ }
}
async function loadDesign() {
  try {
    const db = await database();
    return await new Promise((resolve) => {
      const get = db.transaction('designs').objectStore('designs').get('last');
      get.onsuccess = () => resolve(get.result);
      get.onerror = () => resolve(null);
    });
  } catch { return null; }
}

$('to-simulate').addEventListener('click', () => {
  if (!shown) return;
  setSequence(shown.result.sequence);
  document.querySelector('.tab[data-tab=simulate]').click();
});

// ---- simulate ----
function addCellRow(cell) {
  const tbody = $('sequence-table').tBodies[0];
  const tr = tbody.insertRow();
  tr.insertCell().className = 'index';
  const type = document.createElement('select');
  for (const t of ['A', 'B', 'C', 'D']) type.add(new Option(t, t));
  type.value = cell.type;
  tr.insertCell().appendChild(type);
  const softness = document.createElement('input');
  softness.value = cell.softness ?? 'mid';
  softness.title = 'a softness in m/N, or max_soft, soft, mid, stiff, max_stiff';
  softness.setAttribute('aria-label', 'softness');
  tr.insertCell().appendChild(softness);
  const remove = document.createElement('button');
  remove.type = 'button';
  remove.textContent = 'remove';
  remove.onclick = () => { tr.remove(); numberRows(); };
  tr.insertCell().appendChild(remove);
  numberRows();
}
function numberRows() {
  [...$('sequence-table').tBodies[0].rows].forEach((tr, i) => { tr.cells[0].textContent = i + 1; });
}
function setSequence(seq) {
  $('sequence-table').tBodies[0].innerHTML = '';
  seq.cells.forEach(addCellRow);
  $('magnet-force').value = seq.magnet_force_n;
  simSettings = seq.sim || {};
}

// A decimal as typed: "0.05" or, with a decimal comma, "0,05".
function decimal(text) {
  const t = text.trim().replace(/^([+-]?\d*),(\d+)$/, '$1.$2');
  return t !== '' && /^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i.test(t) ? Number(t) : NaN;
}

function sequenceOfForm() {
  const l = limits.sequence;
  const presets = l.presets.map((p) => p.name);
  const cells = [...$('sequence-table').tBodies[0].rows].map((tr, i) => {
    const field = tr.cells[2].querySelector('input');
    const text = field.value.trim();
    const number = decimal(text);
    const type = tr.cells[1].querySelector('select').value;
    if (presets.includes(text.toLowerCase())) return { type, softness: text.toLowerCase() };
    const range = l.softness_m_per_n;
    if (Number.isNaN(number)) {
      throw new FieldError(field, `cell ${i + 1}: softness "${text}" is neither a number of m/N nor a preset (${presets.join(', ')})`);
    }
    if (number < range.min || number > range.max) {
      throw new FieldError(field, `cell ${i + 1}: softness ${number} m/N is outside the calibrated range, ${range.min} to ${range.max} m/N`);
    }
    return { type, softness: number };
  });
  if (cells.length < l.cells.min) throw new FieldError($('add-cell'), 'the sequence has no cells: add one');
  const force = decimal($('magnet-force').value);
  const range = l.magnet_force_n;
  if (Number.isNaN(force) || force < range.min || force > range.max) {
    throw new FieldError($('magnet-force'), `Magnet force (N): enter a number from ${range.min} to ${range.max}`);
  }
  return { cells, magnet_force_n: force, sim: simSettings };
}
$('add-cell').addEventListener('click', () => addCellRow({ type: 'A', softness: 'mid' }));

$('simulate-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  clearError();
  let body;
  try { body = JSON.stringify(sequenceOfForm()); } catch (err) {
    if (err instanceof FieldError) return refuse(err);
    throw err;
  }
  $('simulate-button').disabled = true;
  $('simulate-status').textContent = 'folding…';
  try {
    const response = await fetch('/api/simulations', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
    if (!response.ok) throw new Error(await failure(response));
    showSimulation(await response.json());
    $('simulate-status').textContent = '';
  } catch (err) {
    showError(err.message);
    $('simulate-status').textContent = '';
  } finally {
    $('simulate-button').disabled = false;
  }
});

function showSimulation(s) {
  $('simulate-result').hidden = false;
  $('sim-picture').innerHTML = s.picture_svg;
  frames($('sim-slider'), $('sim-frame'), $('sim-frame-no'), s.frames_svg);
  const list = (v, digits) => v.map((x) => fmt(x, digits)).join(' ');
  const ratios = s.area_ratio;
  const tbody = $('measurements').tBodies[0];
  tbody.innerHTML = '';
  const rest = s.settled ? 'the chain came to rest' : 'the chain was still moving when the simulation stopped';
  row(tbody, ['steps', `${s.steps}: ${rest}; ${fmt(s.wall_s, 2)} s`]).dataset.key = 'steps';
  row(tbody, ['alpha per interior cell (deg)', list(s.alpha_deg, 1)]);
  row(tbody, ['turning per interior cell (deg)', list(s.turning_deg, 1)]);
  row(tbody, ['contact fraction per joint', list(s.contact_fraction, 2)]);
  row(tbody, ['area ratio V/V_init', `${fmt(Math.min(...ratios), 4)} .. ${fmt(Math.max(...ratios), 4)}`]);
  if (s.safe_settings) row(tbody, ['safe settings', `${s.safe_settings.reason}; re-run with ${s.safe_settings.substeps} substeps`]);
}

init().catch((err) => showError(`cannot load the page's choices: ${err.message}`));
