/* ksurv serve — plan.js: when and how the page asks for scenes and plans.
 *
 * Every change of the problem or the options goes through changed(). A discrete edit (a marker
 * dropped, the end of a paint stroke, a hazard added or removed, a select changed, the Plan
 * button, a problem loaded) plans at once; typing in a number field plans DEBOUNCE_MS after the
 * last keystroke (at once on Enter or when the field loses focus). Either way the plan request
 * in flight is aborted at the first change (the server then stops it). A changed map or traps
 * also asks for a new scene, in parallel with the plan; the latest scene request wins.
 *
 * Timings (core.js): plan_ms from the plan request sent to its result, replan_ms from the edit
 * to its plan drawn; each scene and each plan drawn also leaves a performance mark
 * ('ksurv:scene-drawn', 'ksurv:plan-drawn').
 */
import { app, clone, DEBOUNCE_MS, state, timings } from './core.js';
import { fetchScene, postJson, streamPlan } from './api.js';
import { buildLayers, buildRoutes } from './scene.js';
import { draw, fit, requestDraw, view } from './view.js';
import {
  clearDraws, hideProgress, renderProgress, renderResults, setStatus, startProgress, updateEditNote,
  updateExports, updateLegend,
} from './panel.js';
import { saveHash } from './urlstate.js';

let planCtl = null;       // AbortController of the plan request in flight
let planTimer = null;     // a plan waiting for the typing to pause
let sceneCtl = null;      // AbortController of the scene request in flight
let sceneTimer = null;    // a scene request (no plan) waiting for the typing to pause
let sceneSeq = 0;         // scene requests so far: only the latest is shown
let scenePending = null;  // the latest scene request, until it settles (resolves to null or an Error)
let sceneDirty = true;    // the shown scene is not the problem's
let editAt = 0;           // performance.now() of the last change, the start of replan_ms
let generation = 0;       // problems loaded so far; a scene belongs to the one it was asked for
const waiters = [];       // whenSceneDrawn() promises: {generation, resolve, reject}

const sceneKey = (sc) => `${sc.kind}/${sc.frame}/${JSON.stringify(sc.bounds)}`;

/** Shows scene `sc` (of problem generation `gen`): layers, geometry, legend, fit, redraw. */
export function setScene(sc, gen = generation) {
  const t0 = performance.now();
  const oldKey = app.scene ? sceneKey(app.scene) : '';
  app.scene = sc;
  buildLayers(sc);
  timings.layers_ms = performance.now() - t0;
  if (oldKey !== sceneKey(sc)) view.needFit = true;
  updateLegend(); updateEditNote(); updateExports();
  if (view.needFit && view.cw > 1) { view.needFit = false; fit(); }
  if (app.plan) buildRoutes();
  draw();
  performance.mark('ksurv:scene-drawn');
  settle(gen, null);
}

function settle(gen, error) {
  for (let i = waiters.length - 1; i >= 0; i--) {
    const w = waiters[i];
    if (w.generation !== gen) continue;
    waiters.splice(i, 1);
    if (error) w.reject(error); else w.resolve({ ...timings });
  }
}

/** A promise for the current problem's scene drawn, resolved to a copy of the timings then;
 * rejected if its scene request fails or another problem is loaded first. */
export function whenSceneDrawn() {
  return new Promise((resolve, reject) => waiters.push({ generation, resolve, reject }));
}

/** A new problem replaces the current one: every request of the old one is dropped. */
export function newProblem() {
  abortPlan();
  clearTimeout(sceneTimer); sceneTimer = null;
  if (sceneCtl) sceneCtl.abort();
  sceneCtl = null; scenePending = null; sceneSeq++;
  generation++;
  sceneDirty = true;
  for (const w of waiters.splice(0)) w.reject(new Error('another problem was loaded'));
}

/** Asks for the scene of the problem as it is now; resolves to null, or to the Error. */
function requestScene() {
  clearTimeout(sceneTimer); sceneTimer = null;
  if (sceneCtl) sceneCtl.abort();
  const ctl = new AbortController(), gen = generation, seq = ++sceneSeq;
  sceneCtl = ctl; sceneDirty = false;
  scenePending = fetchScene(state.problem, ctl.signal).then((sc) => {
    if (seq !== sceneSeq) return null;
    sceneCtl = null; scenePending = null;
    setScene(sc, gen);
    return null;
  }, (e) => {
    if (seq !== sceneSeq || e.name === 'AbortError') return null;
    sceneCtl = null; scenePending = null; sceneDirty = true;
    settle(gen, e);
    if (!planCtl) setStatus('error', e.message || String(e));
    return e;
  });
  return scenePending;
}

function planOptions() {
  const o = {};
  for (const [k, v] of Object.entries(state.options)) if (v !== null && v !== undefined && v !== '') o[k] = v;
  return o;
}

/** The problem or the options changed: save the URL state, redraw, plan (or only refresh the
 * scene when `plan` is false, or when it is undefined and "replan on change" is off).
 * `rescene`: the map or the traps changed; `typing`: a keystroke in a number field. */
export function changed({ rescene = true, typing = false, plan } = {}) {
  if (rescene) sceneDirty = true;
  editAt = performance.now();
  saveHash();
  requestDraw();
  if (plan === undefined ? state.auto : plan) schedulePlan(typing ? DEBOUNCE_MS : 0);
  else if (sceneDirty) {
    clearTimeout(sceneTimer);
    if (typing) sceneTimer = setTimeout(requestScene, DEBOUNCE_MS); else requestScene();
  }
}

/** Typing paused for good (Enter, focus left the field): what waits for the debounce goes now. */
export function flush() {
  if (planTimer) runPlan();
  else if (sceneTimer) requestScene();
}

/** The Plan button: plans the problem as it is, at once. */
export function planNow() {
  if (!state.problem) return;
  editAt = performance.now();
  schedulePlan(0);
}

export function abortPlan() {
  if (planCtl) { planCtl.abort(); planCtl = null; }
  clearTimeout(planTimer); planTimer = null;
}

function schedulePlan(delay) {
  abortPlan();
  setStatus('planning');
  if (delay > 0) planTimer = setTimeout(runPlan, delay); else runPlan();
}

export function cancelPlan() {
  if (!planCtl && state.status !== 'planning') return;
  abortPlan();
  setStatus('cancelled');
}

export const planning = () => planCtl !== null;

async function runPlan() {
  clearTimeout(planTimer); planTimer = null;
  if (!state.problem) return;
  if (planCtl) planCtl.abort();
  const ctl = new AbortController(), problem = clone(state.problem), since = editAt;
  planCtl = ctl;
  setStatus('planning');
  startProgress();
  const scene = sceneDirty ? requestScene() : scenePending || Promise.resolve(null);
  try {
    // The page's first plan is one plain request: a headless browser taking a screenshot with a
    // virtual-time budget waits for a pending request, not for a stream's remaining events.
    const body = { problem, options: planOptions() };
    const first = !state.planned;
    state.planned = true;
    const sent = performance.now();
    const result = first ? await postJson('/api/plan', body, ctl.signal) : await streamPlan(body, ctl.signal, (p) => {
      if (planCtl === ctl) { state.progress = p; renderProgress(); }
    });
    const planMs = performance.now() - sent;
    const sceneError = await scene;
    if (planCtl !== ctl) return;
    if (sceneError) throw sceneError;
    timings.plan_ms = planMs;
    app.plan = result; state.planProblem = problem;
    clearDraws();
    buildRoutes(); renderResults(); updateLegend();
    setStatus('ready', '');
    draw();
    timings.replan_ms = performance.now() - since;
    timings.plans_drawn++;
    performance.mark('ksurv:plan-drawn');
  } catch (e) {
    if (e.name === 'AbortError' || planCtl !== ctl) return;
    const busy = e.status === 503 ? ` (server busy${e.retryAfter ? `: try again in ${e.retryAfter} s` : ''})` : '';
    setStatus('error', (e.message || String(e)) + busy);
  } finally {
    if (planCtl === ctl) { planCtl = null; hideProgress(); }
  }
}
