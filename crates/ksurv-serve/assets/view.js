/* ksurv serve — view.js: the map's <canvas>. The view transform (drawing units → pixels), fit,
 * resize, zoom, and drawing: the map (grid image or graph), traps, routes on their lanes, a
 * sampled realisation and the start/goal markers. draw() is one full redraw; requestDraw() asks
 * for one at the next frame. Each full redraw's time is kept as timings.draw_ms.
 */
import { $, app, clamp, GOAL_COLOUR, round, START_COLOUR, state, timings } from './core.js';
import { geo, layers, lenD, markers, routeOfRobot, toD } from './scene.js';

export const canvas = $('map');
const ctx = canvas.getContext('2d');

/** px = D·s + t; cw, ch: canvas size in CSS pixels; needFit: fit when the next scene comes;
 * fitted: the view is the fitted one (kept fitted on resize); flush: end each full redraw with a
 * one-pixel read-back, so that draw_ms includes the rasterisation the browser would otherwise
 * defer to the next frame (the benchmark sets it). */
export const view = { s: 1, tx: 0, ty: 0, cw: 1, ch: 1, dpr: 1, needFit: true, fitted: false, flush: false };
export const toPx = (d) => [d[0] * view.s + view.tx, d[1] * view.s + view.ty];
export const fromPx = (x, y) => [(x - view.tx) / view.s, (y - view.ty) / view.s];

export function fit() {
  const [x0, y0, x1, y1] = geo.bounds;
  // room for the tool bar above and the legend below
  const padTop = 52, pad = 16, padBottom = Math.max(pad, $('legend').offsetHeight + 14);
  const w = Math.max(x1 - x0, 1e-9), h = Math.max(y1 - y0, 1e-9);
  view.s = Math.max(1e-9, Math.min((view.cw - 2 * pad) / w, (view.ch - padTop - padBottom) / h));
  view.tx = (view.cw - w * view.s) / 2 - x0 * view.s;
  view.ty = padTop + (view.ch - padTop - padBottom - h * view.s) / 2 - y0 * view.s;
  view.fitted = true;
  requestDraw();
}

export function resize() {
  const r = canvas.getBoundingClientRect();
  const dpr = window.devicePixelRatio || 1;
  const cw = Math.max(1, r.width), ch = Math.max(1, r.height);
  // keep the centre in place
  view.tx += (cw - view.cw) / 2; view.ty += (ch - view.ch) / 2;
  Object.assign(view, { cw, ch, dpr });
  canvas.width = Math.round(cw * dpr); canvas.height = Math.round(ch * dpr);
  if ((view.needFit || view.fitted) && app.scene) { view.needFit = false; fit(); }
  draw(); // at once: resizing the canvas cleared it
}

export function zoomAt(px, py, factor) {
  const s = clamp(view.s * factor, 1e-6, 1e12);
  const f = s / view.s;
  view.tx = px - (px - view.tx) * f; view.ty = py - (py - view.ty) * f; view.s = s;
  view.fitted = false;
  requestDraw();
}

// ---------------------------------------------------------------- drawing
let drawQueued = false;

export function requestDraw() {
  if (drawQueued) return;
  drawQueued = true;
  requestAnimationFrame(() => { drawQueued = false; draw(); });
}

export function draw() {
  const t0 = performance.now();
  const { dpr, s, tx, ty, cw, ch } = view;
  const scene = app.scene, grid = layers.grid;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = '#f1f1ed';
  ctx.fillRect(0, 0, cw, ch);
  if (!scene) return;
  if (grid) {
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(grid.canvas, tx, ty, grid.W * s, grid.H * s);
    ctx.strokeStyle = '#b9bbb5'; ctx.lineWidth = 1;
    ctx.strokeRect(tx - 0.5, ty - 0.5, grid.W * s + 1, grid.H * s + 1);
  } else {
    const [x0, y0, x1, y1] = geo.bounds;
    ctx.fillStyle = '#fdfdfb';
    ctx.fillRect(x0 * s + tx, y0 * s + ty, (x1 - x0) * s, (y1 - y0) * s);
  }
  if (layers.graphPath) {
    const vertexD = layers.vertexD;
    ctx.setTransform(dpr * s, 0, 0, dpr * s, dpr * tx, dpr * ty);
    ctx.lineWidth = 1.1 / s; ctx.strokeStyle = '#8d9198'; ctx.lineCap = 'round';
    ctx.stroke(layers.graphPath);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (scene.kind === 'graph' && vertexD.length / 2 <= 4000) { // small explicit graphs: their vertices too
      ctx.fillStyle = '#6b7078'; ctx.beginPath();
      for (let i = 0; i < vertexD.length; i += 2) circle(ctx, vertexD[i] * s + tx, vertexD[i + 1] * s + ty, 2);
      ctx.fill();
    }
  }
  drawTraps(scene);
  drawRoutes();
  if (state.sample) drawSample();
  drawMarkers();
  if (view.flush) ctx.getImageData(0, 0, 1, 1);
  timings.draw_ms = performance.now() - t0;
}

const visible = (x, y, r) => x + r >= 0 && y + r >= 0 && x - r <= view.cw && y - r <= view.ch;
const circle = (p, x, y, r) => { p.moveTo(x + r, y); p.arc(x, y, r, 0, 2 * Math.PI); };

function drawTraps(scene) {
  const buckets = new Map();
  for (const t of scene.traps || []) {
    const [x, y] = toPx(toD(t.at));
    const r = Math.max(lenD(t.radius || 0) * view.s, 2);
    if (!visible(x, y, r)) continue;
    // one path per opacity step (opacity by p), not one fill per trap
    const key = Math.round(clamp(0.07 + 0.45 * (t.p || 0) * (t.peak || 1), 0.07, 0.55) * 40);
    if (!buckets.has(key)) buckets.set(key, new Path2D());
    circle(buckets.get(key), x, y, r);
  }
  ctx.strokeStyle = 'rgba(170, 70, 0, 0.55)'; ctx.lineWidth = 1;
  for (const [key, p] of buckets) { ctx.fillStyle = `rgba(213, 94, 0, ${key / 40})`; ctx.fill(p); ctx.stroke(p); }
  const r = Math.max(2.5, Math.min(view.s * 0.35, 6));
  for (const vt of scene.vertex_traps || []) {
    ctx.fillStyle = `rgba(213, 94, 0, ${clamp(0.25 + 0.6 * (vt.p || 0), 0.25, 0.85)})`;
    ctx.beginPath();
    for (const v of vt.vertices || []) { const [x, y] = toPx(toD(v)); if (visible(x, y, r)) circle(ctx, x, y, r); }
    ctx.fill();
  }
}

/** A route in pixels on its lanes: points closer than 3 px are merged (so that the lanes
 * follow the route's shape, not the jitter of short edges), then each point is moved along
 * the mean normal of its two segments by their mean lane offset. */
function lanePolyline(r) {
  const pts = r.d.map(toPx);
  if (pts.length < 2) return pts.length ? [pts[0], pts[0]] : [];
  const keep = [0];
  for (let i = 1; i < pts.length; i++) {
    const q = pts[keep[keep.length - 1]];
    if (i === pts.length - 1 || Math.hypot(pts[i][0] - q[0], pts[i][1] - q[1]) >= 3) keep.push(i);
  }
  const segs = [];
  for (let j = 0; j + 1 < keep.length; j++) {
    const p = pts[keep[j]], q = pts[keep[j + 1]];
    const L = Math.hypot(q[0] - p[0], q[1] - p[1]) || 1;
    segs.push({ nx: -(q[1] - p[1]) / L, ny: (q[0] - p[0]) / L, o: r.off[keep[j]] || 0 });
  }
  return keep.map((i, j) => {
    const a = segs[j - 1], b = segs[j];
    const ss = [a, b].filter(Boolean);
    let x = 0, y = 0;
    for (const sg of ss) { x += sg.nx * sg.o; y += sg.ny * sg.o; }
    return [pts[i][0] + x / ss.length, pts[i][1] + y / ss.length];
  });
}

function strokePolyline(pts) {
  ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
  ctx.stroke();
}

function drawRoutes() {
  const routes = app.routes, hoverRoute = app.hoverRoute;
  if (!routes.length) return;
  ctx.lineJoin = 'round'; ctx.lineCap = 'round';
  const dim = state.status === 'planning' ? 0.55 : 1;
  const lanes = new Map(routes.map((r) => [r, lanePolyline(r)]));
  for (const r of routes) {
    ctx.globalAlpha = hoverRoute && hoverRoute !== r ? 0.25 : dim;
    ctx.setLineDash([]);
    ctx.strokeStyle = 'rgba(255,255,255,0.9)'; ctx.lineWidth = r.width + 2;
    strokePolyline(lanes.get(r));
    ctx.strokeStyle = r.colour; ctx.lineWidth = r.width;
    ctx.setLineDash(r.dash.map((x) => x * Math.max(1, r.width / 3)));
    strokePolyline(lanes.get(r));
  }
  ctx.setLineDash([]);
  ctx.globalAlpha = dim;
  ctx.font = '600 12px system-ui, sans-serif';
  ctx.textAlign = 'center'; ctx.textBaseline = 'middle';
  routes.forEach((r, i) => {
    if (!r.d.length) return;
    const lane = lanes.get(r);
    const [x, y] = lane[Math.floor((lane.length - 1) * (i + 1) / (routes.length + 1))];
    const text = `×${r.robots.length}`, w = ctx.measureText(text).width + 8;
    ctx.fillStyle = 'rgba(255,255,255,0.94)'; ctx.strokeStyle = r.colour; ctx.lineWidth = 2;
    ctx.beginPath(); ctx.rect(x - w / 2, y - 8, w, 16); ctx.fill(); ctx.stroke();
    ctx.fillStyle = '#23262b'; ctx.fillText(text, x, y + 0.5);
  });
  ctx.globalAlpha = 1;
}

/** Where robot i's route first meets a trap of the sample (drawing units), or its middle. */
function lossPoint(r) {
  const traps = state.sample.traps || [];
  const key = (p) => `${round(p[0], 6)},${round(p[1], 6)}`;
  const sets = traps.filter((t) => t.vertices).map((t) => new Set(t.vertices.map(key)));
  const discs = traps.filter((t) => t.at).map((t) => ({ c: toD(t.at), r: lenD(t.radius || 0) }));
  for (let i = 0; i < r.d.length; i++) {
    const p = r.d[i];
    if (discs.some((t) => Math.hypot(p[0] - t.c[0], p[1] - t.c[1]) <= t.r + 1e-9)) return p;
    if (sets.length && r.coords[i] && sets.some((s) => s.has(key(r.coords[i])))) return p;
  }
  return r.d[Math.floor(r.d.length / 2)];
}

function drawSample() {
  const smp = state.sample;
  ctx.strokeStyle = '#c4161c'; ctx.fillStyle = 'rgba(215, 25, 28, 0.22)'; ctx.lineWidth = 1.5;
  for (const t of smp.traps || []) {
    ctx.beginPath();
    if (t.at) {
      const [x, y] = toPx(toD(t.at));
      circle(ctx, x, y, Math.max(lenD(t.radius || 0) * view.s, 3)); ctx.fill(); ctx.stroke();
    } else if (t.vertices) {
      for (const v of t.vertices) { const [x, y] = toPx(toD(v)); circle(ctx, x, y, Math.max(3, Math.min(view.s * 0.45, 7))); }
      ctx.fillStyle = 'rgba(215, 25, 28, 0.7)'; ctx.fill(); ctx.fillStyle = 'rgba(215, 25, 28, 0.22)';
    }
  }
  const lost = new Map();
  (smp.arrived || []).forEach((ok, i) => {
    const r = routeOfRobot(i);
    if (ok || !r || !r.d.length) return;
    const p = lossPoint(r), k = `${p[0]},${p[1]}`;
    const e = lost.get(k) || { p, n: 0 };
    e.n++; lost.set(k, e);
  });
  ctx.font = '700 12px system-ui, sans-serif'; ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
  for (const { p, n } of lost.values()) {
    const [x, y] = toPx(p);
    for (const [w, c] of [[6, '#ffffff'], [3, '#b3000c']]) {
      ctx.strokeStyle = c; ctx.lineWidth = w; ctx.lineCap = 'round';
      ctx.beginPath(); ctx.moveTo(x - 7, y - 7); ctx.lineTo(x + 7, y + 7); ctx.moveTo(x + 7, y - 7); ctx.lineTo(x - 7, y + 7); ctx.stroke();
    }
    if (n > 1) {
      ctx.lineWidth = 3; ctx.strokeStyle = '#fff'; ctx.strokeText(`✕${n}`, x + 10, y);
      ctx.fillStyle = '#b3000c'; ctx.fillText(`✕${n}`, x + 10, y);
    }
  }
}

function drawMarkers() {
  const dragMarker = app.dragMarker;
  for (const m of markers()) {
    const d = dragMarker && dragMarker.which === m.which ? dragMarker.d : m.d;
    const [x, y] = toPx(d);
    ctx.lineWidth = 2.5; ctx.strokeStyle = '#ffffff';
    ctx.fillStyle = m.which === 'start' ? START_COLOUR : GOAL_COLOUR;
    ctx.beginPath(); ctx.arc(x, y, 9, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.fillStyle = '#ffffff'; ctx.font = '700 10px system-ui, sans-serif'; ctx.textAlign = 'center'; ctx.textBaseline = 'middle';
    ctx.fillText(m.which === 'start' ? 'S' : 'G', x, y + 0.5);
  }
}
