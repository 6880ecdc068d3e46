/* ksurv serve — the planner page.
 *
 * Plain browser JavaScript (ES2020, no framework, nothing loaded from outside). It keeps one
 * ksurv problem (map, traps, robots, k) and the planner options, asks the local server for the
 * scene to draw (POST /api/scene) and for a plan (POST /api/plan/stream, server-sent events read
 * from the fetch body), and draws map, traps, start/goal markers and routes on a <canvas>.
 * Every edit (controls, dragged markers, painted obstacles, hazards) replans after 250 ms, the
 * previous request aborted. The API is described in the server's contract (api-contract.md).
 *
 * Coordinates: "notation" is the map's own vertex notation (cells [x,y] y down; ROS metres y up;
 * OSM [lon,lat]; plane [x,y] y up). "Drawing" units (D) are y-down: one unit per cell on grids,
 * x = lon·cos(lat0), y = −lat on OSM maps, shifted so the map's corner is near 0. The view maps
 * D to canvas pixels: px = D·s + t.
 *
 * Test hooks: window.ksurv = {state, scene, plan, toCanvas(xy), fromCanvas(clientX, clientY)}.
 */
'use strict';

(() => {
  // ---------------------------------------------------------------- constants and helpers
  // Okabe–Ito colours, ordered so that neighbouring routes differ strongly; green and red are
  // kept for the start and goal markers and come last.
  const PALETTE = ['#0072B2', '#E69F00', '#CC79A7', '#56B4E9', '#000000', '#F0E442', '#009E73', '#D55E00'];
  const DASHES = [[], [10, 5], [3, 4]];
  const START_COLOUR = '#1a9850';
  const GOAL_COLOUR = '#d7191c';
  const FREE_RGB = [253, 253, 251];
  const OBST_RGB = [72, 76, 82];
  const DEBOUNCE_MS = 250;
  const PROGRESS_AFTER_MS = 300;
  const HASH_LIMIT = 6000;
  const EARTH_M_PER_DEG = 6371008.8 * Math.PI / 180;

  const $ = (id) => document.getElementById(id);
  const clone = (x) => JSON.parse(JSON.stringify(x));
  const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));
  const round = (x, d) => { const f = 10 ** d; return Math.round(x * f) / f; };
  const asList = (t) => (Array.isArray(t) ? t : t ? [t] : []);
  const fmtP = (p) => (p > 0 && p < 0.001 ? p.toExponential(2) : String(round(p, 6)));

  const canvas = $('map');
  const ctx = canvas.getContext('2d');

  // ---------------------------------------------------------------- state
  const state = {
    problem: null,          // the problem being edited (ksurv problem JSON)
    name: '',               // what it was opened from
    options: { method: 'heuristic', generate: 'penalty', candidates: 100, seed: 1 },
    auto: true,             // replan on every change
    tool: 'move',
    status: 'planning',     // ready | planning | error | cancelled
    error: '',
    planProblem: null,      // the problem the shown plan was made for
    sampleSeed: 0,
    sample: null,           // last /api/sample answer
    progress: null,         // last progress event
    planned: false,         // the first plan was asked for (it is one plain POST /api/plan)
  };
  let scene = null;         // last /api/scene answer
  let plan = null;          // last plan (PLAN JSON)
  let routes = [];          // distinct routes of the plan, see buildRoutes
  let examples = [];

  // ---------------------------------------------------------------- HTTP
  class HttpError extends Error {
    constructor(message, status, retryAfter) { super(message); this.status = status; this.retryAfter = retryAfter; }
  }

  async function httpError(res) {
    let msg = `${res.status} ${res.statusText}`;
    try {
      const text = await res.text();
      try { const j = JSON.parse(text); if (j && j.error) msg = String(j.error); else if (text) msg = text; }
      catch (_) { if (text) msg = text.slice(0, 500); }
    } catch (_) { /* body unreadable: keep the status line */ }
    const ra = Number(res.headers.get('Retry-After'));
    return new HttpError(msg, res.status, Number.isFinite(ra) ? ra : null);
  }

  async function request(path, body, signal, accept) {
    const init = body === undefined ? {} : {
      method: 'POST', body: JSON.stringify(body), signal,
      headers: { 'Content-Type': 'application/json', ...(accept ? { Accept: accept } : {}) },
    };
    const res = await fetch(path, init);
    if (!res.ok) throw await httpError(res);
    return res;
  }
  const post = (path, body, signal) => request(path, body, signal);
  const postJson = async (path, body, signal) => (await request(path, body, signal)).json();
  const getJson = async (path) => (await request(path)).json();

  /** POST /api/plan/stream; calls onProgress(data) per progress event; resolves to the plan. */
  async function streamPlan(body, signal, onProgress) {
    const res = await request('/api/plan/stream', body, signal, 'text/event-stream');
    const reader = res.body.getReader();
    const decoder = new TextDecoder();
    let buf = '';
    const handle = (block) => {
      let event = 'message';
      const data = [];
      for (const line of block.split('\n')) {
        if (line === '' || line.startsWith(':')) continue; // blank or comment
        const m = /^([^:]*):? ?(.*)$/.exec(line);
        if (m[1] === 'event') event = m[2]; else if (m[1] === 'data') data.push(m[2]);
      }
      if (!data.length) return null;
      const payload = JSON.parse(data.join('\n'));
      if (event === 'progress') onProgress(payload);
      if (event === 'error') throw new HttpError(payload.error || 'plan failed', 0, null);
      return event === 'result' ? payload : null;
    };
    for (;;) {
      const { value, done } = await reader.read();
      if (value) buf += decoder.decode(value, { stream: true });
      if (done) buf += decoder.decode();
      buf = buf.replace(/\r\n?/g, '\n');
      let cut;
      while ((cut = buf.indexOf('\n\n')) >= 0) {
        const block = buf.slice(0, cut);
        buf = buf.slice(cut + 2);
        const result = handle(block);
        if (result) { reader.cancel().catch(() => {}); return result; }
      }
      if (done) {
        const result = buf.trim() ? handle(buf) : null;
        if (result) return result;
        throw new HttpError('the plan stream ended without a result', 0, null);
      }
    }
  }

  // ---------------------------------------------------------------- geometry
  const geo = { frame: 'cells', W: 0, H: 0, x0: 0, y0: 0, res: 1, c: 1, ox: 0, oy: 0, bounds: [0, 0, 1, 1] };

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
  function toD(p) {
    if (typeof p === 'number') p = scene && scene.vertices ? scene.vertices[p] : [0, 0];
    switch (geo.frame) {
      case 'cells': return [p[0] + 0.5, p[1] + 0.5];
      case 'world': return [(p[0] - geo.x0) / geo.res, geo.H - (p[1] - geo.y0) / geo.res];
      case 'lonlat': return [p[0] * geo.c - geo.ox, -p[1] - geo.oy];
      default: return [p[0] - geo.ox, -p[1] - geo.oy];
    }
  }
  /** Drawing units → notation point (continuous). */
  function fromD(d) {
    switch (geo.frame) {
      case 'cells': return [d[0] - 0.5, d[1] - 0.5];
      case 'world': return [geo.x0 + d[0] * geo.res, geo.y0 + (geo.H - d[1]) * geo.res];
      case 'lonlat': return [(d[0] + geo.ox) / geo.c, -(d[1] + geo.oy)];
      default: return [d[0] + geo.ox, -(d[1] + geo.oy)];
    }
  }
  /** A length of the map (cells, metres) in drawing units. */
  const lenD = (r) => (geo.frame === 'world' ? r / geo.res : geo.frame === 'lonlat' ? r / EARTH_M_PER_DEG : r);
  const unitName = () => (geo.frame === 'cells' ? 'cells' : geo.frame === 'plane' ? 'units' : 'm');

  // ---------------------------------------------------------------- view
  const view = { s: 1, tx: 0, ty: 0, cw: 1, ch: 1, dpr: 1 };
  let needFit = true;
  const toPx = (d) => [d[0] * view.s + view.tx, d[1] * view.s + view.ty];
  const fromPx = (x, y) => [(x - view.tx) / view.s, (y - view.ty) / view.s];

  function fit() {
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

  function resize() {
    const r = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const cw = Math.max(1, r.width), ch = Math.max(1, r.height);
    // keep the centre in place
    view.tx += (cw - view.cw) / 2; view.ty += (ch - view.ch) / 2;
    Object.assign(view, { cw, ch, dpr });
    canvas.width = Math.round(cw * dpr); canvas.height = Math.round(ch * dpr);
    if ((needFit || view.fitted) && scene) { needFit = false; fit(); }
    draw(); // at once: resizing the canvas cleared it
  }

  function zoomAt(px, py, factor) {
    const s = clamp(view.s * factor, 1e-6, 1e12);
    const f = s / view.s;
    view.tx = px - (px - view.tx) * f; view.ty = py - (py - view.ty) * f; view.s = s;
    view.fitted = false;
    requestDraw();
  }

  // ---------------------------------------------------------------- scene → drawable layers
  let grid = null;          // {W, H, free: Uint8Array, canvas, ctx, img, pix: Uint32Array, src}
  let graphPath = null;     // Path2D of all edges in drawing units
  let vertexD = null;       // Float64Array of vertex drawing coordinates (x, y, x, y, ...)

  const packRGB = (rgb) => new Uint32Array(new Uint8ClampedArray([...rgb, 255]).buffer)[0];
  const FREE_PX = packRGB(FREE_RGB), OBST_PX = packRGB(OBST_RGB);

  function buildGrid(g) {
    if (grid && grid.src === g.free && grid.W === g.width && grid.H === g.height) return;
    const W = g.width, H = g.height, bin = atob(g.free), free = new Uint8Array(W * H);
    for (let i = 0, n = Math.min(bin.length, free.length); i < n; i++) free[i] = bin.charCodeAt(i);
    const off = document.createElement('canvas');
    off.width = W; off.height = H;
    const octx = off.getContext('2d'), img = octx.createImageData(W, H);
    const pix = new Uint32Array(img.data.buffer);
    for (let i = 0; i < free.length; i++) pix[i] = free[i] ? FREE_PX : OBST_PX;
    octx.putImageData(img, 0, 0);
    grid = { W, H, free, canvas: off, ctx: octx, img, pix, src: g.free };
  }

  function buildGraph(sc) {
    graphPath = null; vertexD = null;
    if (!sc.vertices || !sc.vertices.length) return;
    const v = sc.vertices, e = sc.edges || [], p = new Path2D();
    vertexD = new Float64Array(v.length * 2);
    for (let i = 0; i < v.length; i++) vertexD.set(toD(v[i]), 2 * i);
    for (let i = 0; i + 1 < e.length; i += 2) {
      const a = e[i] * 2, b = e[i + 1] * 2;
      p.moveTo(vertexD[a], vertexD[a + 1]); p.lineTo(vertexD[b], vertexD[b + 1]);
    }
    graphPath = p;
  }

  function setScene(sc) {
    const oldKey = scene ? `${scene.kind}/${scene.frame}/${JSON.stringify(scene.bounds)}` : '';
    scene = sc;
    if (sc.grid) buildGrid(sc.grid); else grid = null;
    setupGeometry(sc);
    if (sc.kind !== 'grid') buildGraph(sc); else { graphPath = null; vertexD = null; }
    if (oldKey !== `${sc.kind}/${sc.frame}/${JSON.stringify(sc.bounds)}`) needFit = true;
    updateLegend(); updateEditNote(); updateExports();
    if (needFit && view.cw > 1) { needFit = false; fit(); }
    if (plan) buildRoutes();
    draw();
  }

  // ---------------------------------------------------------------- routes of a plan
  function buildRoutes() {
    routes = [];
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
  const routeOfRobot = (i) => routes.find((r) => r.robots.includes(i));

  // ---------------------------------------------------------------- drawing
  let drawQueued = false;
  let hoverRoute = null;
  let dragMarker = null;    // {which, d} while a marker is dragged

  function requestDraw() {
    if (drawQueued) return;
    drawQueued = true;
    requestAnimationFrame(() => { drawQueued = false; draw(); });
  }

  function draw() {
    const { dpr, s, tx, ty, cw, ch } = view;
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
    if (graphPath) {
      ctx.setTransform(dpr * s, 0, 0, dpr * s, dpr * tx, dpr * ty);
      ctx.lineWidth = 1.1 / s; ctx.strokeStyle = '#8d9198'; ctx.lineCap = 'round';
      ctx.stroke(graphPath);
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      if (scene.kind === 'graph' && vertexD.length / 2 <= 4000) { // small explicit graphs: their vertices too
        ctx.fillStyle = '#6b7078'; ctx.beginPath();
        for (let i = 0; i < vertexD.length; i += 2) circle(ctx, vertexD[i] * s + tx, vertexD[i + 1] * s + ty, 2);
        ctx.fill();
      }
    }
    drawTraps();
    drawRoutes();
    if (state.sample) drawSample();
    drawMarkers();
  }

  const visible = (x, y, r) => x + r >= 0 && y + r >= 0 && x - r <= view.cw && y - r <= view.ch;
  const circle = (p, x, y, r) => { p.moveTo(x + r, y); p.arc(x, y, r, 0, 2 * Math.PI); };

  function drawTraps() {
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

  /** Distinct start and goal markers: [{which: 'start'|'goal', p: notation, d: drawing}]. */
  function markers() {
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

  function drawMarkers() {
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

  // ---------------------------------------------------------------- legend and notes
  function describeUniform(u) {
    if (!u) return '';
    const where = scene.kind === 'grid' ? 'cell' : 'vertex';
    if (u.radius !== undefined && u.radius !== null && !u.lethality && !u.profile) {
      return `disc traps at every ${where}, r = ${round(u.radius, 4)}, p = ${fmtP(u.p)}`;
    }
    const l = u.lethality || u;
    const prof = l.profile ? `${l.profile} lethality` : 'lethality';
    const r = l.radius !== undefined ? `, r = ${round(l.radius, 4)}` : '';
    const peak = l.peak !== undefined && l.peak !== null && l.peak !== 1 ? `, peak ${l.peak}` : '';
    return `hazard at every ${where}, ${prof}${r}${peak}, p = ${fmtP(u.p)}`;
  }

  function updateLegend() {
    const el = $('legend');
    if (!scene) { el.textContent = ''; return; }
    const parts = [`<span class="sw" style="background:${START_COLOUR}"></span>start <span class="sw" style="background:${GOAL_COLOUR};margin-left:8px"></span>goal`];
    if (scene.uniform) parts.push(escapeHtml(describeUniform(scene.uniform)));
    const nt = (scene.traps || []).length, nv = (scene.vertex_traps || []).length;
    if (nt) parts.push(`<span class="sw" style="background:rgba(213,94,0,0.45)"></span>${nt} trap${nt > 1 ? 's' : ''} / hazards drawn (opacity ∝ p)`);
    if (nv) parts.push(`<span class="sw" style="background:rgba(213,94,0,0.7)"></span>${nv} fixed trap${nv > 1 ? 's' : ''} over vertices`);
    el.innerHTML = parts.join('<br>');
  }

  function escapeHtml(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
  }

  /** A short message under the editing controls (not a server error). */
  function notice(msg) {
    const el = $('edit-note');
    el.textContent = msg;
    el.classList.add('notice');
    clearTimeout(notice.timer);
    notice.timer = setTimeout(() => { el.classList.remove('notice'); updateEditNote(); }, 4000);
  }

  function updateEditNote() {
    const el = $('edit-note');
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

  // ---------------------------------------------------------------- results panel
  function setStatus(s, error) {
    state.status = s;
    $('status').textContent = s;
    $('status').className = `status ${s}`;
    if (error !== undefined) { state.error = error; $('error').textContent = error; }
    $('survivability').classList.toggle('stale', s !== 'ready');
    if (s !== 'planning') hideProgress();
    requestDraw();
  }

  function renderResults() {
    const tbody = $('routes').querySelector('tbody');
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
    for (const r of routes) {
      const tr = document.createElement('tr');
      const robots = r.robots.length > 6 ? `${r.robots.slice(0, 5).join(', ')}, …` : r.robots.join(', ');
      tr.innerHTML = `<td><span class="sw" style="background:${r.colour}"></span></td>` +
        `<td title="robots ${r.robots.join(', ')}">×${r.robots.length} <span class="muted">(${robots})</span></td>` +
        `<td>${Number(r.survival).toFixed(4)}</td><td>${Number(r.length).toFixed(1)} ${unitName()}</td>`;
      tr.addEventListener('mouseenter', () => { hoverRoute = r; tr.classList.add('hover'); requestDraw(); });
      tr.addEventListener('mouseleave', () => { hoverRoute = null; tr.classList.remove('hover'); requestDraw(); });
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

  function updateButtons() { $('sample').disabled = $('monte-carlo').disabled = !plan; updateExports(); }
  function updateExports() {
    $('export-plan').disabled = !plan;
    $('export-geojson').disabled = !(scene && scene.frame === 'lonlat' && plan);
  }

  // ---------------------------------------------------------------- progress
  let progressTimer = null;
  function startProgress() {
    clearTimeout(progressTimer);
    state.progress = null;
    progressTimer = setTimeout(() => { $('progress').classList.remove('hidden'); renderProgress(); }, PROGRESS_AFTER_MS);
  }
  function hideProgress() { clearTimeout(progressTimer); $('progress').classList.add('hidden'); }
  function renderProgress() {
    const p = state.progress || {}, has = (x) => x !== null && x !== undefined;
    const frac = has(p.fraction) ? p.fraction : null, fill = $('progress-fill');
    $('progress-text').textContent = (p.stage || 'planning…') + (frac === null ? '' : ` ${Math.round(frac * 100)}%`) +
      (has(p.best) ? ` · best ${Number(p.best).toFixed(4)}` : '') + (has(p.bound) ? ` · bound ${Number(p.bound).toFixed(4)}` : '') +
      (p.elapsed_ms ? ` · ${(p.elapsed_ms / 1000).toFixed(1)} s` : '');
    fill.classList.toggle('indeterminate', frac === null);
    fill.style.width = frac === null ? '' : `${clamp(frac, 0, 1) * 100}%`;
  }

  // ---------------------------------------------------------------- planning
  let planCtl = null;
  let debounce = null;
  let sceneDirty = true;

  function planOptions() {
    const o = {};
    for (const [k, v] of Object.entries(state.options)) if (v !== null && v !== undefined && v !== '') o[k] = v;
    return o;
  }

  /** The problem or options changed: save the URL state, redraw, replan after the debounce. */
  function changed({ rescene = true, immediate = false } = {}) {
    if (rescene) sceneDirty = true;
    saveHash();
    requestDraw();
    if (state.auto || immediate) schedulePlan(immediate ? 0 : DEBOUNCE_MS);
    else if (rescene) scheduleScene();
  }

  function abortPlan() {
    if (planCtl) { planCtl.abort(); planCtl = null; }
    clearTimeout(debounce);
  }

  function schedulePlan(delay) {
    abortPlan();
    setStatus('planning');
    debounce = setTimeout(runPlan, delay);
  }

  function scheduleScene() {
    clearTimeout(debounce);
    debounce = setTimeout(async () => {
      try { setScene(await postJson('/api/scene', { problem: state.problem })); sceneDirty = false; }
      catch (e) { if (e.name !== 'AbortError') setStatus('error', e.message); }
    }, DEBOUNCE_MS);
  }

  async function runPlan() {
    if (!state.problem) return;
    abortPlan();
    const ctl = new AbortController(), problem = clone(state.problem);
    planCtl = ctl;
    setStatus('planning');
    startProgress();
    const scenePromise = sceneDirty
      ? postJson('/api/scene', { problem }, ctl.signal).then((sc) => {
        if (planCtl === ctl) { setScene(sc); sceneDirty = false; }
      })
      : Promise.resolve();
    try {
      // The page's first plan is one plain request: a headless browser taking a screenshot with a
      // virtual-time budget waits for a pending request, not for a stream's remaining events.
      const body = { problem, options: planOptions() };
      const first = !state.planned;
      state.planned = true;
      const result = first ? await postJson('/api/plan', body, ctl.signal) : await streamPlan(body, ctl.signal, (p) => {
        if (planCtl === ctl) { state.progress = p; renderProgress(); }
      });
      await scenePromise;
      if (planCtl !== ctl) return;
      plan = result; state.planProblem = problem; state.sample = null;
      $('sample-result').textContent = $('mc-result').textContent = '';
      buildRoutes(); renderResults(); updateLegend(); draw();
      setStatus('ready', '');
    } catch (e) {
      scenePromise.catch(() => {});
      if (e.name === 'AbortError' || planCtl !== ctl) return;
      const busy = e.status === 503 ? ` (server busy${e.retryAfter ? `: try again in ${e.retryAfter} s` : ''})` : '';
      setStatus('error', (e.message || String(e)) + busy);
    } finally {
      if (planCtl === ctl) planCtl = null;
      hideProgress();
    }
  }

  // ---------------------------------------------------------------- problem ↔ controls
  const robotCount = (p) => (Array.isArray(p.robots) ? p.robots.length : Number(p.robots && p.robots.count) || 1);

  /** The model the trap controls edit: index of the first "disc" model in the traps list. */
  function primaryTrap(p) {
    const list = asList(p.traps);
    const i = list.findIndex((m) => m && m.model === 'disc');
    return { list, i, model: i >= 0 ? list[i] : null };
  }

  const setTraps = (list) => { state.problem.traps = list.length === 1 ? list[0] : list; };

  function syncControls() {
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

  const num = (id) => { const el = $(id); const v = Number(el.value); return el.value.trim() !== '' && Number.isFinite(v) ? v : null; };

  function onTeam() {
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
    changed({ rescene: false });
  }

  function onTraps() {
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
    changed();
  }

  function onPlanner() {
    const o = state.options;
    o.method = $('method').value; o.generate = $('generate').value;
    const c = num('candidates'); if (c !== null && c >= 1) o.candidates = Math.round(c);
    const s = num('seed'); if (s !== null && s >= 0) o.seed = Math.round(s);
    const t = num('time-limit'); if (t !== null && t > 0) o.time_limit = t; else if ($('time-limit').value === '') delete o.time_limit;
    changed({ rescene: false });
  }

  // ---------------------------------------------------------------- loading problems, URL hash
  function loadProblem(problem, name, options) {
    abortPlan();
    state.problem = problem;
    state.name = name || '';
    if (options) Object.assign(state.options, options);
    plan = null; routes = []; state.sample = null; state.planProblem = null; needFit = true;
    $('sample-result').textContent = $('mc-result').textContent = '';
    $('map-name').textContent = state.name;
    $('example').value = examples.some((x) => x.name === state.name) ? state.name : '';
    renderResults(); syncControls();
    changed({ immediate: true });
  }

  function b64urlEncode(str) {
    const bytes = new TextEncoder().encode(str);
    let bin = '';
    for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
    return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
  }
  function b64urlDecode(s) {
    const bin = atob(s.replace(/-/g, '+').replace(/_/g, '/'));
    return new TextDecoder().decode(Uint8Array.from(bin, (c) => c.charCodeAt(0)));
  }

  function saveHash() {
    if (!state.problem) return;
    const pj = JSON.stringify(state.problem);
    const url = location.pathname + location.search;
    try {
      if (pj.length < HASH_LIMIT) history.replaceState(null, '', `${url}#${b64urlEncode(JSON.stringify({ problem: state.problem, options: state.options }))}`);
      else if (location.hash) history.replaceState(null, '', url);
    } catch (_) { /* some embedders forbid replaceState; the hash is a convenience */ }
  }

  function readHash() {
    const h = location.hash.replace(/^#/, '');
    try { const j = h && JSON.parse(b64urlDecode(h)); return j && j.problem && j.problem.map ? j : null; }
    catch (_) { return null; }
  }

  // ---------------------------------------------------------------- editing: markers
  function nearestFreeCell(cx, cy) {
    const { W, H, free } = grid;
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

  function nearestVertex(d) {
    if (!vertexD) return -1;
    let best = -1, bd = Infinity;
    for (let i = 0; i < vertexD.length; i += 2) {
      const e = (vertexD[i] - d[0]) ** 2 + (vertexD[i + 1] - d[1]) ** 2;
      if (e < bd) { bd = e; best = i / 2; }
    }
    return best;
  }

  /** Drop point (drawing units) → {value: vertex in notation for the problem, p: notation point}. */
  function vertexAt(d) {
    if (grid && (geo.frame === 'cells' || geo.frame === 'world')) {
      const c = nearestFreeCell(Math.floor(d[0]), Math.floor(d[1]));
      if (!c) return null;
      if (geo.frame === 'cells') return { value: c, p: c };
      const w = [round(geo.x0 + geo.res * (c[0] + 0.5), 6), round(geo.y0 + geo.res * (geo.H - c[1] - 0.5), 6)];
      return { value: w, p: w };
    }
    const i = nearestVertex(d), v = i < 0 ? null : scene.vertices[i];
    if (!v) return null;
    if (geo.frame === 'lonlat') { const ll = [round(v[0], 7), round(v[1], 7)]; return { value: ll, p: ll }; }
    return { value: i, p: v };
  }

  function dropMarker(which, d) {
    const at = vertexAt(d);
    if (!at) return;
    const r = state.problem.robots;
    for (const robot of Array.isArray(r) ? r : [r]) robot[which] = clone(at.value);
    for (const robot of scene.robots || []) robot[which] = clone(at.p);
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

  // ---------------------------------------------------------------- editing: obstacles
  let stroke = null;        // {value, last: [cx, cy], rows: Set, protect: Set, box}

  /** Row y of the grid as '.' (free) and '@' (obstacle). */
  function gridRow(y) {
    const { W, free } = grid, codes = new Array(W);
    for (let x = 0; x < W; x++) codes[x] = free[y * W + x] ? 46 : 64;
    return String.fromCharCode.apply(null, codes);
  }

  /** Makes a file-backed cell grid an inline grid (rows of '.' and '@'); true when editable. */
  function ensureEditable() {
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
    for (const r of scene.robots || []) {
      for (const p of [r.start, r.goal]) if (Array.isArray(p)) protect.add(Math.round(p[1]) * grid.W + Math.round(p[0]));
    }
    stroke = { value, last: null, rows: new Set(), protect, box: null };
    strokeTo(d);
    return true;
  }

  function paintCell(cx, cy) {
    const b = Math.max(1, Math.round(num('brush') || 1)), lo = -Math.floor((b - 1) / 2);
    const { W, H, free, pix } = grid;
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
      const [x0, y0, x1, y1] = stroke.box;
      grid.ctx.putImageData(grid.img, 0, 0, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
    }
    requestDraw();
  }

  function endStroke() {
    const s = stroke;
    stroke = null;
    if (!s || !s.rows.size) return;
    for (const y of s.rows) state.problem.map.grid[y] = gridRow(y);
    grid.src = null; // the image no longer matches the last scene's bytes
    changed({ rescene: false });
  }

  // ---------------------------------------------------------------- editing: hazards
  function hazardModels() {
    return asList(state.problem.traps).filter((m) => m && m.model === 'hazards' && Array.isArray(m.hazards));
  }

  function addHazard(d) {
    const pv = num('hz-p'), r = num('hz-radius');
    if (pv === null || r === null || pv < 0 || pv > 1 || r <= 0) { notice('A hazard needs p in [0, 1] and a positive radius.'); return; }
    let at, n = fromD(d);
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
    if (scene && scene.traps) {
      const c = toD(best.h.at);
      const j = scene.traps.findIndex((t) => { const e = toD(t.at); return Math.abs(e[0] - c[0]) < 1e-9 && Math.abs(e[1] - c[1]) < 1e-9; });
      if (j >= 0) scene.traps.splice(j, 1);
      updateLegend();
    }
    syncControls();
    changed();
  }

  // ---------------------------------------------------------------- pointer interaction
  let drag = null;          // {kind: 'pan'|'marker'|'paint', ...}
  let spaceDown = false;

  const local = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };

  function updateCursorClass(px, py) {
    canvas.className = `tool-${state.tool}`;
    if (drag) canvas.classList.add(drag.kind === 'pan' ? 'dragging' : 'painting');
    else if (spaceDown) canvas.classList.add('panning');
    else if (state.tool === 'move' && px !== undefined && hitMarker(px, py)) canvas.classList.add('over-marker');
  }

  canvas.addEventListener('mousedown', (e) => { if (e.button === 1) e.preventDefault(); });
  canvas.addEventListener('contextmenu', (e) => { if (drag) e.preventDefault(); });

  canvas.addEventListener('pointerdown', (e) => {
    if (!scene) return;
    const [px, py] = local(e), d = fromPx(px, py);
    canvas.focus({ preventScroll: true });
    const pan = e.button === 1 || (e.button === 0 && (state.tool === 'pan' || spaceDown));
    if (pan) drag = { kind: 'pan', x: px, y: py };
    else if (e.button !== 0) return;
    else if (state.tool === 'move') {
      const m = hitMarker(px, py);
      drag = m ? { kind: 'marker', which: m.which } : { kind: 'pan', x: px, y: py };
      if (m) dragMarker = { which: m.which, d: m.d };
    } else if (state.tool === 'paint' || state.tool === 'erase') {
      if (startStroke(d, state.tool === 'paint' ? 0 : 1)) drag = { kind: 'paint' };
    } else if (state.tool === 'hazard') addHazard(d);
    else if (state.tool === 'unhazard') removeHazard(d);
    if (drag) {
      e.preventDefault();
      try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* pointer already gone */ }
    }
    updateCursorClass(px, py);
  });

  canvas.addEventListener('pointermove', (e) => {
    const [px, py] = local(e), d = fromPx(px, py);
    showCursor(d);
    if (!drag) { updateCursorClass(px, py); return; }
    if (drag.kind === 'pan') {
      view.tx += px - drag.x; view.ty += py - drag.y; drag.x = px; drag.y = py;
      view.fitted = false;
      requestDraw();
    } else if (drag.kind === 'marker') { dragMarker.d = d; requestDraw(); }
    else if (drag.kind === 'paint' && stroke) strokeTo(d);
  });

  function endDrag(e) {
    if (!drag) return;
    const kind = drag.kind;
    drag = null;
    if (kind === 'marker' && dragMarker) {
      const m = dragMarker;
      dragMarker = null;
      if (e.type !== 'pointercancel') dropMarker(m.which, m.d);
      requestDraw();
    } else if (kind === 'paint') endStroke();
    try { canvas.releasePointerCapture(e.pointerId); } catch (_) { /* not captured */ }
    updateCursorClass(...local(e));
  }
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
    } else if (e.key === 'Escape' && planCtl) cancelPlan();
  });
  window.addEventListener('keyup', (e) => { if (e.code === 'Space') { spaceDown = false; updateCursorClass(); } });

  function showCursor(d) {
    if (!scene) return;
    const n = fromD(d), f = geo.frame;
    $('cursor').textContent = f === 'cells' ? `cell ${Math.floor(d[0])}, ${Math.floor(d[1])}`
      : f === 'lonlat' ? `${n[0].toFixed(5)}°, ${n[1].toFixed(5)}°`
        : `${n[0].toFixed(2)}${f === 'world' ? ' m' : ''}, ${n[1].toFixed(2)}${f === 'world' ? ' m' : ''}`;
  }

  // ---------------------------------------------------------------- sample and Monte Carlo
  const planPaths = () => plan.paths.map((p) => (p.vertices && p.vertices.length ? p.vertices : p.coords));

  async function doSample() {
    if (!plan) return;
    const seed = ++state.sampleSeed, out = $('sample-result'), forPlan = plan;
    out.textContent = 'sampling…';
    try {
      const r = await postJson('/api/sample', { problem: state.planProblem, paths: planPaths(), options: { seed } });
      if (plan !== forPlan) return;
      state.sample = r;
      const n = (r.arrived || []).length || plan.n;
      const m = r.survivors !== undefined ? r.survivors : (r.arrived || []).filter(Boolean).length;
      out.textContent = `${m} of ${n} arrived (seed ${r.seed !== undefined ? r.seed : seed})`;
      out.title = 'Red on the map: the traps of this draw; ✕ where a robot was lost';
      updateLegend(); requestDraw();
    } catch (e) { out.textContent = ''; setStatus('error', e.message); }
  }

  async function doMonteCarlo() {
    if (!plan) return;
    const out = $('mc-result'), btn = $('monte-carlo'), forPlan = plan;
    out.textContent = 'MC: running…';
    btn.disabled = true;
    try {
      const r = await postJson('/api/eval', {
        problem: state.planProblem, paths: planPaths(),
        options: { method: 'monte-carlo', samples: 100000, seed: 1, k: plan.k },
      });
      if (plan !== forPlan) return;
      const ci = r.confidence_interval || [NaN, NaN];
      out.textContent = `MC: ${Number(r.survivability).toFixed(4)} [${Number(ci[0]).toFixed(4)}, ${Number(ci[1]).toFixed(4)}] (exact: ${Number(plan.survivability).toFixed(4)})`;
    } catch (e) { out.textContent = ''; setStatus('error', e.message); }
    finally { btn.disabled = !plan; }
  }

  function cancelPlan() {
    if (!planCtl && state.status !== 'planning') return;
    abortPlan();
    setStatus('cancelled');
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
    try {
      const body = { problem: plan ? state.planProblem : state.problem, options: { traps_seed: 1, k: plan ? plan.k : state.problem.k } };
      if (plan) body.paths = planPaths();
      const res = await post(`/api/render?format=${format}`, body);
      download(await res.blob(), `${baseName()}.${format}`);
    } catch (e) { setStatus('error', e.message); }
  }

  async function exportGeojson() {
    if (!plan) return;
    try {
      const res = await post('/api/geojson', { problem: state.planProblem, paths: planPaths() });
      download(new Blob([await res.blob()], { type: 'application/geo+json' }), `${baseName()}.geojson`);
    } catch (e) { setStatus('error', e.message); }
  }

  // ---------------------------------------------------------------- wiring
  function closeMenu() { $('export-menu').open = false; }
  $('export-problem').addEventListener('click', () => { closeMenu(); if (state.problem) download(jsonBlob(state.problem), `${baseName()}-problem.json`); });
  $('export-plan').addEventListener('click', () => { closeMenu(); if (plan) download(jsonBlob(plan), `${baseName()}-plan.json`); });
  $('export-svg').addEventListener('click', () => { closeMenu(); exportPicture('svg'); });
  $('export-png').addEventListener('click', () => { closeMenu(); exportPicture('png'); });
  $('export-geojson').addEventListener('click', () => { closeMenu(); exportGeojson(); });
  document.addEventListener('click', (e) => { if (!$('export-menu').contains(e.target)) closeMenu(); });

  $('plan').addEventListener('click', () => { if (state.problem) schedulePlan(0); });
  $('cancel').addEventListener('click', cancelPlan);
  $('sample').addEventListener('click', doSample);
  $('monte-carlo').addEventListener('click', doMonteCarlo);
  $('fit').addEventListener('click', fit);
  $('upload').addEventListener('change', onUpload);
  $('auto').addEventListener('change', (e) => { state.auto = e.target.checked; if (state.auto) changed({ rescene: false }); });

  for (const id of ['n', 'k']) $(id).addEventListener('input', () => state.problem && onTeam());
  for (const id of ['trap-kind', 'trap-p', 'trap-radius', 'trap-profile', 'trap-peak', 'trap-scale']) {
    $(id).addEventListener(id.endsWith('kind') || id.endsWith('profile') ? 'change' : 'input', () => state.problem && onTraps());
  }
  for (const id of ['method', 'generate']) $(id).addEventListener('change', () => state.problem && onPlanner());
  for (const id of ['candidates', 'seed', 'time-limit']) $(id).addEventListener('input', () => state.problem && onPlanner());
  $('hz-radius').addEventListener('input', () => { $('hz-radius').dataset.touched = '1'; });

  document.querySelectorAll('input[name=tool]').forEach((el) => el.addEventListener('change', () => {
    if (!el.checked) return;
    state.tool = el.value;
    if ((el.value === 'paint' || el.value === 'erase') && scene && !ensureEditable()) {
      notice('Obstacles can be painted on cell grids only.');
    }
    updateCursorClass();
  }));

  $('example').addEventListener('change', (e) => {
    const ex = examples.find((x) => x.name === e.target.value);
    if (ex) loadProblem(clone(ex.problem), ex.name);
  });

  new ResizeObserver(resize).observe($('map-wrap'));

  window.ksurv = {
    get state() { return state; }, get scene() { return scene; }, get plan() { return plan; }, get routes() { return routes; },
    /** Notation point (or vertex id) → [clientX, clientY] of that point on the canvas. */
    toCanvas(xy) {
      const r = canvas.getBoundingClientRect();
      const [x, y] = toPx(toD(xy));
      return [r.left + x, r.top + y];
    },
    /** [clientX, clientY] → notation point ([x, y] cell integers on cell grids). */
    fromCanvas(clientX, clientY) {
      const r = canvas.getBoundingClientRect();
      const d = fromPx(clientX - r.left, clientY - r.top);
      return geo.frame === 'cells' ? [Math.floor(d[0]), Math.floor(d[1])] : fromD(d);
    },
    fit,
  };

  // ---------------------------------------------------------------- start
  async function init() {
    setStatus('planning');
    renderResults();
    getJson('/api/examples').then((r) => {
      examples = (r && r.examples) || [];
      for (const ex of examples) $('example').appendChild(new Option(ex.name, ex.name));
    }).catch(() => { /* examples are optional */ });
    const fromHash = readHash();
    if (fromHash) { loadProblem(fromHash.problem, 'from the link', fromHash.options); return; }
    try { const r = await getJson('/api/initial'); loadProblem(r.problem, r.name || 'initial'); }
    catch (e) { setStatus('error', `cannot load the initial problem: ${e.message}`); }
  }
  init();
})();
