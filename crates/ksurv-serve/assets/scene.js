/* ksurv serve — scene.js: the scene (POST /api/scene) in drawing units. The geometry that maps
 * the map's notation to drawing units and back, the drawable layers made from a scene (the grid
 * as an image, a graph's edges as one path), the plan's distinct routes with their colours and
 * lanes, and the start and goal markers. Nothing here touches the page's canvas.
 */
import { app, DASHES, EARTH_M_PER_DEG, FREE_RGB, OBST_RGB, PALETTE } from './core.js';

// ---------------------------------------------------------------- geometry
export const geo = { frame: 'cells', W: 0, H: 0, x0: 0, y0: 0, res: 1, c: 1, ox: 0, oy: 0, bounds: [0, 0, 1, 1] };

/** The drawable layers of the scene: `grid` {W, H, free: Uint8Array, canvas, ctx, img, pix:
 * Uint32Array, src}, `graphPath` (Path2D of all edges in drawing units) and `vertexD`
 * (Float64Array of vertex drawing coordinates x, y, x, y, ...). */
export const layers = { grid: null, graphPath: null, vertexD: null };

function setupGeometry(sc) {
  const g = { frame: sc.frame, W: 0, H: 0, x0: 0, y0: 0, res: 1, c: 1, ox: 0, oy: 0, bounds: [0, 0, 1, 1] };
  if (sc.grid) {
    g.W = sc.grid.width; g.H = sc.grid.height;
    if (sc.frame === 'world') { g.res = sc.grid.resolution || 1; [g.x0, g.y0] = sc.grid.origin || [0, 0]; }
  } else if (sc.bounds) {
    const [minx, miny, maxx, maxy] = sc.bounds;
    if (sc.frame === 'lonlat') g.c = Math.cos(((miny + maxy) / 2) * Math.PI / 180);
    g.ox = minx * g.c; g.oy = -maxy;
  }
  Object.assign(geo, g);
  // Drawing bounds: the grid, cropped to the scene's bounds when those are smaller.
  let b = sc.grid ? [0, 0, g.W, g.H] : null;
  if (sc.bounds && sc.bounds.every(Number.isFinite)) {
    const a = toD([sc.bounds[0], sc.bounds[1]]), c = toD([sc.bounds[2], sc.bounds[3]]);
    const h = sc.grid ? 0.5 : 0;
    const bb = [Math.min(a[0], c[0]) - h, Math.min(a[1], c[1]) - h, Math.max(a[0], c[0]) + h, Math.max(a[1], c[1]) + h];
    if (bb[2] > bb[0] && bb[3] > bb[1]) b = b ? [Math.max(b[0], bb[0]), Math.max(b[1], bb[1]), Math.min(b[2], bb[2]), Math.min(b[3], bb[3])] : bb;
  }
  geo.bounds = b && b[2] > b[0] && b[3] > b[1] ? b : [0, 0, Math.max(1, g.W), Math.max(1, g.H)];
  const grid = layers.grid;
  if (sc.grid && grid) {
    // As the SVG does: crop to the free cells (and a margin) when they fill little of the grid,
    // as on ROS maps that are mostly unknown space.
    let lx = Infinity, ly = Infinity, hx = -1, hy = -1;
    for (let y = 0, i = 0; y < grid.H; y++) {
      for (let x = 0; x < grid.W; x++, i++) {
        if (grid.free[i]) { if (x < lx) lx = x; if (x > hx) hx = x; if (y < ly) ly = y; if (y > hy) hy = y; }
      }
    }
    if (hx >= 0 && (hx - lx + 1) * (hy - ly + 1) < 0.6 * grid.W * grid.H) {
      geo.bounds = [Math.max(0, lx - 3), Math.max(0, ly - 3), Math.min(grid.W, hx + 4), Math.min(grid.H, hy + 4)];
    }
  }
}

/** Notation point (or vertex id) → drawing units. */
export function toD(p) {
  if (typeof p === 'number') p = app.scene && app.scene.vertices ? app.scene.vertices[p] : [0, 0];
  switch (geo.frame) {
    case 'cells': return [p[0] + 0.5, p[1] + 0.5];
    case 'world': return [(p[0] - geo.x0) / geo.res, geo.H - (p[1] - geo.y0) / geo.res];
    case 'lonlat': return [p[0] * geo.c - geo.ox, -p[1] - geo.oy];
    default: return [p[0] - geo.ox, -p[1] - geo.oy];
  }
}
/** Drawing units → notation point (continuous). */
export function fromD(d) {
  switch (geo.frame) {
    case 'cells': return [d[0] - 0.5, d[1] - 0.5];
    case 'world': return [geo.x0 + d[0] * geo.res, geo.y0 + (geo.H - d[1]) * geo.res];
    case 'lonlat': return [(d[0] + geo.ox) / geo.c, -(d[1] + geo.oy)];
    default: return [d[0] + geo.ox, -(d[1] + geo.oy)];
  }
}
/** A length of the map (cells, metres) in drawing units. */
export const lenD = (r) => (geo.frame === 'world' ? r / geo.res : geo.frame === 'lonlat' ? r / EARTH_M_PER_DEG : r);
export const unitName = () => (geo.frame === 'cells' ? 'cells' : geo.frame === 'plane' ? 'units' : 'm');

// ---------------------------------------------------------------- scene → drawable layers
const packRGB = (rgb) => new Uint32Array(new Uint8ClampedArray([...rgb, 255]).buffer)[0];
export const FREE_PX = packRGB(FREE_RGB), OBST_PX = packRGB(OBST_RGB);

/** The n bytes of base64 text `b64` (zeros past its end). */
function decodeBytes(b64, n) {
  if (typeof Uint8Array.fromBase64 === 'function') { // several times faster than atob on big grids
    const bytes = Uint8Array.fromBase64(b64);
    if (bytes.length === n) return bytes;
    const out = new Uint8Array(n);
    out.set(bytes.subarray(0, n));
    return out;
  }
  const bin = atob(b64), out = new Uint8Array(n);
  for (let i = 0, m = Math.min(bin.length, n); i < m; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function buildGrid(g) {
  const old = layers.grid;
  if (old && old.src === g.free && old.W === g.width && old.H === g.height) return;
  const W = g.width, H = g.height, free = decodeBytes(g.free, W * H);
  const off = document.createElement('canvas');
  off.width = W; off.height = H;
  const octx = off.getContext('2d'), img = octx.createImageData(W, H);
  const pix = new Uint32Array(img.data.buffer);
  for (let i = 0; i < free.length; i++) pix[i] = free[i] ? FREE_PX : OBST_PX;
  octx.putImageData(img, 0, 0);
  layers.grid = { W, H, free, canvas: off, ctx: octx, img, pix, src: g.free };
}

function buildGraph(sc) {
  layers.graphPath = null; layers.vertexD = null;
  if (!sc.vertices || !sc.vertices.length) return;
  const v = sc.vertices, e = sc.edges || [], p = new Path2D();
  const vertexD = new Float64Array(v.length * 2);
  for (let i = 0; i < v.length; i++) vertexD.set(toD(v[i]), 2 * i);
  for (let i = 0; i + 1 < e.length; i += 2) {
    const a = e[i] * 2, b = e[i + 1] * 2;
    p.moveTo(vertexD[a], vertexD[a + 1]); p.lineTo(vertexD[b], vertexD[b + 1]);
  }
  layers.graphPath = p; layers.vertexD = vertexD;
}

/** Makes the layers and the geometry of scene `sc` (already app.scene). */
export function buildLayers(sc) {
  if (sc.grid) buildGrid(sc.grid); else layers.grid = null;
  setupGeometry(sc);
  if (sc.kind !== 'grid') buildGraph(sc); else { layers.graphPath = null; layers.vertexD = null; }
}

// ---------------------------------------------------------------- routes of a plan
/** app.routes from app.plan: one entry per distinct route, its robots, colour, dash, width,
 * drawing points and, per segment, its lane offset in pixels. */
export function buildRoutes() {
  const routes = [];
  app.routes = routes;
  const plan = app.plan;
  if (!plan || !plan.paths) return;
  const byKey = new Map();
  plan.paths.forEach((p, i) => {
    const key = (p.vertices || []).join(',') || JSON.stringify(p.coords);
    let r = byKey.get(key);
    if (!r) {
      r = { key, robots: [], ids: p.vertices || [], coords: p.coords || [], survival: p.survival, length: p.length };
      byKey.set(key, r); routes.push(r);
    }
    r.robots.push(p.robot !== undefined ? p.robot : i);
  });
  routes.sort((a, b) => b.robots.length - a.robots.length || a.robots[0] - b.robots[0]);
  routes.forEach((r, i) => {
    r.colour = PALETTE[i % PALETTE.length];
    r.dash = DASHES[Math.floor(i / PALETTE.length) % DASHES.length];
    r.d = r.coords.map(toD);
    r.width = Math.min(2.5 + 1.8 * (r.robots.length - 1), 14);
  });
  // Lanes: a segment that several routes share is drawn as side-by-side lanes (pixel offsets,
  // signed by the segment's direction so that every route agrees on the sides).
  const segKey = (a, b) => (a < b ? `${a}-${b}` : `${b}-${a}`);
  const uses = new Map();
  for (const r of routes) {
    for (let i = 0; i + 1 < r.ids.length; i++) {
      const k = segKey(r.ids[i], r.ids[i + 1]);
      const u = uses.get(k) || [];
      if (!u.includes(r)) u.push(r);
      uses.set(k, u);
    }
  }
  for (const r of routes) {
    r.off = [];
    for (let i = 0; i + 1 < r.ids.length; i++) {
      const u = uses.get(segKey(r.ids[i], r.ids[i + 1]));
      if (u.length < 2) { r.off.push(0); continue; }
      const total = u.reduce((a, x) => a + x.width + 1, -1);
      let o = -total / 2;
      for (const x of u) { if (x === r) { o += x.width / 2; break; } o += x.width + 1; }
      r.off.push(r.ids[i] < r.ids[i + 1] ? o : -o);
    }
  }
}
export const routeOfRobot = (i) => app.routes.find((r) => r.robots.includes(i));

/** Distinct start and goal markers: [{which: 'start'|'goal', p: notation, d: drawing}]. */
export function markers() {
  const scene = app.scene;
  if (!scene || !scene.robots) return [];
  const out = [], seen = new Set();
  for (const which of ['goal', 'start']) {
    for (const r of scene.robots) {
      const p = r[which], k = `${which}:${JSON.stringify(p)}`;
      if (p === undefined || p === null || seen.has(k)) continue;
      seen.add(k);
      out.push({ which, p, d: toD(p) });
    }
  }
  return out;
}

/** The vertex index nearest drawing point d on a graph scene, or -1. */
export function nearestVertex(d) {
  const vertexD = layers.vertexD;
  if (!vertexD) return -1;
  let best = -1, bd = Infinity;
  for (let i = 0; i < vertexD.length; i += 2) {
    const e = (vertexD[i] - d[0]) ** 2 + (vertexD[i + 1] - d[1]) ** 2;
    if (e < bd) { bd = e; best = i / 2; }
  }
  return best;
}
