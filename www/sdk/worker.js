// The chemoswim worker: owns the WebAssembly instance and serves the runtime protocol (worker-core.js).
// scripts/build.mjs bundles this file into pkg/worker-bundle.js, the source of the blob worker that
// client.js starts; it also runs as is as a module worker. It resolves no URL of its own:
//   worker -> client  {type: 'hello'}                       once, on start
//   client -> worker  {type: 'init', module}                a compiled WebAssembly.Module
//   worker -> client  {type: 'policy-request', rid, name}   a pretrained policy is needed
//   client -> worker  {type: 'policy', rid, text | error}   its JSON text (or why not)
//   worker -> client  {type: 'fatal', message}              the module could not be instantiated
// then serve() answers requests and posts 'ready'. Requests sent before that are queued.
import * as sdk from './index.js';
import { serve } from './worker-core.js';

const early = [];
const queue = (ev) => { if (ev.data?.id !== undefined) early.push(ev.data); };
self.addEventListener('message', queue);

const waiting = new Map();
let nextRid = 1;
const askClient = (name) => new Promise((resolve, reject) => {
  const rid = nextRid++;
  waiting.set(rid, { resolve, reject });
  self.postMessage({ type: 'policy-request', rid, name });
});

let started = false;
self.addEventListener('message', (ev) => {
  const msg = ev.data;
  if (msg?.type === 'policy') {
    const w = waiting.get(msg.rid);
    if (!w) return;
    waiting.delete(msg.rid);
    if (typeof msg.text === 'string') w.resolve(msg.text);
    else w.reject(new Error(msg.error ?? `no text for the pretrained policy (request ${msg.rid})`));
  } else if (msg?.type === 'init' && !started) {
    started = true;
    start(msg.module);
  }
});

async function start(module) {
  try {
    await sdk.init(module, { policies: askClient });
  } catch (e) {
    self.postMessage({ type: 'fatal', message: `could not instantiate the WebAssembly module: ${e?.message ?? e}` });
    return;
  }
  serve(self, sdk);
  self.removeEventListener('message', queue);
  for (const data of early) self.dispatchEvent(new MessageEvent('message', { data }));
}

self.postMessage({ type: 'hello' });
