/* ksurv serve — main.js: the page's entry point (index.html loads it as an ES module; core.js
 * says what each file is for). It wires the buttons that are no one else's, sets up the test and
 * benchmark hooks (window.ksurv) and starts: the examples for the picker, then the problem of the
 * link, else the server's initial problem, planned at once.
 *
 * window.ksurv = {
 *   state, scene, plan, routes   (read-only views of the page's state)
 *   toCanvas(xy)                 notation point (or vertex id) → [clientX, clientY]
 *   fromCanvas(clientX, clientY) → notation point ([x, y] cell integers on cell grids)
 *   fit()                        fits the map to the canvas
 *   load(problem, {name, options, plan})
 *                                makes `problem` the page's problem; a Promise resolved, to a copy
 *                                of the timings, when its scene is drawn; it plans as usual unless
 *                                `plan` is false (then it only shows the scene, status "idle")
 *   timings                      {scene_ms, layers_ms, draw_ms, plan_ms, replan_ms, plans_drawn}
 *   flushDraws                   set true: each redraw waits for its pixels (see view.js)
 * }
 */
import { $, app, clone, state, timings } from './core.js';
import { getJson } from './api.js';
import { fromD, geo, toD } from './scene.js';
import { canvas, fit, fromPx, resize, toPx, view } from './view.js';
import { doMonteCarlo, doSample, renderResults, setStatus } from './panel.js';
import { cancelPlan, changed, planNow, whenSceneDrawn } from './plan.js';
import { loadProblem, wireControls } from './controls.js';
import { wireEditing } from './edit.js';
import { readHash } from './urlstate.js';

$('plan').addEventListener('click', planNow);
$('cancel').addEventListener('click', cancelPlan);
$('sample').addEventListener('click', doSample);
$('monte-carlo').addEventListener('click', doMonteCarlo);
$('fit').addEventListener('click', fit);
$('auto').addEventListener('change', (e) => { state.auto = e.target.checked; if (state.auto && state.problem) changed({ rescene: false }); });
wireControls();
wireEditing();
new ResizeObserver(resize).observe($('map-wrap'));

window.ksurv = {
  get state() { return state; }, get scene() { return app.scene; }, get plan() { return app.plan; }, get routes() { return app.routes; },
  get timings() { return timings; },
  get flushDraws() { return view.flush; }, set flushDraws(on) { view.flush = Boolean(on); },
  toCanvas(xy) {
    const r = canvas.getBoundingClientRect();
    const [x, y] = toPx(toD(xy));
    return [r.left + x, r.top + y];
  },
  fromCanvas(clientX, clientY) {
    const r = canvas.getBoundingClientRect();
    const d = fromPx(clientX - r.left, clientY - r.top);
    return geo.frame === 'cells' ? [Math.floor(d[0]), Math.floor(d[1])] : fromD(d);
  },
  fit,
  load(problem, { name = 'loaded', options, plan = true } = {}) {
    loadProblem(clone(problem), name, options, { plan });
    return whenSceneDrawn();
  },
};

async function init() {
  setStatus('planning');
  renderResults();
  getJson('/api/examples').then((r) => {
    app.examples = (r && r.examples) || [];
    for (const ex of app.examples) $('example').appendChild(new Option(ex.name, ex.name));
  }).catch(() => { /* examples are optional */ });
  const fromHash = readHash();
  if (fromHash) { loadProblem(fromHash.problem, 'from the link', fromHash.options); return; }
  try { const r = await getJson('/api/initial'); loadProblem(r.problem, r.name || 'initial'); }
  catch (e) { setStatus('error', `cannot load the initial problem: ${e.message}`); }
}
init();
