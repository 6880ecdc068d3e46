/* ksurv serve — api.js: talking to the server (docs/SERVER.md). JSON requests, the server's
 * errors as HttpError ({"error": "..."} bodies, the status, Retry-After), the plan's server-sent
 * events read from a fetch body (POST /api/plan/stream), and the timed scene request.
 */
import { timings } from './core.js';

export class HttpError extends Error {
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
export const post = (path, body, signal) => request(path, body, signal);
export const postJson = async (path, body, signal) => (await request(path, body, signal)).json();
export const getJson = async (path) => (await request(path)).json();

/** POST /api/scene, its time (sent → answer parsed) kept as timings.scene_ms. */
export async function fetchScene(problem, signal) {
  const t0 = performance.now();
  const sc = await postJson('/api/scene', { problem }, signal);
  timings.scene_ms = performance.now() - t0;
  return sc;
}

/** POST /api/plan/stream; calls onProgress(data) per progress event; resolves to the plan. */
export async function streamPlan(body, signal, onProgress) {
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
