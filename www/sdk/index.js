// chemoswim SDK: a small wrapper over the wasm-bindgen package in pkg/ (wasm-pack --target web).
// Works in browsers (<script type="module">), module workers and bundlers; Node uses ./node.js.
// It adds no physics: it converts calls, detects a dead (trapped) instance and names the panic.
import initWasm, * as wasm from '../../pkg/chemoswim.js';
import { ChemoswimCrash } from './errors.js';
import { compileWasm, policyLoader } from './assets.js';
import * as check from './validate.js';

export { MAX_STEPS_PER_CALL, MAX_GRID_SIDE } from './validate.js';

let ready = null;
let dead = null;

export { ChemoswimCrash };

let policyText = policyLoader();

/**
 * Loads the WebAssembly module once. `input`: omitted (the .wasm inlined in the package, no URL to
 * resolve), the URL of a .wasm file, its bytes, a WebAssembly.Module, or a `Response`/promise of one.
 * `options.policies`: where `loadPretrained` gets the shipped policies: a base URL holding
 * `<name>.json`, or a function `name => Promise<JSON text>` (default: the package's own modules).
 * A failed load can be retried by calling `init` again.
 */
export function init(input, options = {}) {
  if (options?.policies !== undefined) policyText = policyLoader(options.policies);
  if (!ready) {
    // wasm-bindgen takes a Module, a Response or a promise of one as is; the rest goes through compileWasm
    const asIs = input instanceof WebAssembly.Module || (typeof Response === 'function' && input instanceof Response) || typeof input?.then === 'function';
    ready = Promise.resolve(asIs ? input : compileWasm(input))
      .then((module_or_path) => initWasm({ module_or_path }))
      .then(() => undefined, (e) => { ready = null; throw e instanceof Error ? e : new Error(String(e)); });
  }
  return ready;
}

function guard(fn) {
  if (dead) throw new ChemoswimCrash(dead);
  if (!ready) throw new Error('chemoswim: call `await init()` first');
  try {
    return fn();
  } catch (e) {
    if (e instanceof WebAssembly.RuntimeError) {
      let msg = null;
      try { msg = wasm.lastPanic(); } catch { /* the instance is gone */ }
      dead = msg || `chemoswim: the WebAssembly instance trapped (${e.message})`;
      throw new ChemoswimCrash(dead);
    }
    throw e;
  }
}

/** Whether the instance has trapped; if so, the message. */
export function crashed() { return dead; }
export function version() { return guard(() => wasm.version()); }
export function presets() { return guard(() => wasm.presets()); }
export function preset(name) { check.string('preset(name): name', name); return guard(() => wasm.preset(name)); }
export function probe(input) {
  const text = check.jsonText('probe(input): input', input);
  return guard(() => wasm.probe(text));
}
/**
 * Runs `steps` (1 to MAX_STEPS_PER_CALL) control steps of the native benchmark scene; returns the
 * number of Stokes solves.
 */
export function benchSteps(robot, hinges, steps) {
  check.string('benchSteps(robot): robot', robot);
  check.integer('benchSteps(hinges): hinges', hinges, 0, 2 ** 31 - 1);
  check.steps('benchSteps(steps): steps', steps);
  return guard(() => wasm.benchSteps(robot, hinges, steps));
}
/** Names of the shipped pretrained policies. */
export function pretrainedNames() { return guard(() => wasm.pretrainedNames()); }
/** Whether the weights of the shipped policy `name` are loaded. */
export function isPretrainedLoaded(name) {
  check.string('isPretrainedLoaded(name): name', name);
  return guard(() => wasm.isPretrainedLoaded(name));
}
/** Hands the instance a shipped policy's JSON text yourself (e.g. fetched from your own server). */
export function registerPretrained(name, json) {
  check.string('registerPretrained(name): name', name);
  const text = check.jsonText('registerPretrained(json): json', json);
  return guard(() => wasm.registerPretrained(name, text));
}

/**
 * Loads shipped policies into the instance (all of them without an argument). The .wasm leaves the
 * weights out; each policy is fetched on first use from where `init`'s `options.policies` says
 * (default: its own module `pkg/policies/<name>.js` in the package).
 */
export async function loadPretrained(names) {
  if (!ready) throw new Error('chemoswim: call `await init()` first');
  await ready;
  const shipped = pretrainedNames();
  const list = names === undefined ? shipped : Array.isArray(names) ? names : [names];
  for (const name of list) {
    if (!shipped.includes(name)) throw new Error(`chemoswim: no pretrained policy "${name}" (shipped: ${shipped.join(', ')})`);
    if (isPretrainedLoaded(name)) continue;
    registerPretrained(name, await policyText(name));
  }
}

const MISSING = /pretrained policy "([^"]+)" is not loaded/;
/**
 * Runs `fn` (a synchronous SDK call such as `() => Simulation.fromPreset('S4')`), loading the shipped
 * policies it turns out to need; resolves to its result.
 */
export async function withPretrained(fn) {
  for (let tries = 0; ; tries++) {
    try {
      return fn();
    } catch (e) {
      const m = MISSING.exec(e?.message ?? '');
      if (!m || tries > 8) throw e;
      await loadPretrained([m[1]]);
    }
  }
}

/** Whether this build has the in-browser trainer. */
export function hasTraining() { return typeof wasm.LowTrainer === 'function'; }
/** Test hook: makes the instance panic. */
export function __panicForTest() { return guard(() => wasm.__panicForTest()); }

/** A running scene. Call `free()` when done (or use `using`). */
export class Simulation {
  #raw;
  constructor(raw) { this.#raw = raw; }
  static fromPreset(name, overrides) {
    check.string('Simulation.fromPreset(name): name', name);
    const o = check.object('Simulation.fromPreset(overrides): overrides', overrides, { optional: true });
    return new Simulation(guard(() => wasm.Simulation.fromPreset(name, o)));
  }
  static fromConfig(config) {
    check.object('Simulation.fromConfig(config): invalid scene config: config', config);
    return new Simulation(guard(() => wasm.Simulation.fromConfig(config)));
  }
  /** `fromPreset` that first loads the pretrained policies the scene needs. */
  static load(name, overrides) { return withPretrained(() => Simulation.fromPreset(name, overrides)); }
  #call(f) {
    if (!this.#raw) throw new Error('chemoswim: this Simulation was freed');
    return guard(() => f(this.#raw));
  }
  config() { return this.#call((s) => s.config()); }
  /** Advances `n` control steps, an integer in [1, MAX_STEPS_PER_CALL] (the call blocks until done). */
  step(n = 1) { check.steps('Simulation.step(n): n', n); this.#call((s) => s.step(n)); return this; }
  setAction(a) { const v = check.numbers('Simulation.setAction(a): a', a); this.#call((s) => s.setAction(v)); return this; }
  setDriver(d) {
    if (typeof d !== 'string') check.object('Simulation.setDriver(driver): driver', d);
    this.#call((s) => s.setDriver(d));
    return this;
  }
  nodes() { return this.#call((s) => s.nodes()); }
  pressures() { return this.#call((s) => s.pressures()); }
  concentrations() { return this.#call((s) => s.concentrations()); }
  metrics() { return this.#call((s) => s.metrics()); }
  sources() { return this.#call((s) => s.sources()); }
  setSource(i, x, y, strength) {
    check.integer('Simulation.setSource(i): i', i, 0, 2 ** 31 - 1);
    check.number('Simulation.setSource(x): x', x);
    check.number('Simulation.setSource(y): y', y);
    check.number('Simulation.setSource(strength): strength', strength);
    this.#call((s) => s.setSource(i, x, y, strength));
    return this;
  }
  setParam(name, value) {
    check.string('Simulation.setParam(name): name', name);
    check.number('Simulation.setParam(value): value', value);
    this.#call((s) => s.setParam(name, value));
    return this;
  }
  /** The concentration on an `nx` by `ny` grid (each 1 to MAX_GRID_SIDE) over `[x0, x1] x [y0, y1]`. */
  sampleConcentration(x0, y0, x1, y1, nx, ny) {
    check.grid(x0, y0, x1, y1, nx, ny);
    return this.#call((s) => s.sampleConcentration(x0, y0, x1, y1, nx, ny));
  }
  sampleVorticity(x0, y0, x1, y1, nx, ny) {
    check.grid(x0, y0, x1, y1, nx, ny);
    return this.#call((s) => s.sampleVorticity(x0, y0, x1, y1, nx, ny));
  }
  walls() { return this.#call((s) => s.walls()); }
  /** Everything a renderer needs after a step. */
  frame() {
    return { nodes: this.nodes(), concentrations: this.concentrations(), pressures: this.pressures(), sources: this.sources(), metrics: this.metrics() };
  }
  free() {
    if (this.#raw && !dead) this.#raw.free();
    this.#raw = null;
  }
  [Symbol.dispose]() { this.free(); }
}

class Trainer {
  #raw;
  #kind;
  constructor(raw, kind) { this.#raw = raw; this.#kind = kind; }
  #call(f) {
    if (!this.#raw) throw new Error(`chemoswim: this ${this.#kind} was freed`);
    return guard(() => f(this.#raw));
  }
  config() { return this.#call((t) => t.config()); }
  /** One PPO iteration; returns its learning-curve row. */
  iterate() { return this.#call((t) => t.iterate()); }
  curve() { return this.#call((t) => t.curve()); }
  iteration() { return this.#call((t) => t.iteration()); }
  policyJson() { return this.#call((t) => t.policyJson()); }
  checkpointJson() { return this.#call((t) => t.checkpointJson()); }
  free() { if (this.#raw && !dead) this.#raw.free(); this.#raw = null; }
  [Symbol.dispose]() { this.free(); }
}

/** The lower-level PPO trainer (primitive skills), one iteration at a time. */
export class LowTrainer extends Trainer {
  constructor(raw) { super(raw, 'LowTrainer'); }
  /** `config`: `{robot, hinges, skill, lambda, seed, ppo}` (short form) or a full `{env, ppo}`. */
  static create(config = {}) {
    check.object('LowTrainer.create(config): config', config);
    return new LowTrainer(guard(() => wasm.LowTrainer.create(config)));
  }
  /** Resumes from `checkpointJson()` text (or the object it parses to). */
  static fromCheckpointJson(text) {
    const t = check.jsonText('LowTrainer.fromCheckpointJson(text): text', text);
    return new LowTrainer(guard(() => wasm.LowTrainer.fromCheckpointJson(t)));
  }
}

/** The higher-level PPO trainer (chemotaxis over the pretrained primitives), one iteration at a time. */
export class HighTrainer extends Trainer {
  constructor(raw) { super(raw, 'HighTrainer'); }
  /** `config`: `{robot, hinges, disturbance, flow, seed, ppo}` (short form) or a full `{env, ppo}`. */
  static create(config = {}) {
    check.object('HighTrainer.create(config): config', config);
    return new HighTrainer(guard(() => wasm.HighTrainer.create(config)));
  }
  /** Resumes from `checkpointJson()` text (or the object it parses to). */
  static fromCheckpointJson(text) {
    const t = check.jsonText('HighTrainer.fromCheckpointJson(text): text', text);
    return new HighTrainer(guard(() => wasm.HighTrainer.fromCheckpointJson(t)));
  }
  /** `create` that first loads the robot's pretrained primitives. */
  static load(config = {}) { return withPretrained(() => HighTrainer.create(config)); }
}
