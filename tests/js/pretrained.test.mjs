// The browser entry's lazy pretrained weights, run in Node: the .wasm has none compiled in, the SDK
// imports pkg/policies/<name>.js on demand. Also the higher-level trainer and imported chemotaxis
// policies. (This file uses the web entry, whose init() does not preload, in its own process.)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import * as sdk from '../../www/sdk/index.js';

await sdk.init(await readFile(new URL('../../pkg/chemoswim_bg.wasm', import.meta.url)));

const small = { num_envs: 2, steps_per_env: 16, minibatch_size: 16, update_epochs: 1 };

test('weights are fetched on demand, only those a scene needs', async () => {
  const names = sdk.pretrainedNames();
  assert.ok(names.includes('flagellar9-propel') && names.includes('ameboid20-chemotaxis'), names.join());
  for (const n of names) assert.equal(sdk.isPretrainedLoaded(n), false, `${n} loaded before use`);
  assert.throws(() => sdk.Simulation.fromPreset('S4'), /pretrained policy "flagellar9-[a-z]+" is not loaded.*loadPretrained/);
  const sim = await sdk.Simulation.load('S4');
  const driver = sim.config().driver;
  assert.ok(driver.chemotaxis, JSON.stringify(driver));
  for (const n of ['flagellar9-propel', 'flagellar9-reorient', driver.chemotaxis]) assert.ok(sdk.isPretrainedLoaded(n), `${n} not loaded`);
  assert.equal(sdk.isPretrainedLoaded('ameboid20-propel'), false, 'a chain scene loaded the ring gait');
  sim.step(10);
  assert.ok(sim.metrics().distance_to_target > 0);
  sim.free();
});

test('unknown names and bad weights are clear errors', async () => {
  await assert.rejects(sdk.loadPretrained('flagellar9-nothing'), /no pretrained policy "flagellar9-nothing" \(shipped: /);
  assert.throws(() => sdk.registerPretrained('flagellar9-nothing', '{}'), /no pretrained policy "flagellar9-nothing"/);
  assert.throws(() => sdk.registerPretrained('ameboid20-propel', '{"format": 1'), /pretrained policy "ameboid20-propel"/);
  assert.equal(sdk.isPretrainedLoaded('ameboid20-propel'), false);
});

test('the higher-level trainer runs iterations and its policy drives a scene', async () => {
  const t = await sdk.HighTrainer.load({ robot: 'flagellar', hinges: 9, seed: 3, ppo: small });
  const rows = [t.iterate(), t.iterate()];
  assert.deepEqual(rows.map((r) => r.iteration), [1, 2]);
  for (const r of rows) {
    assert.ok(Number.isFinite(r.mean_reward) && Number.isFinite(r.distance_to_target), JSON.stringify(r));
    assert.equal(r.speed, undefined, 'a higher-level row has no gait speed');
  }
  assert.equal(t.curve().length, 2);
  assert.equal(t.config().env.interval, 5);
  const policy = JSON.parse(t.policyJson());
  assert.deepEqual(policy.action_space, { discrete: 3 });
  const sim = await sdk.Simulation.load('S4');
  sim.setDriver({ chemotaxis_json: policy });
  sim.step(20);
  assert.deepEqual(sim.config().driver, { chemotaxis_json: policy });
  const resumed = sdk.HighTrainer.fromCheckpointJson(t.checkpointJson());
  assert.equal(resumed.iteration(), 2);
  assert.equal(resumed.iterate().iteration, 3);
  // a lower-level policy is not a higher-level one
  const low = JSON.parse(sdk.LowTrainer.create({ hinges: 9, ppo: small }).policyJson());
  assert.throws(() => sim.setDriver({ chemotaxis_json: low }), /not a higher-level policy for this robot/);
  sim.free();
  t.free();
  resumed.free();
});

test('bad higher-level configs are errors naming the problem', async () => {
  assert.throws(() => sdk.HighTrainer.create({ robot: 'blob' }), /blob/);
  assert.throws(() => sdk.HighTrainer.create({ hinges: -2 }), /hinges must be a positive integer/);
  assert.throws(() => sdk.HighTrainer.create({ seed: 'x' }), /seed must be a non-negative integer/);
  assert.throws(() => sdk.HighTrainer.create({ interval: 'often' }), /invalid training config/);
  // no shipped primitives for this N: the error names the missing policy
  await assert.rejects(sdk.HighTrainer.load({ hinges: 7 }), /no pretrained policy "flagellar7-propel"/);
});
