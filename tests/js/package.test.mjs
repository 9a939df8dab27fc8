// The npm package imports in Node 20 ESM (by its own name, through `exports`) and runs a simulation.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { init, version, presets, preset, probe, Simulation, LowTrainer, ChemoswimCrash } from 'chemoswim';

await init();

test('version and presets', () => {
  assert.match(version(), /^\d+\.\d+\.\d+/);
  const list = presets();
  assert.ok(list.length >= 11, `${list.length} presets`);
  const movies = new Set(list.map((p) => p.movie));
  for (let i = 1; i <= 13; i++) assert.ok(movies.has(`S${i}`), `movie S${i} has a preset`);
  // movie ids S1..S13, plus figure panels without a movie (e.g. "Fig. 3B", the disturbed source)
  for (const m of movies) assert.match(m, /^(S([1-9]|1[0-3])|Fig\. \d+[A-Z]?)$/);
  for (const p of list) {
    assert.equal(typeof p.name, 'string');
    assert.equal(typeof p.title, 'string');
    assert.equal(typeof p.config, 'object');
  }
  assert.deepEqual(preset(list[0].name), list[0].config);
});

test('a simulation steps and reports typed arrays and metrics', () => {
  const sim = Simulation.fromPreset('S1');
  const n0 = sim.nodes();
  assert.ok(n0 instanceof Float64Array);
  assert.equal(n0.length % 2, 0);
  sim.step(20);
  const m = sim.metrics();
  assert.ok(Math.abs(m.time - 20 * sim.config().dt) < 1e-9);
  assert.equal(m.steps, 20);
  assert.ok(m.speed > 0, `speed ${m.speed}`);
  const n1 = sim.nodes();
  assert.notDeepEqual(Array.from(n1), Array.from(n0));
  assert.ok(sim.pressures() instanceof Float64Array);
  assert.equal(sim.concentrations().length, n1.length / 2);
  sim.free();
  assert.throws(() => sim.step(1), /freed/);
});

test('fromConfig round-trips, overrides merge, grids sample', () => {
  const a = Simulation.fromPreset('S4');
  const b = Simulation.fromConfig(a.config());
  assert.deepEqual(b.config(), a.config());
  const c = Simulation.fromPreset('S4', { dt: 0.1 });
  assert.equal(c.config().dt, 0.1);
  const g = a.sampleConcentration(-1, -1, 1, 1, 5, 4);
  assert.equal(g.length, 20);
  assert.ok(g.every((v) => v > 0));
  assert.equal(a.sampleVorticity(-1, -1, 1, 1, 3, 3).length, 9);
  assert.ok(Array.isArray(a.walls()));
  const src = a.sources();
  assert.equal(src.length % 3, 0);
  a.setSource(0, src[0] + 0.5, src[1], src[2]);
  assert.equal(a.sources()[0], src[0] + 0.5);
  [a, b, c].forEach((s) => s.free());
});

test('bad input throws Errors with useful messages, never panics', () => {
  assert.throws(() => Simulation.fromPreset('nope'), (e) => e instanceof Error && /unknown scene "nope"/.test(e.message));
  assert.throws(() => Simulation.fromConfig({ robot: 'flagellar' }), /invalid scene config/);
  assert.throws(() => Simulation.fromConfig(42), /invalid scene config/);
  const s = Simulation.fromPreset('S1');
  assert.throws(() => s.setAction([0, 0]), /hinges/);
  assert.throws(() => s.setAction(new Array(9).fill(NaN)), /finite/);
  assert.throws(() => s.setDriver({ gait: 'zigzag' }), /gait/);
  assert.throws(() => s.setSource(7, 0, 0, 1), /source/);
  assert.throws(() => s.setParam('nope', 1), /parameter/);
  assert.throws(() => s.sampleConcentration(0, 0, 1, 1, 0, 3), /nx and ny/);
  assert.throws(() => s.sampleConcentration(NaN, 0, 1, 1, 2, 3), /finite/);
  assert.throws(() => probe('{not json'), /parse error/);
  const out = probe({ robot: 'flagellar', hinges: 3, angles: [0, 0, 0], rates: [0.1, -0.1, 0.1] });
  assert.equal(out.velocity.length, 2);
  s.free();
});

test('ChemoswimCrash is exported (one class for the SDK and the worker client); movie ids resolve to presets', async () => {
  assert.equal(typeof ChemoswimCrash, 'function');
  assert.equal((await import('chemoswim/worker')).ChemoswimCrash, ChemoswimCrash);
  assert.ok(new ChemoswimCrash('x') instanceof Error);
  const s4 = presets().find((p) => p.movie === 'S4');
  assert.deepEqual(preset('S4'), s4.config);
});

test('the lower-level trainer runs iterations and exports a policy', () => {
  const t = LowTrainer.create({ robot: 'flagellar', hinges: 3, ppo: { num_envs: 2, steps_per_env: 16, minibatch_size: 16, hidden: [8, 8] } });
  const r1 = t.iterate();
  const r2 = t.iterate();
  assert.equal(r1.iteration, 1);
  assert.equal(r2.iteration, 2);
  for (const k of ['mean_reward', 'pressure_difference', 'rotation_rate', 'speed', 'entropy']) assert.equal(typeof r2[k], 'number', k);
  assert.equal(t.curve().length, 2);
  const policy = JSON.parse(t.policyJson());
  assert.equal(typeof policy, 'object');
  assert.throws(() => LowTrainer.create({ skill: 'fly' }), /invalid training config/);
  t.free();
});

test('the packed package has the .wasm, the SDK and every pretrained policy module', async () => {
  const { execFileSync } = await import('node:child_process');
  const { fileURLToPath } = await import('node:url');
  const root = fileURLToPath(new URL('../..', import.meta.url));
  const [pack] = JSON.parse(execFileSync('npm', ['pack', '--dry-run', '--json', '--ignore-scripts'], { cwd: root, encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }));
  const files = new Set(pack.files.map((f) => f.path));
  for (const f of ['pkg/chemoswim_bg.wasm', 'pkg/chemoswim.js', 'www/sdk/index.js', 'www/sdk/node.js', 'www/sdk/worker.js', 'www/embed.js']) assert.ok(files.has(f), `${f} is packed`);
  const { pretrainedNames } = await import('chemoswim');
  for (const n of pretrainedNames()) assert.ok(files.has(`pkg/policies/${n}.js`), `pkg/policies/${n}.js is packed`);
});
