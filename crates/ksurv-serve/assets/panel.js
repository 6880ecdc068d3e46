/* ksurv serve — panel.js: what the page shows about the plan and the map, outside the canvas.
 * The status and error line, the result card (Survive_k, plan info, the two charts, the routes
 * table), the progress box, the map's legend, the editing note, and the Sample and Monte Carlo
 * buttons (POST /api/sample, /api/eval on the shown plan).
 */
import { $, app, clamp, escapeHtml, fmtP, GOAL_COLOUR, PROGRESS_AFTER_MS, round, START_COLOUR, state } from './core.js';
import { postJson } from './api.js';
import { geo, unitName } from './scene.js';
import { requestDraw } from './view.js';

// ---------------------------------------------------------------- legend and notes
function describeUniform(u) {
  if (!u) return '';
  const where = app.scene.kind === 'grid' ? 'cell' : 'vertex';
  if (u.radius !== undefined && u.radius !== null && !u.lethality && !u.profile) {
    return `disc traps at every ${where}, r = ${round(u.radius, 4)}, p = ${fmtP(u.p)}`;
  }
  const l = u.lethality || u;
  const prof = l.profile ? `${l.profile} lethality` : 'lethality';
  const r = l.radius !== undefined ? `, r = ${round(l.radius, 4)}` : '';
  const peak = l.peak !== undefined && l.peak !== null && l.peak !== 1 ? `, peak ${l.peak}` : '';
  return `hazard at every ${where}, ${prof}${r}${peak}, p = ${fmtP(u.p)}`;
}

export function updateLegend() {
  const el = $('legend'), scene = app.scene;
  if (!scene) { el.textContent = ''; return; }
  const parts = [`<span class="sw" style="background:${START_COLOUR}"></span>start <span class="sw" style="background:${GOAL_COLOUR};margin-left:8px"></span>goal`];
  if (scene.uniform) parts.push(escapeHtml(describeUniform(scene.uniform)));
  const nt = (scene.traps || []).length, nv = (scene.vertex_traps || []).length;
  if (nt) parts.push(`<span class="sw" style="background:rgba(213,94,0,0.45)"></span>${nt} trap${nt > 1 ? 's' : ''} / hazards drawn (opacity ∝ p)`);
  if (nv) parts.push(`<span class="sw" style="background:rgba(213,94,0,0.7)"></span>${nv} fixed trap${nv > 1 ? 's' : ''} over vertices`);
  el.innerHTML = parts.join('<br>');
}

/** A short message under the editing controls (not a server error). */
export function notice(msg) {
  const el = $('edit-note');
  el.textContent = msg;
  el.classList.add('notice');
  clearTimeout(notice.timer);
  notice.timer = setTimeout(() => { el.classList.remove('notice'); updateEditNote(); }, 4000);
}

export function updateEditNote() {
  const el = $('edit-note'), scene = app.scene;
  if (!scene) { el.textContent = ''; return; }
  el.textContent = scene.kind !== 'grid' || scene.frame !== 'cells'
    ? 'Obstacles can be painted on cell grids only; hazards can be added on every map.'
    : scene.editable ? 'Paint and erase obstacles by dragging; the plan is made when the stroke ends.'
      : 'Painting turns this map file into an inline grid first.';
  const hz = $('hz-radius');
  const span = Math.max(geo.bounds[2] - geo.bounds[0], geo.bounds[3] - geo.bounds[1]);
  if (!hz.dataset.touched) {
    hz.value = { lonlat: 100, world: round(4 * geo.res, 3), plane: Number((span / 12).toPrecision(2)) }[geo.frame] || 4;
  }
}

// ---------------------------------------------------------------- results
export function setStatus(s, error) {
  state.status = s;
  $('status').textContent = s;
  $('status').className = `status ${s}`;
  if (error !== undefined) { state.error = error; $('error').textContent = error; }
  $('survivability').classList.toggle('stale', s !== 'ready');
  if (s !== 'planning') hideProgress();
  requestDraw();
}

export function renderResults() {
  const plan = app.plan, tbody = $('routes').querySelector('tbody');
  tbody.textContent = '';
  updateButtons();
  if (!plan) {
    $('survivability').textContent = '—';
    $('plan-info').textContent = $('chart-dist').innerHTML = $('chart-surv').innerHTML = '';
    $('surv-label').innerHTML = 'Survive<sub>k</sub>';
    return;
  }
  $('survivability').textContent = Number(plan.survivability).toFixed(4);
  $('surv-label').innerHTML = `Survive<sub>${plan.k}</sub> — P(at least ${plan.k} of ${plan.n} arrive)`;
  const ms = (plan.phases || []).reduce((a, p) => a + (Number(p.ms) || 0), 0);
  const m = plan.method || {};
  const bits = [m.name === 'exact' ? 'exact search' : `heuristic${m.generate ? ` · ${m.generate}` : ''}`,
    ms >= 1000 ? `${(ms / 1000).toFixed(2)} s` : `${ms.toFixed(0)} ms`];
  if (plan.optimal) bits.push('proved optimal');
  else if (plan.upper_bound !== undefined && plan.upper_bound !== null) bits.push(`bound ≤ ${Number(plan.upper_bound).toFixed(4)}`);
  if (m.stopped_early) bits.push('stopped at the limit');
  bits.push(plan.exact === false ? 'Monte Carlo estimate' : `exact (${plan.evaluator || 'evaluator'})`);
  $('plan-info').textContent = bits.join(' · ');
  drawCharts(plan.distribution || [], plan.k);
  for (const r of app.routes) {
    const tr = document.createElement('tr');
    const robots = r.robots.length > 6 ? `${r.robots.slice(0, 5).join(', ')}, …` : r.robots.join(', ');
    tr.innerHTML = `<td><span class="sw" style="background:${r.colour}"></span></td>` +
      `<td title="robots ${r.robots.join(', ')}">×${r.robots.length} <span class="muted">(${robots})</span></td>` +
      `<td>${Number(r.survival).toFixed(4)}</td><td>${Number(r.length).toFixed(1)} ${unitName()}</td>`;
    tr.addEventListener('mouseenter', () => { app.hoverRoute = r; tr.classList.add('hover'); requestDraw(); });
    tr.addEventListener('mouseleave', () => { app.hoverRoute = null; tr.classList.remove('hover'); requestDraw(); });
    tbody.appendChild(tr);
  }
}

function drawCharts(dist, k) {
  const n = dist.length - 1;
  const X0 = 20, X1 = 156, Y0 = 6, Y1 = 72;
  const step = (X1 - X0) / Math.max(1, n + 1);
  const every = Math.max(1, Math.ceil((n + 1) / 12));
  const axis = (max) => `<line x1="${X0}" y1="${Y1}" x2="${X1}" y2="${Y1}" stroke="#c9cbc5" stroke-width="0.6"/>` +
    `<text x="${X0 - 2}" y="${Y1}" text-anchor="end" dominant-baseline="middle">0</text>` +
    `<text x="${X0 - 2}" y="${Y0 + 2}" text-anchor="end" dominant-baseline="middle">${max}</text>`;
  const labels = (cx) => dist.map((_, j) => (j % every === 0 || j === k
    ? `<text x="${cx(j).toFixed(1)}" y="${Y1 + 9}" text-anchor="middle"${j === k ? ' style="fill:#23262b;font-weight:600"' : ''}>${j}</text>` : '')).join('') +
    `<text x="${X1}" y="${Y1 + 17}" text-anchor="end">j robots</text>`;
  // distribution bars
  const max = Math.max(1e-12, ...dist);
  const maxLabel = max >= 0.995 ? '1' : max.toFixed(2);
  const top = max >= 0.995 ? 1 : Math.ceil(max * 100) / 100;
  const cxBar = (j) => X0 + step * (j + 0.5);
  let svg = axis(maxLabel);
  dist.forEach((p, j) => {
    const h = (Y1 - Y0) * (p / top);
    svg += `<rect x="${(cxBar(j) - step * 0.4).toFixed(2)}" y="${(Y1 - h).toFixed(2)}" width="${(step * 0.8).toFixed(2)}" height="${Math.max(0, h).toFixed(2)}" fill="${j >= k ? '#0072B2' : '#b8bcc2'}"><title>P(${j} arrive) = ${p.toFixed(4)}</title></rect>`;
  });
  $('chart-dist').innerHTML = svg + labels(cxBar);
  // Survive_j curve
  const surv = []; let acc = 0;
  for (let j = n; j >= 0; j--) { acc += dist[j]; surv[j] = Math.min(1, acc); }
  const cx = (j) => X0 + (n ? (X1 - X0 - 6) * j / n : (X1 - X0) / 2) + 3;
  const cy = (v) => Y1 - (Y1 - Y0) * v;
  let s2 = axis('1');
  s2 += `<polyline fill="none" stroke="#0072B2" stroke-width="1.4" points="${surv.map((v, j) => `${cx(j).toFixed(2)},${cy(v).toFixed(2)}`).join(' ')}"/>`;
  surv.forEach((v, j) => {
    s2 += `<circle cx="${cx(j).toFixed(2)}" cy="${cy(v).toFixed(2)}" r="${j === k ? 3 : 1.6}" fill="${j === k ? '#D55E00' : '#0072B2'}"><title>Survive_${j} = ${v.toFixed(4)}</title></circle>`;
  });
  if (surv[k] !== undefined) {
    const x = cx(k) + (k > n / 2 ? -4 : 4);
    const ty = cy(surv[k]) < Y0 + 10 ? cy(surv[k]) + 9 : cy(surv[k]) - 5;
    s2 += `<text x="${x.toFixed(1)}" y="${ty.toFixed(1)}" text-anchor="${k > n / 2 ? 'end' : 'start'}" style="fill:#23262b">${surv[k].toFixed(3)}</text>`;
  }
  $('chart-surv').innerHTML = s2 + labels(cx);
}

function updateButtons() { $('sample').disabled = $('monte-carlo').disabled = !app.plan; updateExports(); }
export function updateExports() {
  $('export-plan').disabled = !app.plan;
  $('export-geojson').disabled = !(app.scene && app.scene.frame === 'lonlat' && app.plan);
}

/** Forgets the sample and Monte Carlo results (a new plan or problem). */
export function clearDraws() {
  state.sample = null;
  $('sample-result').textContent = $('mc-result').textContent = '';
}

// ---------------------------------------------------------------- progress
let progressTimer = null;
export function startProgress() {
  clearTimeout(progressTimer);
  state.progress = null;
  progressTimer = setTimeout(() => { $('progress').classList.remove('hidden'); renderProgress(); }, PROGRESS_AFTER_MS);
}
export function hideProgress() { clearTimeout(progressTimer); $('progress').classList.add('hidden'); }
export function renderProgress() {
  const p = state.progress || {}, has = (x) => x !== null && x !== undefined;
  const frac = has(p.fraction) ? p.fraction : null, fill = $('progress-fill');
  $('progress-text').textContent = (p.stage || 'planning…') + (frac === null ? '' : ` ${Math.round(frac * 100)}%`) +
    (has(p.best) ? ` · best ${Number(p.best).toFixed(4)}` : '') + (has(p.bound) ? ` · bound ${Number(p.bound).toFixed(4)}` : '') +
    (p.elapsed_ms ? ` · ${(p.elapsed_ms / 1000).toFixed(1)} s` : '');
  fill.classList.toggle('indeterminate', frac === null);
  fill.style.width = frac === null ? '' : `${clamp(frac, 0, 1) * 100}%`;
}

// ---------------------------------------------------------------- sample and Monte Carlo
export const planPaths = () => app.plan.paths.map((p) => (p.vertices && p.vertices.length ? p.vertices : p.coords));

export async function doSample() {
  const plan = app.plan;
  if (!plan) return;
  const seed = ++state.sampleSeed, out = $('sample-result');
  out.textContent = 'sampling…';
  try {
    const r = await postJson('/api/sample', { problem: state.planProblem, paths: planPaths(), options: { seed } });
    if (app.plan !== plan) return;
    state.sample = r;
    const n = (r.arrived || []).length || plan.n;
    const m = r.survivors !== undefined ? r.survivors : (r.arrived || []).filter(Boolean).length;
    out.textContent = `${m} of ${n} arrived (seed ${r.seed !== undefined ? r.seed : seed})`;
    out.title = 'Red on the map: the traps of this draw; ✕ where a robot was lost';
    updateLegend(); requestDraw();
  } catch (e) { out.textContent = ''; setStatus('error', e.message); }
}

export async function doMonteCarlo() {
  const plan = app.plan;
  if (!plan) return;
  const out = $('mc-result'), btn = $('monte-carlo');
  out.textContent = 'MC: running…';
  btn.disabled = true;
  try {
    const r = await postJson('/api/eval', {
      problem: state.planProblem, paths: planPaths(),
      options: { method: 'monte-carlo', samples: 100000, seed: 1, k: plan.k },
    });
    if (app.plan !== plan) return;
    const ci = r.confidence_interval || [NaN, NaN];
    out.textContent = `MC: ${Number(r.survivability).toFixed(4)} [${Number(ci[0]).toFixed(4)}, ${Number(ci[1]).toFixed(4)}] (exact: ${Number(plan.survivability).toFixed(4)})`;
  } catch (e) { out.textContent = ''; setStatus('error', e.message); }
  finally { btn.disabled = !app.plan; }
}
