// The worker side of the chemoswim runtime protocol, independent of where it runs: `serve(port, sdk)`
// answers requests `{id, method, args}` with `{id, ok, result}` or `{id, ok: false, error: {message}}`
// and pushes `{type: 'frame', frame}`, `{type: 'train', stats}` and `{type: 'crash', message}`.
// `port` is anything with postMessage/addEventListener('message') (a worker scope, a MessagePort).
// Frames carry transferable typed arrays; at most one frame per `frameInterval` ms is posted while
// running, so the main thread is never flooded however fast the simulation goes.
// `step(n)` (up to MAX_WORKER_STEPS) and `trainIterate(n)` run in chunks of about `budget` ms with a
// yield to the event loop between chunks: a `pause` or `stop` request sent after them is seen at the
// next chunk and ends them early (they then resolve with what was done). The methods, their
// defaults and argument checks (TypeError/RangeError messages naming the argument, as in the SDK)
// are those of the protocol's method list (./methods.js); this module has their handlers.
import * as check from './validate.js';
import { METHODS, MAX_WORKER_STEPS, MAX_TRAIN_ITERATIONS, checkedArgs } from './methods.js';

export { MAX_WORKER_STEPS, MAX_TRAIN_ITERATIONS };

// a 'control' request (pause, stop) ends a long request in progress: it is counted as it arrives
const CONTROLS = new Set(METHODS.filter((m) => m.kind === 'control').map((m) => m.name));

const now = () => (typeof performance !== 'undefined' ? performance.now() : Date.now());

function makeYield() {
  // setTimeout(0) is clamped to 4 ms when nested; a MessageChannel round trip is not.
  const ch = new MessageChannel();
  const queue = [];
  ch.port1.onmessage = () => queue.shift()?.();
  if (ch.port1.unref) ch.port1.unref();
  let lastTimer = now();
  return (fn) => {
    // every 50 ms go through the timer queue too, so timers of the same thread are not starved
    if (now() - lastTimer > 50) { lastTimer = now(); setTimeout(fn, 0); return; }
    queue.push(fn);
    ch.port2.postMessage(0);
  };
}

export function serve(port, sdk, options = {}) {
  const frameInterval = options.frameInterval ?? 1000 / 60;
  const budget = options.budget ?? 12; // ms of stepping between yields
  const yieldNow = makeYield();
  let sim = null;
  let info = null;
  let view = null;
  let running = false;
  let rate = Infinity; // control steps per second
  let lastTick = 0;
  let owed = 0;
  let lastFrame = -Infinity;
  let trainer = null;
  let crashed = false;
  // every pause/stop request that arrives bumps `stops`; a long request started with mark m stops
  // once `stops > m` (so a pause sent before a step does not cut that step short)
  let stops = 0;
  let mark = 0;
  const stopped = (m) => stops > m;
  const pauseNow = () => new Promise((r) => yieldNow(r));

  const post = (msg, transfer = []) => port.postMessage(msg, transfer);

  function frame() {
    const f = sim.frame();
    const transfer = [f.nodes.buffer, f.concentrations.buffer, f.pressures.buffer, f.sources.buffer];
    if (view) {
      const { x0, y0, x1, y1, nx, ny } = view;
      if (view.concentration) {
        f.concentration = { x0, y0, x1, y1, nx, ny, data: Float32Array.from(sim.sampleConcentration(x0, y0, x1, y1, nx, ny)) };
        transfer.push(f.concentration.data.buffer);
      }
      if (view.vorticity) {
        f.vorticity = { x0, y0, x1, y1, nx, ny, data: Float32Array.from(sim.sampleVorticity(x0, y0, x1, y1, nx, ny)) };
        transfer.push(f.vorticity.data.buffer);
      }
    }
    f.running = running;
    f.sent = now();
    post({ type: 'frame', frame: f }, transfer);
    lastFrame = now();
  }

  function need() {
    if (!sim) throw new Error('no scene loaded: call load() first');
    return sim;
  }

  function tick() {
    if (!running || crashed) return;
    try {
      const t0 = now();
      if (rate === Infinity) {
        owed = Infinity;
      } else {
        owed = Math.min(owed + ((t0 - lastTick) / 1000) * rate, rate); // at most 1 s of backlog
      }
      lastTick = t0;
      let batch = 1;
      while (owed >= 1 && now() - t0 < budget) {
        const n = Math.min(batch, owed === Infinity ? batch : Math.floor(owed), sdk.MAX_STEPS_PER_CALL ?? check.MAX_STEPS_PER_CALL);
        const s = now();
        sim.step(n);
        owed -= n;
        if (now() - s < 2) batch *= 2;
      }
      if (now() - lastFrame >= frameInterval) frame();
    } catch (e) {
      running = false;
      return fail(e);
    }
    if (rate === Infinity) yieldNow(tick);
    else setTimeout(tick, Math.max(1, Math.min(frameInterval, 1000 / rate)));
  }

  function fail(e) {
    if (e?.name === 'ChemoswimCrash') {
      crashed = true;
      post({ type: 'crash', message: e.message });
      return true;
    }
    post({ type: 'error', message: String(e?.message ?? e) });
    return false;
  }

  // a method declared with `forward` calls the SDK's or the scene's function of its name
  function forwarded(m) {
    if (m.forward === 'sdk') return (...args) => sdk[m.name](...args);
    return (...args) => {
      const result = need()[m.name](...args);
      if (m.kind === 'query') return result;
      if (m.frame && !running) frame();
      return true;
    };
  }

  // the handlers of the other declared methods, called with their arguments defaulted and checked
  const handlers = {
    async load(spec) {
      const next = await sdk.withPretrained(() => (spec.config ? sdk.Simulation.fromConfig(spec.config) : sdk.Simulation.fromPreset(spec.preset, spec.overrides)));
      sim?.free();
      sim = next;
      info = spec.preset ? (sdk.presets().find((p) => p.name === spec.preset || p.movie === spec.preset) ?? null) : null;
      const result = { config: sim.config(), walls: sim.walls(), metrics: sim.metrics(), preset: info && { name: info.name, title: info.title, movie: info.movie, description: info.description } };
      frame();
      return result;
    },
    async step(n) {
      need();
      const m = mark;
      const max = sdk.MAX_STEPS_PER_CALL ?? check.MAX_STEPS_PER_CALL;
      let left = n, chunk = 1, slice = now();
      while (left > 0) {
        const k = Math.min(left, chunk, max);
        const t0 = now();
        sim.step(k);
        left -= k;
        const dt = now() - t0;
        if (dt < budget / 4) chunk *= 2;
        else if (dt > budget && chunk > 1) chunk = Math.ceil(chunk / 2);
        if (left > 0 && now() - slice >= budget) {
          if (now() - lastFrame >= frameInterval) frame();
          await pauseNow();
          slice = now();
          if (stopped(m) || crashed) break;
        }
      }
      frame();
      return sim.metrics();
    },
    run(opts) {
      need();
      const r = opts.stepsPerSecond ?? Infinity;
      if (typeof r !== 'number' || !(r > 0)) throw new RangeError(`run: stepsPerSecond must be a number > 0 (got ${r})`);
      rate = r;
      if (!running) { running = true; lastTick = now(); owed = 0; yieldNow(tick); }
      return true;
    },
    pause() { running = false; if (sim) frame(); return true; },
    /** `pause()` that also says so to a step or training request in progress (both stop it). */
    stop() { running = false; if (sim) frame(); return true; },
    setSpeed(stepsPerSecond) {
      const r = stepsPerSecond ?? Infinity;
      if (typeof r !== 'number' || !(r > 0)) throw new RangeError(`setSpeed: stepsPerSecond must be a number > 0 (got ${r})`);
      rate = r;
      return true;
    },
    async setDriver(d) { need(); await sdk.withPretrained(() => sim.setDriver(d)); return true; },
    setView(v) {
      view = v ?? null;
      if (sim && !running) frame();
      return true;
    },
    // Training: `config.level` is "low" (default: primitive skills) or "high" (chemotaxis over the
    // pretrained primitives); the rest is the trainer's short-form config.
    async trainStart(config) {
      if (!sdk.hasTraining()) throw new Error('this build has no in-browser trainer');
      const { level = 'low', ...rest } = config;
      if (level !== 'low' && level !== 'high') throw new Error(`trainStart: level must be "low" or "high" (got ${JSON.stringify(level)})`);
      const next = level === 'high' ? await sdk.HighTrainer.load(rest) : sdk.LowTrainer.create(rest);
      trainer?.free?.();
      trainer = next;
      return { seed: trainer.config().ppo.seed };
    },
    async trainIterate(n) {
      if (!trainer) throw new Error('call trainStart() first');
      const m = mark;
      const out = [];
      for (let i = 0; i < n; i++) {
        const s = trainer.iterate();
        out.push(s);
        post({ type: 'train', stats: s });
        if (i + 1 < n) {
          await pauseNow();
          if (stopped(m) || crashed) break;
        }
      }
      return out;
    },
    trainPolicy() { if (!trainer) throw new Error('call trainStart() first'); return trainer.policyJson(); },
    /** Control steps per second of the native benchmark's scene (`chemoswim bench`) in this worker. */
    bench(robot, hinges, seconds) {
      sdk.benchSteps(robot, hinges, 5); // warm up (and check the arguments)
      let steps = 0, batch = 5;
      const t0 = now();
      while (now() - t0 < seconds * 1000) {
        sdk.benchSteps(robot, hinges, batch);
        steps += batch;
        batch = Math.min(batch * 2, 200);
      }
      return steps / ((now() - t0) / 1000);
    },
    __panic: () => sdk.__panicForTest(),
  };
  const unlisted = Object.keys(handlers).filter((name) => !METHODS.some((m) => m.name === name && !m.forward));
  const unhandled = METHODS.filter((m) => !m.forward && !Object.hasOwn(handlers, m.name)).map((m) => m.name);
  if (unlisted.length || unhandled.length) throw new Error(`worker-core: handlers and methods.js disagree (not listed or forwarded: ${unlisted}; no handler: ${unhandled})`);
  const methods = Object.fromEntries(METHODS.map((m) => {
    const fn = m.forward ? forwarded(m) : handlers[m.name];
    return [m.name, (...args) => fn(...checkedArgs(m, args))];
  }));

  // Requests run one after another in arrival order, also when one has to wait (a policy fetch).
  let queue = Promise.resolve();
  async function handle({ id, method, args = [] }, m) {
    if (crashed) return post({ id, ok: false, error: { message: 'the worker has crashed', crash: true } });
    const fn = typeof method === 'string' && Object.hasOwn(methods, method) ? methods[method] : null;
    if (!fn) return post({ id, ok: false, error: { message: `unknown method ${JSON.stringify(String(method))}` } });
    if (!Array.isArray(args)) return post({ id, ok: false, error: { message: `${method}: args must be an array` } });
    try {
      mark = m;
      post({ id, ok: true, result: await fn(...args) });
    } catch (e) {
      const crash = e?.name === 'ChemoswimCrash';
      post({ id, ok: false, error: { message: String(e?.message ?? e), crash } });
      if (crash) fail(e);
    }
  }
  port.addEventListener('message', (ev) => {
    if (ev.data?.id === undefined) return;
    if (CONTROLS.has(ev.data.method)) stops++;
    const m = stops;
    queue = queue.then(() => handle(ev.data, m));
  });
  if (port.start) port.start();
  post({ type: 'ready', version: sdk.version() });
  return { methods };
}
