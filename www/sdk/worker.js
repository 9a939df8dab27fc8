// The chemoswim module worker: owns the WebAssembly instance and serves the runtime protocol.
import * as sdk from './index.js';
import { serve } from './worker-core.js';

const pending = [];
const early = (ev) => pending.push(ev);
self.addEventListener('message', early);
sdk.init().then(
  () => {
    serve(self, sdk);
    self.removeEventListener('message', early);
    for (const ev of pending) self.dispatchEvent(new MessageEvent('message', { data: ev.data }));
  },
  (e) => self.postMessage({ type: 'crash', message: `could not load the WebAssembly module: ${e?.message ?? e}` }),
);
