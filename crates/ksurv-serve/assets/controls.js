/* ksurv serve — controls.js: the form and the problem. The Team, Traps and Planner controls read
 * from the problem (syncControls) and written back to it (onTeam, onTraps, onPlanner); loading a
 * problem (example picker, upload, link, the load() hook); the Open… upload (POST /api/upload);
 * the Export menu (problem and plan JSON, SVG, PNG, GeoJSON downloads).
 *
 * Number fields replan DEBOUNCE_MS after the last keystroke (plan.js), at once on Enter or when
 * they lose focus; selects replan at once.
 */
import { $, app, asList, clamp, clone, num, state } from './core.js';
import { post, postJson } from './api.js';
import { clearDraws, planPaths, renderResults, setStatus } from './panel.js';
import { changed, flush, newProblem } from './plan.js';
import { view } from './view.js';

// ---------------------------------------------------------------- problem ↔ controls
const robotCount = (p) => (Array.isArray(p.robots) ? p.robots.length : Number(p.robots && p.robots.count) || 1);

/** The model the trap controls edit: index of the first "disc" model in the traps list. */
function primaryTrap(p) {
  const list = asList(p.traps);
  const i = list.findIndex((m) => m && m.model === 'disc');
  return { list, i, model: i >= 0 ? list[i] : null };
}

export const setTraps = (list) => { state.problem.traps = list.length === 1 ? list[0] : list; };

export function syncControls() {
  const p = state.problem;
  if (!p) return;
  const n = robotCount(p);
  $('n').value = $('k').max = n;
  $('k').value = clamp(Number(p.k) || 1, 1, n);
  const { list, model } = primaryTrap(p);
  const kind = $('trap-kind');
  kind.querySelector('option[value=none]').disabled = model !== null && list.length === 1;
  if (model && model.lethality) {
    kind.value = 'hazard';
    const l = model.lethality;
    $('trap-radius').value = l.radius !== undefined ? l.radius : 5;
    $('trap-profile').value = ['step', 'linear', 'exponential'].includes(l.profile) ? l.profile : 'linear';
    $('trap-peak').value = l.peak !== undefined ? l.peak : 1;
    if (l.scale !== undefined) $('trap-scale').value = l.scale;
  } else if (model) {
    kind.value = 'disc';
    $('trap-radius').value = model.radius !== undefined ? model.radius : 5;
  } else kind.value = 'none';
  if (model) $('trap-p').value = model.p !== undefined ? model.p : 0.004;
  const others = list.filter((m) => m !== model).map((m) => m.model || '?');
  $('trap-other').textContent = others.length ? `Also in the problem: ${others.map((m) => `${m} model`).join(', ')} (kept as is).` : '';
  updateTrapVisibility();
  const o = state.options, or = (v, d) => (v === undefined ? d : v);
  $('method').value = or(o.method, 'heuristic'); $('generate').value = or(o.generate, 'penalty');
  $('candidates').value = or(o.candidates, 100); $('seed').value = or(o.seed, 1); $('time-limit').value = or(o.time_limit, '');
}

function updateTrapVisibility() {
  const kind = $('trap-kind').value;
  $('trap-p').parentElement.parentElement.classList.toggle('hidden', kind === 'none');
  $('profile-row').classList.toggle('hidden', kind !== 'hazard');
  $('scale-label').classList.toggle('hidden', $('trap-profile').value !== 'exponential');
}

function onTeam(typing) {
  const p = state.problem;
  const n = num('n');
  if (n === null || n < 1 || !Number.isInteger(n)) return;
  if (Array.isArray(p.robots)) { // a list: copy the last robot, or drop robots from the end
    const last = p.robots[p.robots.length - 1] || { start: 0, goal: 0 };
    while (p.robots.length < n) p.robots.push(clone(last));
    p.robots.length = n;
  } else p.robots.count = n;
  $('k').max = n;
  let k = num('k');
  if (k === null || !Number.isInteger(k)) k = Number(p.k) || 1;
  p.k = clamp(k, 1, n);
  if (Number($('k').value) !== p.k) $('k').value = p.k;
  changed({ rescene: false, typing });
}

function onTraps(typing) {
  updateTrapVisibility();
  const kind = $('trap-kind').value;
  const { list, i } = primaryTrap(state.problem);
  let model = null;
  if (kind !== 'none') {
    const pv = num('trap-p'), r = num('trap-radius');
    if (pv === null || r === null || pv < 0 || pv > 1 || r < 0) return;
    if (kind === 'disc') model = { model: 'disc', radius: r, p: pv };
    else {
      const l = { profile: $('trap-profile').value, radius: r };
      const peak = num('trap-peak');
      if (peak !== null && peak > 0 && peak <= 1 && peak !== 1) l.peak = peak;
      if (l.profile === 'exponential') { const sc = num('trap-scale'); l.scale = sc !== null && sc > 0 ? sc : Math.max(r / 3, 0.01); }
      model = { model: 'disc', p: pv, lethality: l };
    }
  }
  if (model) { if (i >= 0) list[i] = model; else list.unshift(model); }
  else if (i >= 0 && list.length > 1) list.splice(i, 1);
  else return;
  setTraps(list);
  $('trap-kind').querySelector('option[value=none]').disabled = model !== null && list.length === 1;
  changed({ typing });
}

function onPlanner(typing) {
  const o = state.options, before = JSON.stringify(o);
  o.method = $('method').value; o.generate = $('generate').value;
  const c = num('candidates'); if (c !== null && c >= 1) o.candidates = Math.round(c);
  const s = num('seed'); if (s !== null && s >= 0) o.seed = Math.round(s);
  const t = num('time-limit'); if (t !== null && t > 0) o.time_limit = t; else if ($('time-limit').value === '') delete o.time_limit;
  if (JSON.stringify(o) !== before) changed({ rescene: false, typing });
}

// ---------------------------------------------------------------- loading problems
/** Makes `problem` the page's problem and plans it (only shows its scene when `plan` is false). */
export function loadProblem(problem, name, options, { plan = true } = {}) {
  newProblem();
  state.problem = problem;
  state.name = name || '';
  if (options) Object.assign(state.options, options);
  app.plan = null; app.routes = []; state.planProblem = null; view.needFit = true;
  clearDraws();
  $('map-name').textContent = state.name;
  $('example').value = app.examples.some((x) => x.name === state.name) ? state.name : '';
  renderResults(); syncControls();
  if (!plan) setStatus('idle', '');
  changed({ plan });
}

// ---------------------------------------------------------------- upload and export
function readBase64(file) {
  return new Promise((resolve, reject) => {
    const fr = new FileReader();
    fr.onload = () => { const s = String(fr.result); resolve(s.slice(s.indexOf(',') + 1)); };
    fr.onerror = () => reject(fr.error || new Error(`cannot read ${file.name}`));
    fr.readAsDataURL(file);
  });
}

async function onUpload(e) {
  const files = Array.from(e.target.files || []);
  e.target.value = '';
  if (!files.length) return;
  try {
    if (files.length === 1 && /\.json$/i.test(files[0].name)) {
      const j = JSON.parse(await files[0].text());
      const problem = j && j.map ? j : j && j.problem && j.problem.map ? j.problem : null;
      if (!problem) throw new Error(`${files[0].name}: not a ksurv problem (no "map" field)`);
      loadProblem(problem, files[0].name, j.options);
      return;
    }
    setStatus('planning', '');
    $('map-name').textContent = `uploading ${files.map((f) => f.name).join(', ')}…`;
    const payload = [];
    for (const f of files) payload.push({ name: f.name, base64: await readBase64(f) });
    const r = await postJson('/api/upload', { files: payload, template: state.problem || null });
    loadProblem(r.problem, (r.names && r.names[0]) || files[0].name);
  } catch (err) {
    $('map-name').textContent = state.name;
    setStatus('error', err.message || String(err));
  }
}

function download(blob, name) {
  const url = URL.createObjectURL(blob), a = document.createElement('a');
  a.href = url; a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 5000);
}
const baseName = () => (state.name || 'ksurv').replace(/^.*\//, '').replace(/\.[a-z.]+$/i, '').replace(/[^\w.-]+/g, '_') || 'ksurv';
const jsonBlob = (x) => new Blob([JSON.stringify(x, null, 2) + '\n'], { type: 'application/json' });

async function exportPicture(format) {
  const plan = app.plan;
  try {
    const body = { problem: plan ? state.planProblem : state.problem, options: { traps_seed: 1, k: plan ? plan.k : state.problem.k } };
    if (plan) body.paths = planPaths();
    const res = await post(`/api/render?format=${format}`, body);
    download(await res.blob(), `${baseName()}.${format}`);
  } catch (e) { setStatus('error', e.message); }
}

async function exportGeojson() {
  if (!app.plan) return;
  try {
    const res = await post('/api/geojson', { problem: state.planProblem, paths: planPaths() });
    download(new Blob([await res.blob()], { type: 'application/geo+json' }), `${baseName()}.geojson`);
  } catch (e) { setStatus('error', e.message); }
}

// ---------------------------------------------------------------- wiring
export function wireControls() {
  const closeMenu = () => { $('export-menu').open = false; };
  const exporter = (id, f) => $(id).addEventListener('click', () => { closeMenu(); f(); });
  exporter('export-problem', () => { if (state.problem) download(jsonBlob(state.problem), `${baseName()}-problem.json`); });
  exporter('export-plan', () => { if (app.plan) download(jsonBlob(app.plan), `${baseName()}-plan.json`); });
  exporter('export-svg', () => exportPicture('svg'));
  exporter('export-png', () => exportPicture('png'));
  exporter('export-geojson', exportGeojson);
  document.addEventListener('click', (e) => { if (!$('export-menu').contains(e.target)) closeMenu(); });

  $('upload').addEventListener('change', onUpload);
  $('example').addEventListener('change', (e) => {
    const ex = app.examples.find((x) => x.name === e.target.value);
    if (ex) loadProblem(clone(ex.problem), ex.name);
  });

  // Number fields: a keystroke waits for the debounce, Enter or leaving the field (and the
  // spinner's arrows, which fire `change` too) plans at once. Selects plan at once.
  const field = (id, handler) => {
    $(id).addEventListener('input', () => state.problem && handler(true));
    $(id).addEventListener('change', () => state.problem && flush());
  };
  const select = (id, handler) => $(id).addEventListener('change', () => state.problem && handler(false));
  for (const id of ['n', 'k']) field(id, onTeam);
  for (const id of ['trap-p', 'trap-radius', 'trap-peak', 'trap-scale']) field(id, onTraps);
  for (const id of ['trap-kind', 'trap-profile']) select(id, onTraps);
  for (const id of ['candidates', 'seed', 'time-limit']) field(id, onPlanner);
  for (const id of ['method', 'generate']) select(id, onPlanner);
  $('hz-radius').addEventListener('input', () => { $('hz-radius').dataset.touched = '1'; });
}
