// The worker side of the chemoswim runtime protocol, independent of where it runs: `serve(port, sdk)`
// answers requests `{id, method, args}` with `{id, ok, result}` or `{id, ok: false, error: {message}}`
// and pushes `{type: 'frame', frame}`, `{type: 'train', stats}` and `{type: 'crash', message}`.
// `port` is anything with postMessage/addEventListener('message') (a worker scope, a MessagePort).
// Frames carry transferable typed arrays; at most one frame per `frameInterval` ms is posted while
// running, so the main thread is never flooded however fast the simulation goes.
// `step(n)` (up to MAX_WORKER_STEPS) and `trainIterate(n)` run in chunks of about `budget` ms with a
// yield to the event loop between chunks: a `pause` or `stop` request sent after them is seen at the
// next chunk and ends them early (they then resolve with what was done). Arguments are checked as
// in the SDK (TypeError/RangeError messages naming the argument).
import * as check from './validate.js';

/** Most control steps of one worker `step(n)` request (run in stoppable chunks). */
export const MAX_WORKER_STEPS = 1e9;
/** Most iterations of one `trainIterate(n)` request. */
export const MAX_TRAIN_ITERATIONS = 100000;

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

  const methods = {
    version: () => sdk.version(),
    presets: () => sdk.presets(),
    hasTraining: () => sdk.hasTraining(),
    async load(spec = {}) {
      check.object('load(spec): spec', spec);
      const next = await sdk.withPretrained(() => (spec.config ? sdk.Simulation.fromConfig(spec.config) : sdk.Simulation.fromPreset(spec.preset, spec.overrides)));
      sim?.free();
      sim = next;
      info = spec.preset ? (sdk.presets().find((p) => p.name === spec.preset || p.movie === spec.preset) ?? null) : null;
      const result = { config: sim.config(), walls: sim.walls(), metrics: sim.metrics(), preset: info && { name: info.name, title: info.title, movie: info.movie, description: info.description } };
      frame();
      return result;
    },
    async step(n = 1) {
      check.integer('step(n): n', n, 1, MAX_WORKER_STEPS);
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
      // not check.object: stepsPerSecond may be Infinity (as fast as possible)
      const o = check.options('run(opts): opts', opts);
      need();
      const r = o.stepsPerSecond ?? Infinity;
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
    setParam(name, value) { need().setParam(name, value); if (!running) frame(); return true; },
    setSource(i, x, y, strength) { need().setSource(i, x, y, strength); if (!running) frame(); return true; },
    async setDriver(d) { need(); await sdk.withPretrained(() => sim.setDriver(d)); return true; },
    setAction(a) { need().setAction(a); return true; },
    setView(v) {
      if (v !== undefined && v !== null) {
        check.object('setView(view): view', v);
        check.grid(v.x0, v.y0, v.x1, v.y1, v.nx, v.ny);
      }
      view = v ?? null;
      if (sim && !running) frame();
      return true;
    },
    metrics: () => need().metrics(),
    // Training: `config.level` is "low" (default: primitive skills) or "high" (chemotaxis over the
    // pretrained primitives); the rest is the trainer's short-form config.
    async trainStart(config = {}) {
      check.object('trainStart(config): config', config);
      if (!sdk.hasTraining()) throw new Error('this build has no in-browser trainer');
      const { level = 'low', ...rest } = config;
      if (level !== 'low' && level !== 'high') throw new Error(`trainStart: level must be "low" or "high" (got ${JSON.stringify(level)})`);
      const next = level === 'high' ? await sdk.HighTrainer.load(rest) : sdk.LowTrainer.create(rest);
      trainer?.free?.();
      trainer = next;
      return { seed: trainer.config().ppo.seed };
    },
    async trainIterate(n = 1) {
      check.integer('trainIterate(n): n', n, 1, MAX_TRAIN_ITERATIONS);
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
    bench(robot = 'flagellar', hinges = 9, seconds = 2) {
      if (!(seconds > 0 && seconds <= 60)) throw new Error(`bench: seconds must be in (0, 60] (got ${seconds})`);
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
    if (ev.data.method === 'pause' || ev.data.method === 'stop') stops++;
    const m = stops;
    queue = queue.then(() => handle(ev.data, m));
  });
  if (port.start) port.start();
  post({ type: 'ready', version: sdk.version() });
  return { methods };
}
