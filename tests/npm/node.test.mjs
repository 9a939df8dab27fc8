// The packed tarball installed into a fresh project and imported by name from a Node ESM script:
// `init()`, `Simulation.load` of a preset driven by pretrained policies, `step`, `metrics`; and the
// shipped (wasm-opt'ed) module reproduces the native golden values of tests/golden.json (the probe and
// the short PPO run of tests/golden.rs) bit for bit, as the wasm-bindgen run of tests/golden.rs does.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, pack, project, tempDir, run, cleanup } from './helpers.mjs';

const PROBE_REQUEST = /PROBE_REQUEST: &str = r#"(.*)"#;/.exec(readFileSync(join(ROOT, 'tests', 'golden.rs'), 'utf8'))[1];
const GOLDEN = JSON.parse(readFileSync(join(ROOT, 'tests', 'golden.json'), 'utf8'));

const SCRIPT = `import { init, presets, probe, Simulation, LowTrainer } from 'chemoswim';
import { createClient } from 'chemoswim/worker';
await init();
const sim = await Simulation.load('S4');
const before = sim.nodes();
sim.step(20);
const after = sim.nodes();
const m = sim.metrics();
const p = probe(process.argv[2]);
// tests/golden.rs: low_config(flagellar N=3 propel, seed 11) with 2 envs x 32 steps, minibatch 32, from
// the CLI's presets (the SDK's default budget is the browser's)
const t = LowTrainer.create({ robot: 'flagellar', hinges: 3, skill: 'propel', seed: 11, budget: 'cli', ppo: { num_envs: 2, steps_per_env: 32, minibatch_size: 32 } });
const rewards = [0, 1, 2].map(() => t.iterate().mean_reward);
const golden = { probe_velocity: p.velocity, probe_rotation_rate: p.rotation_rate, probe_pressure: p.pressure_at_nodes, ppo_rewards: rewards, ppo_first_weights: JSON.parse(t.policyJson()).actor.layers[0].weights[0] };
console.log(JSON.stringify({ presets: presets().length, steps: m.steps, time: m.time, moved: Math.max(...after.map((v, i) => Math.abs(v - before[i]))), client: typeof createClient, golden }));
`;

test('a Node ESM script imports the installed package, loads a preset and steps it', { timeout: 120000 }, async () => {
  const packDir = tempDir('pack');
  let dir;
  try {
    const { tarball } = pack(packDir);
    dir = project('node', tarball, { 'main.mjs': SCRIPT });
    const out = JSON.parse((await run(process.execPath, [join(dir, 'main.mjs'), PROBE_REQUEST], { cwd: dir })).trim().split('\n').pop());
    assert.ok(out.presets >= 13, `presets: ${out.presets}`);
    assert.equal(out.steps, 20);
    assert.ok(out.time > 0);
    assert.ok(out.moved > 1e-3, `the robot moved (max node displacement ${out.moved})`);
    assert.equal(out.client, 'function', 'chemoswim/worker imports in Node');
    for (const [key, want] of Object.entries(GOLDEN)) {
      if (key === 'sine_speed') continue; // run_gait has no JS binding
      const got = [out.golden[key]].flat();
      assert.equal(got.length, [want].flat().length, `${key}: shape`);
      [want].flat().forEach((w, i) =>
        assert.ok(Object.is(got[i], w), `${key}[${i}]: the shipped module gives ${got[i]}, native ${w}`));
    }
  } finally {
    cleanup(dir, packDir);
  }
});
