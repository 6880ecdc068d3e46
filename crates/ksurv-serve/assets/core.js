/* ksurv serve — core.js: what every other file of the page shares. The constants, the small
 * helpers, the page's state (the problem being edited and the planner options), what the server
 * last answered (`app`: scene, plan, routes, examples) and the measured timings. It imports
 * nothing, so every other file may import it.
 *
 * The page: index.html loads main.js, an ES module (no build step, nothing from outside), which
 * imports the rest: api.js (HTTP, errors, the plan's event stream), scene.js (coordinates, the
 * scene's drawable layers, the plan's routes), view.js (canvas, pan/zoom, drawing), panel.js
 * (results, charts, progress, legend, sample, Monte Carlo), plan.js (when and how to plan),
 * urlstate.js (the problem in the link), controls.js (form ↔ problem, loading, upload, export),
 * edit.js (tools: markers, painting, hazards, pointer and keys) and main.js (wiring, hooks, start).
 *
 * Coordinates: "notation" is the map's own vertex notation (cells [x,y] y down; ROS metres y up;
 * OSM [lon,lat]; plane [x,y] y up). "Drawing" units (D) are y-down: one unit per cell on grids,
 * x = lon·cos(lat0), y = −lat on OSM maps, shifted so the map's corner is near 0. The view maps
 * D to canvas pixels: px = D·s + t.
 */

// Okabe–Ito colours, ordered so that neighbouring routes differ strongly; green and red are
// kept for the start and goal markers and come last.
export const PALETTE = ['#0072B2', '#E69F00', '#CC79A7', '#56B4E9', '#000000', '#F0E442', '#009E73', '#D55E00'];
export const DASHES = [[], [10, 5], [3, 4]];
export const START_COLOUR = '#1a9850';
export const GOAL_COLOUR = '#d7191c';
export const FREE_RGB = [253, 253, 251];
export const OBST_RGB = [72, 76, 82];
/** Typing in a number field plans this long after the last keystroke; other edits plan at once. */
export const DEBOUNCE_MS = 250;
export const PROGRESS_AFTER_MS = 300;
export const HASH_LIMIT = 6000;
export const EARTH_M_PER_DEG = 6371008.8 * Math.PI / 180;

export const $ = (id) => document.getElementById(id);
export const clone = (x) => JSON.parse(JSON.stringify(x));
export const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));
export const round = (x, d) => { const f = 10 ** d; return Math.round(x * f) / f; };
export const asList = (t) => (Array.isArray(t) ? t : t ? [t] : []);
export const fmtP = (p) => (p > 0 && p < 0.001 ? p.toExponential(2) : String(round(p, 6)));
/** The number in input `id`, or null when it is empty or not a number. */
export const num = (id) => { const el = $(id); const v = Number(el.value); return el.value.trim() !== '' && Number.isFinite(v) ? v : null; };

export function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' }[c]));
}

/** What the user edits (window.ksurv.state). */
export const state = {
  problem: null,          // the problem being edited (ksurv problem JSON)
  name: '',               // what it was opened from
  options: { method: 'heuristic', generate: 'penalty', candidates: 100, seed: 1 },
  auto: true,             // replan on every change
  tool: 'move',
  status: 'planning',     // ready | planning | error | cancelled | idle (a problem loaded without a plan)
  error: '',
  planProblem: null,      // the problem the shown plan was made for
  sampleSeed: 0,
  sample: null,           // last /api/sample answer
  progress: null,         // last progress event
  planned: false,         // the first plan was asked for (it is one plain POST /api/plan)
};

/** What the server answered and what the page made of it. */
export const app = {
  scene: null,            // last /api/scene answer
  plan: null,             // last plan (PLAN JSON)
  routes: [],             // distinct routes of the plan, see scene.js buildRoutes
  examples: [],           // /api/examples
  hoverRoute: null,       // the route under the pointer in the routes table
  dragMarker: null,       // {which, d} while a marker is dragged
};

/** Measured with performance.now(), in ms (window.ksurv.timings). */
export const timings = {
  scene_ms: null,         // the last /api/scene request: sent → answer parsed
  layers_ms: null,        // the last scene turned into drawable layers (grid image, graph path)
  draw_ms: null,          // the last full redraw of the canvas (map, traps, routes, markers)
  plan_ms: null,          // the last plan request: sent → result parsed
  replan_ms: null,        // the last edit (or load, or Plan button) → its plan drawn
  plans_drawn: 0,         // plans drawn since the page loaded
};
