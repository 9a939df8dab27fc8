// The main-thread client of the chemoswim worker runtime: promises for requests, events for frames.
//
//   const client = createClient();
//   client.addEventListener('frame', (e) => draw(e.detail));
//   await client.load('S4'); await client.run({ stepsPerSecond: Infinity });
//
// The worker is a classic worker started from a blob: URL holding pkg/worker-bundle.js (the bundled
// ./worker.js), so nothing has to resolve a URL relative to this module: it works from a bundler's
// chunk, a dev server's pre-bundled dependency and another origin alike. This thread compiles the
// WebAssembly module (the inlined .wasm unless `options.wasm` names one) and hands it to the worker,
// and answers the worker's requests for pretrained policies (the package's modules unless
// `options.policies` names a base URL or a loader).
//
// The request members (`load`, `step`, `train.start`, ...) are made from the protocol's method list
// (./methods.js), which also says what each one leaves to replay.
// If a running worker dies (a wasm panic, an uncaught error) every pending promise is rejected with an
// Error, a 'crash' event is dispatched, a new worker is started and the last scene is reloaded with the
// same driver, parameters, view and run state ('restart' event when done). If the worker cannot start at
// all (the module does not load, the page's CSP forbids blob: workers) the client fails for good: an
// 'error' event with `fatal: true`, and every pending and later call rejects with that error.
import workerSource from '../../pkg/worker-bundle.js';
import { compileWasm, policyLoader } from './assets.js';
import { METHODS, withDefaults } from './methods.js';

import { ChemoswimCrash } from './errors.js';

// Crashes reject with ChemoswimCrash, the class the SDK throws (`e instanceof ChemoswimCrash`).
export { ChemoswimCrash };

let blobURL = null;
const defaultWorker = () => {
  blobURL ??= URL.createObjectURL(new Blob([workerSource], { type: 'text/javascript' }));
  return new Worker(blobURL, { name: 'chemoswim' });
};

// one compilation per wasm source and page, shared by every client (several embeds on one page)
const modules = new Map();
function wasmModule(source) {
  const key = source === undefined || source === null ? '' : typeof source === 'string' || source instanceof URL ? String(source) : source;
  if (!modules.has(key)) modules.set(key, compileWasm(source).catch((e) => { modules.delete(key); throw e; }));
  return modules.get(key);
}

export function createClient(options = {}) {
  const spawn = options.createWorker ?? defaultWorker;
  const maxRestarts = options.maxRestarts ?? 5;
  const policyText = policyLoader(options.policies);
  const events = new EventTarget();
  let worker = null;
  let nextId = 1;
  let pending = new Map();
  let queue = [];
  let ready = false;
  let restarts = 0;
  let closed = false;
  let failure = null;
  // What to replay after a restart: per method, its remembered requests' arguments by key.
  const replay = new Map();

  const emit = (type, detail) => events.dispatchEvent(new CustomEvent(type, { detail }));

  function start() {
    ready = false;
    let w;
    try {
      w = spawn();
    } catch (e) {
      const csp = e?.name === 'SecurityError' ? " (a Content-Security-Policy needs `worker-src blob:`)" : '';
      return fatal(`could not start the worker${csp}: ${e?.message ?? e}`);
    }
    worker = w;
    w.addEventListener('message', (ev) => { if (w === worker) onMessage(ev.data); });
    w.addEventListener('error', (ev) => {
      if (w !== worker) return;
      ev.preventDefault?.();
      const message = ev.message || 'unknown error (for a blob: worker, often a Content-Security-Policy without `worker-src blob:`)';
      if (ready) crash(`worker error: ${message}`);
      else fatal(`the worker failed to start: ${message}`);
    });
    w.addEventListener('messageerror', () => { if (w === worker) crash('worker message could not be deserialised'); });
  }

  function hello(w) {
    wasmModule(options.wasm).then(
      (module) => { if (w === worker) w.postMessage({ type: 'init', module }); },
      (e) => { if (w === worker) fatal(`could not load the WebAssembly module: ${e?.message ?? e}`); },
    );
  }

  function answerPolicy(w, { rid, name }) {
    policyText(name).then(
      (text) => { if (w === worker) w.postMessage({ type: 'policy', rid, text }); },
      (e) => { if (w === worker) w.postMessage({ type: 'policy', rid, error: String(e?.message ?? e) }); },
    );
  }

  function fatal(message) {
    failure = new Error(`chemoswim: ${message}`);
    const old = pending;
    pending = new Map();
    queue = [];
    try { worker?.terminate(); } catch { /* already gone */ }
    worker = null;
    emit('error', { message: failure.message, fatal: true });
    for (const p of old.values()) p.reject(failure);
  }

  function onMessage(msg) {
    if (!msg) return;
    if (msg.id !== undefined) {
      const p = pending.get(msg.id);
      if (!p) return;
      pending.delete(msg.id);
      if (msg.ok) p.resolve(msg.result);
      else {
        const text = msg.error?.message ?? 'worker error';
        p.reject(msg.error?.crash ? new ChemoswimCrash(text) : new Error(text));
      }
      return;
    }
    switch (msg.type) {
      case 'hello': hello(worker); break;
      case 'policy-request': answerPolicy(worker, msg); break;
      case 'fatal': fatal(msg.message); break;
      case 'ready':
        ready = true;
        for (const m of queue) worker.postMessage(m.msg, m.transfer);
        queue = [];
        emit('ready', { version: msg.version });
        break;
      case 'frame': emit('frame', msg.frame); break;
      case 'train': emit('train', msg.stats); break;
      case 'error': emit('error', { message: msg.message }); break;
      case 'crash': crash(msg.message); break;
    }
  }

  function crash(message) {
    const err = new ChemoswimCrash(`chemoswim worker crashed: ${message}`);
    const old = pending;
    pending = new Map();
    queue = [];
    try { worker?.terminate(); } catch { /* already gone */ }
    worker = null;
    for (const p of old.values()) p.reject(err);
    emit('crash', { message });
    if (closed) return;
    if (restarts >= maxRestarts) { emit('error', { message: `giving up after ${restarts} restarts` }); return; }
    restarts++;
    start();
    restore().then(() => emit('restart', { restarts }), (e) => emit('error', { message: `restart failed: ${e.message}` }));
  }

  async function restore() {
    if (!replay.has('load')) return;
    for (const m of METHODS) {
      for (const args of replay.get(m.name)?.values() ?? []) await call(m.name, ...args);
    }
  }

  /** Notes a request for the replay, as its method declares. */
  function remember(m, args) {
    const r = m.replay;
    if (!r) return;
    for (const name of r.forgets ?? []) replay.delete(name);
    if (r.amends) {
      const target = replay.get(r.amends);
      for (const [key, old] of target ?? []) target.set(key, r.with(old, args));
      return;
    }
    if (args.every((a) => a === undefined || a === null)) { replay.delete(m.name); return; }
    if (!r.key) replay.delete(m.name);
    if (!replay.has(m.name)) replay.set(m.name, new Map());
    replay.get(m.name).set(r.key ? r.key(args) : '', args);
  }

  function call(method, ...args) {
    if (closed) return Promise.reject(new Error('chemoswim client is closed'));
    if (failure) return Promise.reject(failure);
    if (!worker) start();
    if (failure) return Promise.reject(failure);
    const id = nextId++;
    const msg = { id, method, args };
    return new Promise((resolve, reject) => {
      pending.set(id, { resolve, reject });
      if (ready) worker.postMessage(msg);
      else queue.push({ msg, transfer: [] });
    });
  }

  start();

  const api = {
    addEventListener: events.addEventListener.bind(events),
    removeEventListener: events.removeEventListener.bind(events),
    call,
    train: {},
    get restarts() { return restarts; },
    /** The Error the client failed with for good (the worker could not start), else null. */
    get failure() { return failure; },
    close() {
      closed = true;
      try { worker?.terminate(); } catch { /* gone */ }
      for (const p of pending.values()) p.reject(new Error('chemoswim client is closed'));
      pending.clear();
    },
  };
  // the request members, from the method list: `client.step(n)`, `client.train.start(config)`, ...
  for (const m of METHODS) {
    if (!m.member) continue;
    const [group, name] = m.member.includes('.') ? m.member.split('.') : [null, m.member];
    (group ? api[group] : api)[name] = (...a) => {
      const args = m.wire ? m.wire(...a) : withDefaults(m, a);
      remember(m, args);
      return call(m.name, ...args);
    };
  }
  return api;
}
