/* ksurv serve — urlstate.js: the problem and the planner options in the page's URL, so that a
 * link reproduces the view. The fragment is base64url of {"problem", "options"}, written on every
 * change while the problem's JSON is short (HASH_LIMIT characters), and read at start.
 */
import { HASH_LIMIT, state } from './core.js';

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

export function saveHash() {
  if (!state.problem) return;
  const pj = JSON.stringify(state.problem);
  const url = location.pathname + location.search;
  try {
    if (pj.length < HASH_LIMIT) history.replaceState(null, '', `${url}#${b64urlEncode(JSON.stringify({ problem: state.problem, options: state.options }))}`);
    else if (location.hash) history.replaceState(null, '', url);
  } catch (_) { /* some embedders forbid replaceState; the hash is a convenience */ }
}

/** {problem, options} from the URL's fragment, or null. */
export function readHash() {
  const h = location.hash.replace(/^#/, '');
  try { const j = h && JSON.parse(b64urlDecode(h)); return j && j.problem && j.problem.map ? j : null; }
  catch (_) { return null; }
}
