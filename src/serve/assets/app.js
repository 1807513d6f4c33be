'use strict';
// The page of `softfold serve`: every request is the JSON API of docs/serve.md.

const $ = (id) => document.getElementById(id);
let drawn = [];          // the stroke on the canvas, canvas px
let designing = null;    // the AbortController of the running design
let simSettings = {};    // `sim` of the sequence being edited (a design's, to fold it as verified)

function showError(message) {
  $('error').textContent = message;
  $('error').hidden = false;
}
function clearError() { $('error').hidden = true; }

// An answer that is not 2xx carries {"error": "..."}; say that, or the status.
async function failure(response) {
  try { return (await response.json()).error; } catch { return `${response.status} ${response.statusText}`; }
}

function fmt(x, digits = 3) { return typeof x === 'number' ? x.toFixed(digits) : String(x); }

function downloadLink(a, value) {
  if (a.href.startsWith('blob:')) URL.revokeObjectURL(a.href);
  a.href = URL.createObjectURL(new Blob([JSON.stringify(value, null, 2) + '\n'], { type: 'application/json' }));
}

// A slider over SVG frames.
function frames(slider, view, label, svgs) {
  slider.max = String(Math.max(svgs.length - 1, 0));
  const show = () => { view.innerHTML = svgs[slider.value] || ''; label.textContent = `${Number(slider.value) + 1} / ${svgs.length}`; };
  slider.oninput = show;
  slider.value = slider.max;
  show();
}

function row(tbody, cells, classes = []) {
  const tr = tbody.insertRow();
  cells.forEach((c, i) => { const td = tr.insertCell(); td.textContent = c; if (classes[i]) td.className = classes[i]; });
  return tr;
}

// ---- tabs ----
document.querySelectorAll('.tab').forEach((tab) => tab.addEventListener('click', () => {
  document.querySelectorAll('.tab').forEach((t) => t.classList.toggle('active', t === tab));
  document.querySelectorAll('.panel').forEach((p) => { p.hidden = p.id !== tab.dataset.tab; });
}));

// ---- the form's choices, from the server ----
async function init() {
  const [targets, defaults] = await Promise.all([fetch('/api/targets'), fetch('/api/defaults')].map((p) => p.then((r) => r.json())));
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
  setSequence({ cells: ['A', 'A', 'A', 'B', 'B', 'B'].map((type) => ({ type, softness: 'mid' })), magnet_force_n: 1.5 });
}

// ---- drawing ----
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
canvas.addEventListener('pointerup', (e) => canvas.releasePointerCapture(e.pointerId));
$('clear').addEventListener('click', () => { drawn = []; redraw(); });

// ---- design ----
function readFile(file) {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(reader.result.slice(reader.result.indexOf(',') + 1));
    reader.onerror = () => reject(new Error(`cannot read ${file.name}`));
    reader.readAsDataURL(file);
  });
}

async function targetOfForm() {
  const source = document.querySelector('input[name=source]:checked').value;
  if (source === 'builtin') return { builtin: $('builtin').value };
  if (source === 'file') {
    const file = $('file').files[0];
    if (!file) throw new Error('choose a target file first');
    return { file: { name: file.name, base64: await readFile(file) } };
  }
  if (drawn.length < 2) throw new Error('draw a stroke on the canvas first');
  // Canvas y runs down; targets are y up.
  return { polyline: { points: drawn.map(([x, y]) => [x, -y]), closed: false } };
}

function parametersOfForm() {
  const integer = (id) => Number.parseInt($(id).value, 10);
  return {
    max_cells: integer('cells'),
    softness: $('softness').value,
    magnet_forces_n: $('forces').value.split(',').map(Number),
    seed: integer('seed'),
    population: integer('population'),
    generations: integer('generations'),
  };
}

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

// A progress event of the design (docs/serve.md): the search's generations, then the folds and
// simulation steps of screening and verification.
function showProgress(p) {
  const bar = $('progress-bar');
  const at = p.magnet_force_n ? ` at ${p.magnet_force_n} N` : '';
  const left = p.remaining_s == null ? '' : `, about ${Math.ceil(p.remaining_s)} s left`;
  const time = `${Math.floor(p.elapsed_s)} s${left}`;
  if (p.stage === 'search') {
    bar.value = p.done / Math.max(p.total, 1);
    const each = p.forces > 1 ? ` (${p.total / p.forces} at each of ${p.forces} magnet forces)` : '';
    $('stage').textContent = `search${at}: generation ${p.done} of ${p.total}${each}; ${time}`;
  } else {
    bar.value = p.steps / Math.max(p.expected_steps, 1);
    $('stage').textContent = `${p.stage}${at}: ${p.done} of ${p.total} folds done, ${p.steps} of about ${p.expected_steps} simulation steps; ${time}`;
  }
}

function setDesigning(running) {
  $('design-button').disabled = running;
  $('cancel').hidden = !running;
  $('progress').hidden = !running;
}

$('design-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  clearError();
  designing = new AbortController();
  setDesigning(true);
  $('progress-bar').value = 0;
  $('stage').textContent = 'starting…';
  let finished = false;
  try {
    const body = JSON.stringify({ target: await targetOfForm(), parameters: parametersOfForm() });
    const response = await fetch('/api/designs', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body, signal: designing.signal });
    if (!response.ok) throw new Error(await failure(response));
    await readEvents(response, (name, data) => {
      if (name === 'progress') showProgress(data);
      else if (name === 'result') { finished = true; showDesign(data); }
      else if (name === 'error') { finished = true; showError(data.error); }
    });
    if (!finished) throw new Error('the design stopped without a result');
  } catch (err) {
    if (err.name !== 'AbortError') showError(err.message);
  } finally {
    designing = null;
    setDesigning(false);
  }
});
$('cancel').addEventListener('click', () => designing && designing.abort());

let lastDesign = null;
function showDesign(result) {
  lastDesign = result;
  const d = result.design;
  $('design-result').hidden = false;
  $('overlay').innerHTML = result.overlay_svg;
  frames($('design-slider'), $('design-frame'), $('design-frame-no'), result.frames_svg);

  const v = d.verification;
  const p = d.parameters;
  const scores = $('scores').tBodies[0];
  scores.innerHTML = '';
  const judged = (key, label, value, ok, tolerance) => {
    const tr = row(scores, [label, fmt(value), tolerance, ok ? 'within' : 'outside'], ['', 'value', '', ok ? 'pass' : 'fail']);
    tr.dataset.key = key;
  };
  judged('hausdorff_pitch', 'Hausdorff distance (pitch)', v.hausdorff_pitch, v.hausdorff_pitch <= p.hausdorff_tolerance_pitch, `≤ ${p.hausdorff_tolerance_pitch}`);
  judged('iou', 'IoU with the target region', v.iou, v.iou >= p.iou_tolerance, `≥ ${p.iou_tolerance}`);
  row(scores, ['RMSD (pitch)', fmt(v.rmsd_pitch), '', ''], ['', 'value']).dataset.key = 'rmsd_pitch';
  row(scores, ['curvature entropy (bits)', fmt(v.entropy_bits), '', ''], ['', 'value']).dataset.key = 'entropy_bits';
  row(scores, ['cells; magnet force', `${d.cells.length}; ${d.magnet_force_n} N`, '', '']);
  row(scores, ['time (s)', `${fmt(d.timing.total_s, 1)} (search ${fmt(d.timing.search_s, 1)}, screening ${fmt(d.timing.screening_s, 1)}, verification ${fmt(d.timing.verification_s, 1)})`, '', '']);

  const warnings = $('warnings');
  warnings.innerHTML = '';
  for (const w of result.warnings) warnings.appendChild(document.createElement('li')).textContent = `warning: ${w}`;

  const cells = $('cells-table').tBodies[0];
  cells.innerHTML = '';
  d.fabrication.forEach((f, i) => {
    const mm = (m) => fmt(m * 1000, 2);
    row(cells, [i + 1, f.type, f.poles.upper_front, f.poles.upper_back, f.poles.lower_back, f.poles.lower_front,
      fmt(d.cells[i].softness, 5), f.preset, fmt(f.ring.wall_thickness_mm, 2), `${mm(f.ring.inner_radius_m)} / ${mm(f.ring.outer_radius_m)}`]);
  });
  downloadLink($('download-design'), d);
  downloadLink($('download-seq'), result.sequence);
}

$('to-simulate').addEventListener('click', () => {
  if (!lastDesign) return;
  setSequence(lastDesign.sequence);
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
function sequenceOfForm() {
  const cells = [...$('sequence-table').tBodies[0].rows].map((tr) => {
    const text = tr.cells[2].querySelector('input').value.trim();
    const number = Number(text);
    return { type: tr.cells[1].querySelector('select').value, softness: text !== '' && Number.isFinite(number) ? number : text };
  });
  return { cells, magnet_force_n: Number($('magnet-force').value), sim: simSettings };
}
$('add-cell').addEventListener('click', () => addCellRow({ type: 'A', softness: 'mid' }));

$('simulate-form').addEventListener('submit', async (e) => {
  e.preventDefault();
  clearError();
  $('simulate-button').disabled = true;
  $('simulate-status').textContent = 'folding…';
  try {
    const response = await fetch('/api/simulations', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(sequenceOfForm()) });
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
  row(tbody, ['steps', `${s.steps} (${s.settled ? 'settled' : 'NOT settled'}) in ${fmt(s.wall_s, 2)} s`]);
  row(tbody, ['alpha per interior cell (deg)', list(s.alpha_deg, 1)]);
  row(tbody, ['turning per interior cell (deg)', list(s.turning_deg, 1)]);
  row(tbody, ['contact fraction per joint', list(s.contact_fraction, 2)]);
  row(tbody, ['area ratio V/V_init', `${fmt(Math.min(...ratios), 4)} .. ${fmt(Math.max(...ratios), 4)}`]);
  if (s.safe_settings) row(tbody, ['safe settings', `${s.safe_settings.reason}; re-run with ${s.safe_settings.substeps} substeps`]);
}

init().catch((err) => showError(`cannot load the page's choices: ${err.message}`));
