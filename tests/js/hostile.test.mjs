// Hostile arguments to every public entry point of the SDK (Node, the built pkg/): each call either
// works or throws a TypeError/RangeError naming the argument (or the library's Error), and the
// WebAssembly instance keeps working afterwards. Also the worker protocol (serve() over a
// MessageChannel): bad requests are answered with errors, and a long step(n) can be stopped.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as sdk from '../../www/sdk/node.js';
import * as raw from '../../pkg/chemoswim.js';
import { serve, MAX_WORKER_STEPS } from '../../www/sdk/worker-core.js';

await sdk.init();

const cyclic = {}; cyclic.self = cyclic;
let deep = {}; for (let i = 0; i < 200; i++) deep = { a: deep };
const HOSTILE = [
  undefined, null, true, 0, -1, 1.5, NaN, Infinity, -Infinity, 2 ** 32 + 5, 2 ** 53, 1e308, -0,
  '', 'abc', '42', '\u0000', 'x'.repeat(5000), 10n, Symbol('s'), () => 1, {}, [], [1, 2], [NaN],
  { length: 3 }, new Float64Array([NaN]), new Uint8Array(4), new Map(), new Date(0), cyclic, deep,
  Object.create(null), { toString: () => 'S1' }, { valueOf: () => 5 },
];
const describe = (v) => (typeof v === 'symbol' ? String(v) : typeof v === 'bigint' ? `${v}n` : typeof v === 'function' ? 'fn' : v === cyclic ? 'cyclic' : v === deep ? 'deep' : (() => { try { return JSON.stringify(v)?.slice(0, 30) ?? String(v); } catch { return String(v); } })());

// The instance still works: a scene builds, steps and reports finite numbers.
function alive(where) {
  assert.equal(sdk.crashed(), null, `instance trapped after ${where}`);
  const s = sdk.Simulation.fromPreset('S1');
  s.step(1);
  assert.equal(s.metrics().steps, 1, where);
  assert.ok(s.nodes().every(Number.isFinite), where);
  s.free();
}

// What a value is for an argument of each kind: 'ok' (passes the wrapper's checks; the library may
// still refuse it with an Error), TypeError or RangeError.
const isInt = (v) => typeof v === 'number' && Number.isInteger(v);
const KIND = {
  string: (v) => (typeof v === 'string' ? 'ok' : TypeError),
  number: (v) => (typeof v !== 'number' ? TypeError : Number.isFinite(v) ? 'ok' : RangeError),
  steps: (v, _optional, dflt) => (v === undefined && dflt ? 'ok' : typeof v !== 'number' ? TypeError : isInt(v) && v >= 1 && v <= sdk.MAX_STEPS_PER_CALL ? 'ok' : RangeError),
  index: (v) => (typeof v !== 'number' ? TypeError : isInt(v) && v >= 0 && v < 2 ** 31 ? 'ok' : RangeError),
  side: (v) => (typeof v !== 'number' ? TypeError : isInt(v) && v >= 1 && v <= sdk.MAX_GRID_SIDE ? 'ok' : RangeError),
  object: (v, optional, dflt) => {
    if ((v === undefined || v === null) && optional) return 'ok';
    if (v === undefined && dflt) return 'ok';
    if (v === null || typeof v !== 'object' || Array.isArray(v) || ArrayBuffer.isView(v)) return TypeError;
    if (v === cyclic) return TypeError;
    if (v === deep) return RangeError;
    const p = Object.getPrototypeOf(v);
    return p === Object.prototype || p === null ? 'ok' : TypeError;
  },
  json: (v) => (typeof v === 'string' ? 'ok' : KIND.object(v)),
  driver: (v) => (typeof v === 'string' ? 'ok' : KIND.object(v)),
  numbers: (v) => {
    if (!(Array.isArray(v) || (ArrayBuffer.isView(v) && !(v instanceof DataView)))) return TypeError;
    for (const x of v) { if (typeof x !== 'number') return TypeError; if (!Number.isFinite(x)) return RangeError; }
    return 'ok';
  },
};

function expectOutcome(label, argName, expected, fn) {
  let err = null;
  try { fn(); } catch (e) { err = e; }
  if (err) {
    assert.ok(err instanceof Error, `${label}: threw a non-Error ${err}`);
    assert.notEqual(err.name, 'ChemoswimCrash', `${label}: ${err.message}`);
  }
  if (expected !== 'ok') {
    assert.ok(err instanceof expected, `${label}: expected ${expected.name}, got ${err ? `${err.name}: ${err.message}` : 'no error'}`);
    assert.ok(err.message.includes(argName), `${label}: "${err.message}" does not name ${argName}`);
  }
  alive(label);
  return err;
}

const scene = () => sdk.Simulation.fromPreset('S1');
const small = { robot: 'flagellar', hinges: 3, ppo: { num_envs: 2, steps_per_env: 8, minibatch_size: 8, hidden: [8], update_epochs: 1 } };

// Every exported function and method: [label, argument kinds (with the argument's name), call, valid arguments].
const ENTRY = [
  ['preset', [['string', 'name']], (a) => sdk.preset(...a), ['S1']],
  ['probe', [['json', 'input']], (a) => sdk.probe(...a), [{ robot: 'flagellar', hinges: 3, angles: [0, 0, 0], rates: [1, 0, 0] }]],
  ['benchSteps', [['string', 'robot'], ['index', 'hinges'], ['steps', 'steps']], (a) => sdk.benchSteps(...a), ['flagellar', 3, 1]],
  ['isPretrainedLoaded', [['string', 'name']], (a) => sdk.isPretrainedLoaded(...a), ['flagellar9-propel']],
  ['registerPretrained', [['string', 'name'], ['json', 'json']], (a) => sdk.registerPretrained(...a), ['flagellar9-nothing', '{}']],
  ['Simulation.fromPreset', [['string', 'name'], ['object?', 'overrides']], (a) => sdk.Simulation.fromPreset(...a).free(), ['S1', { dt: 0.1 }]],
  ['Simulation.fromConfig', [['object', 'config']], (a) => sdk.Simulation.fromConfig(...a).free(), [sdk.preset('S1')]],
  ['Simulation.step', [['steps=', 'n']], (a) => { const s = scene(); try { s.step(...a); } finally { s.free(); } }, [2]],
  ['Simulation.setAction', [['numbers', 'a']], (a) => { const s = scene(); try { s.setAction(...a); } finally { s.free(); } }, [new Array(9).fill(0.1)]],
  ['Simulation.setDriver', [['driver', 'driver']], (a) => { const s = scene(); try { s.setDriver(...a); } finally { s.free(); } }, ['idle']],
  ['Simulation.setSource', [['index', 'i'], ['number', 'x'], ['number', 'y'], ['number', 'strength']],
    (a) => { const s = sdk.Simulation.fromPreset('S4'); try { s.setSource(...a); } finally { s.free(); } }, [0, 1, 1, 1]],
  ['Simulation.setParam', [['string', 'name'], ['number', 'value']], (a) => { const s = sdk.Simulation.fromPreset('S9'); try { s.setParam(...a); } finally { s.free(); } }, ['uv', 0.01]],
  ...['sampleConcentration', 'sampleVorticity'].map((m) => [`Simulation.${m}`,
    [['number', 'x0'], ['number', 'y0'], ['number', 'x1'], ['number', 'y1'], ['side', 'nx'], ['side', 'ny']],
    (a) => { const s = scene(); try { s[m](...a); } finally { s.free(); } }, [-1, -1, 1, 1, 4, 3]]),
  ['LowTrainer.create', [['object=', 'config']], (a) => sdk.LowTrainer.create(...a).free(), [small]],
  ['LowTrainer.fromCheckpointJson', [['json', 'text']], (a) => sdk.LowTrainer.fromCheckpointJson(...a).free(), ['{}']],
  ['HighTrainer.create', [['object=', 'config']], (a) => sdk.HighTrainer.create(...a).free(), [{ hinges: 9, ppo: small.ppo }]],
  ['HighTrainer.fromCheckpointJson', [['json', 'text']], (a) => sdk.HighTrainer.fromCheckpointJson(...a).free(), ['{}']],
];

test('a table of hostile values for every argument of every entry point', () => {
  let calls = 0;
  for (const [label, kinds, call, valid] of ENTRY) {
    expectOutcome(`${label}(valid)`, '', 'ok', () => call(valid));
    kinds.forEach(([kind, argName], pos) => {
      // `?`: undefined and null are allowed; `=`: the argument has a default (undefined is allowed)
      const optional = kind.endsWith('?');
      const dflt = kind.endsWith('=');
      const k = KIND[kind.replace(/[?=]$/, '')];
      for (const v of HOSTILE) {
        const args = valid.slice();
        args[pos] = v;
        // a valid count of steps or grid side is run as given: keep those calls small
        if ((kind === 'steps' && v === sdk.MAX_STEPS_PER_CALL) || (kind === 'side' && typeof v === 'number' && v > 64 && v <= sdk.MAX_GRID_SIDE)) continue;
        expectOutcome(`${label}(${argName} = ${describe(v)})`, argName, k(v, optional, dflt), () => call(args));
        calls++;
      }
    });
  }
  // the argument-free entry points ignore extra arguments
  for (const f of ['version', 'presets', 'pretrainedNames', 'hasTraining', 'crashed']) {
    for (const v of HOSTILE) { sdk[f](v); calls++; }
  }
  const s = scene();
  for (const m of ['config', 'nodes', 'pressures', 'concentrations', 'metrics', 'sources', 'walls', 'frame']) {
    for (const v of HOSTILE.slice(0, 12)) { s[m](v); calls++; }
  }
  s.free();
  assert.ok(calls > 900, `${calls} calls`);
});

test('the calls that trapped the instance before throw TypeError/RangeError naming the argument', () => {
  const cases = [
    [() => sdk.Simulation.fromPreset(42), TypeError, /fromPreset\(name\)/],
    [() => sdk.Simulation.fromPreset({}), TypeError, /fromPreset\(name\)/],
    [() => sdk.preset(42), TypeError, /preset\(name\)/],
    [() => sdk.isPretrainedLoaded(5), TypeError, /isPretrainedLoaded\(name\)/],
    [() => sdk.registerPretrained(5, 'x'), TypeError, /registerPretrained\(name\)/],
    [() => sdk.registerPretrained('flagellar9-propel', 5), TypeError, /registerPretrained\(json\)/],
    [() => sdk.benchSteps(5, 9, 1), TypeError, /benchSteps\(robot\)/],
    [() => scene().setParam(42, 1), TypeError, /setParam\(name\)/],
    [() => sdk.LowTrainer.fromCheckpointJson(42), TypeError, /fromCheckpointJson\(text\)/],
  ];
  for (const [f, type, re] of cases) {
    assert.throws(f, (e) => e instanceof type && re.test(e.message));
    alive(re.source);
  }
  // an object where JSON text is expected is read as that JSON (the library answers)
  assert.throws(() => sdk.registerPretrained('flagellar9-propel', {}), /missing string field "format"/);
  const t = sdk.LowTrainer.create(small);
  t.iterate();
  const resumed = sdk.LowTrainer.fromCheckpointJson(JSON.parse(t.checkpointJson()));
  assert.equal(resumed.iteration(), 1);
  assert.throws(() => sdk.LowTrainer.fromCheckpointJson({ format: 'x' }), /checkpoint/);
  t.free(); resumed.free();
  alive('checkpoints');
});

test('step(n) takes an integer in [1, MAX_STEPS_PER_CALL]', () => {
  assert.equal(sdk.MAX_STEPS_PER_CALL, 10000);
  const s = scene();
  for (const [n, type] of [[NaN, RangeError], ['abc', TypeError], [2 ** 32 + 5, RangeError], [1.5, RangeError], [1e7, RangeError], [0, RangeError], [-3, RangeError], [sdk.MAX_STEPS_PER_CALL + 1, RangeError], ['5', TypeError], [null, TypeError]]) {
    assert.throws(() => s.step(n), (e) => e instanceof type && /step\(n\)/.test(e.message), String(n));
  }
  assert.equal(s.metrics().steps, 0);
  s.step(3).step();
  assert.equal(s.metrics().steps, 4);
  s.free();
  // the raw package refuses out-of-range counts too
  const r = raw.Simulation.fromPreset('S1', null);
  assert.throws(() => r.step(0), /n must be an integer in \[1, 10000\]/);
  assert.throws(() => r.step(10001), /n must be an integer in \[1, 10000\]/);
  r.free();
  alive('step');
});

test('NaN and Infinity in configs are refused by name, in the SDK and in the raw package', () => {
  assert.throws(() => sdk.Simulation.fromPreset('S13', { channel_gap: NaN }), (e) => e instanceof RangeError && /overrides\.channel_gap/.test(e.message));
  assert.throws(() => sdk.Simulation.fromPreset('S1', { start: [0, Infinity] }), (e) => e instanceof RangeError && /overrides\.start\[1\]/.test(e.message));
  assert.throws(() => sdk.LowTrainer.create({ ppo: { learning_rate: NaN } }), (e) => e instanceof RangeError && /config\.ppo\.learning_rate/.test(e.message));
  assert.throws(() => raw.Simulation.fromPreset('S13', { channel_gap: NaN }), /overrides\.channel_gap is NaN/);
  assert.throws(() => raw.Simulation.fromConfig({ ...sdk.preset('S1'), heading: -Infinity }), /scene config\.heading is -inf/);
  assert.throws(() => raw.Simulation.fromPreset('S1', cyclic), /nested more than 64 levels/);
  alive('non-finite');
});

test('a flow of 1e308, a misspelt field, absurd PPO sizes and edited checkpoints are clean errors', () => {
  assert.throws(() => sdk.Simulation.fromPreset('S1', { flow: { cellular_vortex: { strength: 1e308, cell: 1 } } }), /vortex strength/);
  assert.throws(() => sdk.Simulation.fromPreset('S1', { chanel_gap: 0.3 }), /unknown field `chanel_gap`/);
  assert.throws(() => sdk.probe({ robot: 'flagellar', hinges: 3, angles: [0, 0, 0], rates: [1, 0, 0], backround: null }), /unknown field `backround`/);
  assert.throws(() => sdk.probe({ robot: 'ameboid', hinges: 8, angles: [0.5, 0, 0, 0, 0, 0, 0, 0], rates: [0, 0, 0, 0, 0, 0, 0, 0] }), /does not close/);
  for (const [ppo, re] of [
    [{ hidden: [200000, 200000] }, /hidden\[0\] is 200000/],
    // 1e12 does not even fit the 32-bit usize of wasm32: serde refuses it first
    [{ steps_per_env: 1e12 }, /steps_per_env must be at most|integer `1000000000000`, expected usize/],
    [{ num_envs: 1e6 }, /num_envs must be at most/],
    [{ update_epochs: 1e9 }, /update_epochs must be at most/],
    [{ num_env: 2 }, /unknown field `num_env`/],
  ]) {
    assert.throws(() => sdk.LowTrainer.create({ hinges: 3, ppo }), re, JSON.stringify(ppo));
    alive(JSON.stringify(ppo));
  }
  const t = sdk.LowTrainer.create(small);
  t.iterate();
  const good = JSON.parse(t.checkpointJson());
  t.free();
  const edited = structuredClone(good);
  edited.config.ppo.num_envs = 3;
  edited.envs.push(edited.envs[0]);
  assert.throws(() => sdk.LowTrainer.fromCheckpointJson(edited), /config\.ppo disagrees/);
  const far = structuredClone(good);
  far.envs[0].swimmer.origin = [1e308, 0];
  assert.throws(() => sdk.LowTrainer.fromCheckpointJson(far), /state\.origin/);
  alive('checkpoints');
});

test('the driver override of fromPreset replaces the driver; policies are checked against the robot', () => {
  const base = sdk.preset('S1');
  for (const driver of [{ gait: 'sine' }, { action: new Array(9).fill(0.2) }, 'idle', { policy: 'flagellar9-propel' }, { primitive: 'LF' }]) {
    const s = sdk.Simulation.fromPreset('S1', { driver });
    assert.deepEqual(s.config().driver, driver, JSON.stringify(base.driver));
    s.step(2);
    s.free();
  }
  // a partial override of the same variant still merges (the vortex keeps its cell size)
  const v = sdk.Simulation.fromPreset('S1', { flow: { cellular_vortex: { strength: 0.02, cell: 2 } } });
  const w = sdk.Simulation.fromConfig(v.config());
  assert.deepEqual(w.config().flow, { cellular_vortex: { strength: 0.02, cell: 2 } });
  v.free(); w.free();
  const s4 = sdk.Simulation.fromPreset('S4', { driver: { chemotaxis: 'coarse' } });
  assert.deepEqual(s4.config().driver, { chemotaxis: 'coarse' });
  s4.free();
  // weights for another robot are refused under a shipped name
  const text4 = sdk.LowTrainer.create({ hinges: 4, ppo: small.ppo }).policyJson();
  assert.throws(() => sdk.registerPretrained('flagellar9-propel', text4), /not for the flagellar robot with 9 hinges/);
  // a policy whose normaliser has zero variance (epsilon 0) is refused instead of acting NaN
  const p = JSON.parse(sdk.LowTrainer.create({ hinges: 9, ppo: small.ppo }).policyJson());
  p.obs_norm = { mean: new Array(9).fill(0), var: new Array(9).fill(0), count: 10, clip: 10, epsilon: 0 };
  const s = scene();
  assert.throws(() => s.setDriver({ policy_json: p }), /zero variance/);
  s.free();
  alive('drivers');
});

// ---- the worker protocol ----

function worker() {
  const { port1, port2 } = new MessageChannel();
  serve(port2, sdk, { budget: 8 });
  let id = 0;
  const pending = new Map();
  const frames = [];
  port1.addEventListener('message', (ev) => {
    const m = ev.data;
    if (m.id !== undefined) { const p = pending.get(m.id); pending.delete(m.id); (m.ok ? p.ok : p.fail)(m.ok ? m.result : Object.assign(new Error(m.error.message), m.error)); }
    else if (m.type === 'frame') frames.push(m.frame);
  });
  port1.start();
  const send = (msg) => new Promise((ok, fail) => { const i = ++id; pending.set(i, { ok, fail }); port1.postMessage({ id: i, ...msg }); });
  return { call: (method, ...args) => send({ method, args }), send, frames, close: () => { port1.close(); port2.close(); } };
}

test('worker: hostile requests are answered with errors and the worker keeps serving', async () => {
  const w = worker();
  await w.call('load', { preset: 'S1' });
  for (const [method, args, re] of [
    ['step', ['abc'], /step\(n\): n must be an integer/],
    ['step', [NaN], /step\(n\): n must be an integer in \[1, 1000000000\]/],
    ['step', [2 ** 32 + 5 + MAX_WORKER_STEPS], /step\(n\)/],
    ['step', [1.5], /step\(n\)/],
    ['step', [0], /step\(n\)/],
    ['setParam', [42, 1], /setParam\(name\)/],
    ['setAction', ['x'], /setAction\(a\)/],
    ['setSource', [0, NaN, 0, 1], /setSource\(x\)/],
    ['setView', [{ x0: 0, y0: 0, x1: 1, y1: 1, nx: 1e9, ny: 2, concentration: true }], /nx and ny must be integers/],
    ['setView', [42], /setView\(view\)/],
    ['run', [{ stepsPerSecond: -1 }], /stepsPerSecond must be a number > 0/],
    ['run', ['fast'], /run\(opts\)/],
    ['setSpeed', [NaN], /stepsPerSecond/],
    ['trainIterate', ['x'], /trainIterate\(n\)/],
    ['trainStart', [42], /trainStart\(config\)/],
    ['load', [42], /load\(spec\)/],
    ['load', [{ preset: 42 }], /fromPreset\(name\)/],
    ['bench', [5, 9, 0.01], /benchSteps\(robot\)/],
    ['constructor', [], /unknown method "constructor"/],
    ['__proto__', [], /unknown method "__proto__"/],
    ['toString', [], /unknown method "toString"/],
  ]) {
    await assert.rejects(w.call(method, ...args), re, `${method}(${args.map(describe)})`);
  }
  await assert.rejects(w.send({ method: 'step', args: 5 }), /args must be an array/);
  const m = await w.call('step', 3);
  assert.equal(m.steps, 3);
  // as fast as possible is Infinity, given or by default (the element's speed="max")
  assert.equal(await w.call('run', { stepsPerSecond: Infinity }), true);
  assert.equal(await w.call('pause'), true);
  assert.equal(await w.call('run'), true);
  assert.equal(await w.call('pause'), true);
  assert.equal(sdk.crashed(), null);
  w.close();
});

test('worker: a long step(n) is chunked, streams frames and stops on pause or stop', async () => {
  const w = worker();
  await w.call('load', { preset: 'S1' });
  // a pause sent before a step does not cut that step short
  w.call('pause');
  assert.equal((await w.call('step', 40)).steps, 40);
  for (const stopper of ['pause', 'stop']) {
    const before = (await w.call('metrics')).steps;
    const frames0 = w.frames.length;
    const t0 = Date.now();
    const long = w.call('step', 1e8);
    await new Promise((r) => setTimeout(r, 300));
    const stopped = w.call(stopper);
    const m = await long;
    assert.equal(await stopped, true);
    const done = m.steps - before;
    assert.ok(done > 0 && done < 1e8, `${stopper}: ${done} steps`);
    assert.ok(Date.now() - t0 < 5000, `${stopper}: took ${Date.now() - t0} ms`);
    assert.ok(w.frames.length > frames0 + 1, `${stopper}: frames while stepping`);
    // later requests are served as usual
    assert.equal((await w.call('step', 2)).steps, m.steps + 2);
  }
  w.close();
});
