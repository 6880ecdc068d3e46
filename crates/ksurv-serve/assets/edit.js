/* ksurv serve — edit.js: editing the problem on the map. The tools (move, pan, paint, erase,
 * + hazard, − hazard), dragging the start and goal markers, painting and erasing obstacles on
 * cell grids (a file-backed grid first becomes an inline one), adding and removing hazards, and
 * the canvas's pointer, wheel and key handlers. Each edit ends in one changed() (plan.js), which
 * plans at once: on the marker's drop, at the end of a stroke, on the hazard's click.
 */
import { $, app, asList, clamp, clone, num, round, state } from './core.js';
import { FREE_PX, fromD, geo, layers, lenD, markers, nearestVertex, OBST_PX, toD } from './scene.js';
import { canvas, fromPx, requestDraw, toPx, view, zoomAt } from './view.js';
import { notice, updateEditNote, updateLegend } from './panel.js';
import { cancelPlan, changed, planning } from './plan.js';
import { setTraps, syncControls } from './controls.js';
import { saveHash } from './urlstate.js';

// ---------------------------------------------------------------- markers
function nearestFreeCell(cx, cy) {
  const { W, H, free } = layers.grid;
  cx = clamp(cx, 0, W - 1); cy = clamp(cy, 0, H - 1);
  if (free[cy * W + cx]) return [cx, cy];
  for (let r = 1; r < Math.max(W, H); r++) {
    let best = null, bd = Infinity;
    for (let y = cy - r; y <= cy + r; y++) {
      if (y < 0 || y >= H) continue;
      const ring = y === cy - r || y === cy + r;
      for (let x = cx - r; x <= cx + r; x += ring ? 1 : 2 * r) {
        if (x < 0 || x >= W || !free[y * W + x]) continue;
        const d = (x - cx) ** 2 + (y - cy) ** 2;
        if (d < bd) { bd = d; best = [x, y]; }
      }
    }
    if (best) return best;
  }
  return null;
}

/** Drop point (drawing units) → {value: vertex in notation for the problem, p: notation point}. */
function vertexAt(d) {
  if (layers.grid && (geo.frame === 'cells' || geo.frame === 'world')) {
    const c = nearestFreeCell(Math.floor(d[0]), Math.floor(d[1]));
    if (!c) return null;
    if (geo.frame === 'cells') return { value: c, p: c };
    const w = [round(geo.x0 + geo.res * (c[0] + 0.5), 6), round(geo.y0 + geo.res * (geo.H - c[1] - 0.5), 6)];
    return { value: w, p: w };
  }
  const i = nearestVertex(d), v = i < 0 ? null : app.scene.vertices[i];
  if (!v) return null;
  if (geo.frame === 'lonlat') { const ll = [round(v[0], 7), round(v[1], 7)]; return { value: ll, p: ll }; }
  return { value: i, p: v };
}

function dropMarker(which, d) {
  const at = vertexAt(d);
  if (!at) return;
  const r = state.problem.robots;
  for (const robot of Array.isArray(r) ? r : [r]) robot[which] = clone(at.value);
  for (const robot of app.scene.robots || []) robot[which] = clone(at.p);
  changed({ rescene: false });
}

function hitMarker(px, py) {
  let best = null, bd = 14 * 14;
  for (const m of markers()) {
    const [x, y] = toPx(m.d);
    const e = (x - px) ** 2 + (y - py) ** 2;
    if (e <= bd) { bd = e; best = m; }
  }
  return best;
}

// ---------------------------------------------------------------- obstacles
let stroke = null;        // {value, last: [cx, cy], rows: Set, protect: Set, box}

/** Row y of the grid as '.' (free) and '@' (obstacle). */
function gridRow(y) {
  const { W, free } = layers.grid, codes = new Array(W);
  for (let x = 0; x < W; x++) codes[x] = free[y * W + x] ? 46 : 64;
  return String.fromCharCode.apply(null, codes);
}

/** Makes a file-backed cell grid an inline grid (rows of '.' and '@'); true when editable. */
function ensureEditable() {
  const scene = app.scene, grid = layers.grid;
  if (!scene || !grid || scene.kind !== 'grid' || scene.frame !== 'cells') return false;
  if (scene.editable) return true;
  const map = { grid: Array.from({ length: grid.H }, (_, y) => gridRow(y)) };
  if (state.problem.map && state.problem.map.neighborhood !== undefined) map.neighborhood = state.problem.map.neighborhood;
  state.problem.map = map;
  scene.editable = true;
  $('map-name').textContent = `${state.name} (inline grid)`;
  updateEditNote();
  saveHash();
  return true;
}

function startStroke(d, value) {
  if (!ensureEditable()) { notice('Obstacles can be painted on cell grids only.'); return false; }
  const protect = new Set();
  for (const r of app.scene.robots || []) {
    for (const p of [r.start, r.goal]) if (Array.isArray(p)) protect.add(Math.round(p[1]) * layers.grid.W + Math.round(p[0]));
  }
  stroke = { value, last: null, rows: new Set(), protect, box: null };
  strokeTo(d);
  return true;
}

function paintCell(cx, cy) {
  const b = Math.max(1, Math.round(num('brush') || 1)), lo = -Math.floor((b - 1) / 2);
  const { W, H, free, pix } = layers.grid;
  for (let dy = lo; dy < lo + b; dy++) {
    for (let dx = lo; dx < lo + b; dx++) {
      const x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= W || y >= H) continue;
      const i = y * W + x;
      if (stroke.protect.has(i) || free[i] === stroke.value) continue;
      free[i] = stroke.value;
      pix[i] = stroke.value ? FREE_PX : OBST_PX;
      stroke.rows.add(y);
      const bx = stroke.box;
      stroke.box = bx ? [Math.min(bx[0], x), Math.min(bx[1], y), Math.max(bx[2], x), Math.max(bx[3], y)] : [x, y, x, y];
    }
  }
}

function strokeTo(d) {
  const c = [Math.floor(d[0]), Math.floor(d[1])], from = stroke.last || c;
  const steps = Math.max(Math.abs(c[0] - from[0]), Math.abs(c[1] - from[1]), 1);
  for (let i = 0; i <= steps; i++) {
    paintCell(Math.round(from[0] + (c[0] - from[0]) * i / steps), Math.round(from[1] + (c[1] - from[1]) * i / steps));
  }
  stroke.last = c;
  if (stroke.box) {
    const [x0, y0, x1, y1] = stroke.box, grid = layers.grid;
    grid.ctx.putImageData(grid.img, 0, 0, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  }
  requestDraw();
}

function endStroke() {
  const s = stroke;
  stroke = null;
  if (!s || !s.rows.size) return;
  for (const y of s.rows) state.problem.map.grid[y] = gridRow(y);
  layers.grid.src = null; // the image no longer matches the last scene's bytes
  changed({ rescene: false });
}

// ---------------------------------------------------------------- hazards
function hazardModels() {
  return asList(state.problem.traps).filter((m) => m && m.model === 'hazards' && Array.isArray(m.hazards));
}

function addHazard(d) {
  const pv = num('hz-p'), r = num('hz-radius'), scene = app.scene;
  if (pv === null || r === null || pv < 0 || pv > 1 || r <= 0) { notice('A hazard needs p in [0, 1] and a positive radius.'); return; }
  let at;
  const n = fromD(d);
  if (geo.frame === 'cells') at = [Math.round(n[0]), Math.round(n[1])];
  else if (geo.frame === 'world') at = [round(n[0], 3), round(n[1], 3)];
  else if (geo.frame === 'lonlat') at = [round(n[0], 7), round(n[1], 7)];
  else { const i = nearestVertex(d); if (i < 0) return; at = i; }
  const lethality = { profile: $('hz-profile').value, radius: r };
  if (lethality.profile === 'exponential') lethality.scale = round(r / 3, 6);
  const list = asList(state.problem.traps);
  let m = list.find((x) => x && x.model === 'hazards' && Array.isArray(x.hazards));
  if (!m) { m = { model: 'hazards', hazards: [] }; list.push(m); }
  m.hazards.push({ at, p: pv, lethality });
  setTraps(list);
  if (scene) { // drawn at once; the next scene confirms it
    (scene.traps = scene.traps || []).push({ at: typeof at === 'number' ? scene.vertices[at] : at, radius: r, p: pv });
    updateLegend();
  }
  syncControls();
  changed();
}

function hazardRadius(h) { // a table profile reaches to its last distance
  const l = h.lethality || {};
  return l.radius !== undefined ? l.radius : Array.isArray(l.distances) && l.distances.length ? l.distances[l.distances.length - 1] : 0;
}

function removeHazard(d) {
  let best = null, bd = Infinity;
  for (const m of hazardModels()) {
    m.hazards.forEach((h, i) => {
      const c = toD(h.at), dist = Math.hypot(c[0] - d[0], c[1] - d[1]);
      const reach = Math.max(lenD(hazardRadius(h)), 10 / view.s);
      if (dist <= reach && dist < bd) { bd = dist; best = { m, i, h }; }
    });
  }
  if (!best) { notice('No hazard of the problem here: click inside a hazard you added.'); return; }
  best.m.hazards.splice(best.i, 1);
  let list = asList(state.problem.traps);
  // An empty "hazards" list makes ksurv panic (0.1.0), so the last hazard gives way to the
  // empty "fixed" model, or to nothing when other models remain.
  if (!best.m.hazards.length) list = list.length > 1 ? list.filter((x) => x !== best.m) : [{ model: 'fixed', traps: [] }];
  setTraps(list);
  const scene = app.scene;
  if (scene && scene.traps) {
    const c = toD(best.h.at);
    const j = scene.traps.findIndex((t) => { const e = toD(t.at); return Math.abs(e[0] - c[0]) < 1e-9 && Math.abs(e[1] - c[1]) < 1e-9; });
    if (j >= 0) scene.traps.splice(j, 1);
    updateLegend();
  }
  syncControls();
  changed();
}

// ---------------------------------------------------------------- pointer and keys
let drag = null;          // {kind: 'pan'|'marker'|'paint', ...}
let spaceDown = false;

const local = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };

function updateCursorClass(px, py) {
  canvas.className = `tool-${state.tool}`;
  if (drag) canvas.classList.add(drag.kind === 'pan' ? 'dragging' : 'painting');
  else if (spaceDown) canvas.classList.add('panning');
  else if (state.tool === 'move' && px !== undefined && hitMarker(px, py)) canvas.classList.add('over-marker');
}

function showCursor(d) {
  if (!app.scene) return;
  const n = fromD(d), f = geo.frame;
  $('cursor').textContent = f === 'cells' ? `cell ${Math.floor(d[0])}, ${Math.floor(d[1])}`
    : f === 'lonlat' ? `${n[0].toFixed(5)}°, ${n[1].toFixed(5)}°`
      : `${n[0].toFixed(2)}${f === 'world' ? ' m' : ''}, ${n[1].toFixed(2)}${f === 'world' ? ' m' : ''}`;
}

function onPointerDown(e) {
  if (!app.scene) return;
  const [px, py] = local(e), d = fromPx(px, py);
  canvas.focus({ preventScroll: true });
  const pan = e.button === 1 || (e.button === 0 && (state.tool === 'pan' || spaceDown));
  if (pan) drag = { kind: 'pan', x: px, y: py };
  else if (e.button !== 0) return;
  else if (state.tool === 'move') {
    const m = hitMarker(px, py);
    drag = m ? { kind: 'marker', which: m.which } : { kind: 'pan', x: px, y: py };
    if (m) app.dragMarker = { which: m.which, d: m.d };
  } else if (state.tool === 'paint' || state.tool === 'erase') {
    if (startStroke(d, state.tool === 'paint' ? 0 : 1)) drag = { kind: 'paint' };
  } else if (state.tool === 'hazard') addHazard(d);
  else if (state.tool === 'unhazard') removeHazard(d);
  if (drag) {
    e.preventDefault();
    try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* pointer already gone */ }
  }
  updateCursorClass(px, py);
}

function onPointerMove(e) {
  const [px, py] = local(e), d = fromPx(px, py);
  showCursor(d);
  if (!drag) { updateCursorClass(px, py); return; }
  if (drag.kind === 'pan') {
    view.tx += px - drag.x; view.ty += py - drag.y; drag.x = px; drag.y = py;
    view.fitted = false;
    requestDraw();
  } else if (drag.kind === 'marker') { app.dragMarker.d = d; requestDraw(); }
  else if (drag.kind === 'paint' && stroke) strokeTo(d);
}

function endDrag(e) {
  if (!drag) return;
  const kind = drag.kind;
  drag = null;
  if (kind === 'marker' && app.dragMarker) {
    const m = app.dragMarker;
    app.dragMarker = null;
    if (e.type !== 'pointercancel') dropMarker(m.which, m.d);
    requestDraw();
  } else if (kind === 'paint') endStroke();
  try { canvas.releasePointerCapture(e.pointerId); } catch (_) { /* not captured */ }
  updateCursorClass(...local(e));
}

export function wireEditing() {
  canvas.addEventListener('mousedown', (e) => { if (e.button === 1) e.preventDefault(); });
  canvas.addEventListener('contextmenu', (e) => { if (drag) e.preventDefault(); });
  canvas.addEventListener('pointerdown', onPointerDown);
  canvas.addEventListener('pointermove', onPointerMove);
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('pointerleave', () => { if (!drag) $('cursor').textContent = ''; });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const [px, py] = local(e);
    const dy = e.deltaMode === 1 ? e.deltaY * 16 : e.deltaMode === 2 ? e.deltaY * 400 : e.deltaY;
    zoomAt(px, py, Math.exp(-clamp(dy, -300, 300) * 0.0015));
  }, { passive: false });

  const typing = (t) => t && (t.tagName === 'INPUT' || t.tagName === 'SELECT' || t.tagName === 'TEXTAREA');
  window.addEventListener('keydown', (e) => {
    if (e.code === 'Space' && !typing(e.target) && !e.repeat) {
      if (e.target === document.body || e.target === canvas) e.preventDefault();
      spaceDown = true; updateCursorClass();
    } else if (e.key === 'Escape' && planning()) cancelPlan();
  });
  window.addEventListener('keyup', (e) => { if (e.code === 'Space') { spaceDown = false; updateCursorClass(); } });

  document.querySelectorAll('input[name=tool]').forEach((el) => el.addEventListener('change', () => {
    if (!el.checked) return;
    state.tool = el.value;
    if ((el.value === 'paint' || el.value === 'erase') && app.scene && !ensureEditable()) {
      notice('Obstacles can be painted on cell grids only.');
    }
    updateCursorClass();
  }));
}
