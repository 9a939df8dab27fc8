// The two channels have one name each in the SDK: `constriction` (the gap d of the Fig. 6 channel:
// scenes and the higher-level trainer) and `straight_channel` (its width: the lower-level trainer).
// Their old names (`channel_gap`, `channel`) are still read and give the same run; what the SDK
// reports uses the current names; both names at once are refused by name. Training checkpoints are
// one JSON document (version 2, the PPO state nested).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as sdk from '../../www/sdk/node.js';

await sdk.init();

const small = { num_envs: 2, steps_per_env: 8, minibatch_size: 8, hidden: [8], update_epochs: 1 };

test('a scene takes the constriction by its name and by its old one, channel_gap', () => {
  const run = (overrides) => {
    const s = sdk.Simulation.fromPreset('S12', { ...overrides, seed: 5 });
    s.step(3);
    const out = { config: s.config(), nodes: Array.from(s.nodes()) };
    s.free();
    return out;
  };
  const now = run({ constriction: 0.25 });
  const old = run({ channel_gap: 0.25 });
  assert.equal(now.config.constriction, 0.25);
  assert.equal('channel_gap' in now.config, false);
  assert.deepEqual(old, now);
  // a full config with the old key (an older saved scene) loads too
  const { constriction, ...rest } = sdk.preset('S12');
  const s = sdk.Simulation.fromConfig({ ...rest, channel_gap: constriction });
  assert.equal(s.config().constriction, constriction);
  s.free();
  assert.throws(() => sdk.Simulation.fromPreset('S12', { constriction: 0.2, channel_gap: 0.3 }), /`channel_gap` is the old name of `constriction`/);
  assert.equal(sdk.preset('S1').constriction, undefined);
});

test('the lower-level trainer takes the straight channel by its name and by its old one, channel', () => {
  const cfg = (extra) => {
    const t = sdk.LowTrainer.create({ robot: 'ameboid', hinges: 20, seed: 2, ppo: small, ...extra });
    const c = t.config();
    t.free();
    return c;
  };
  const now = cfg({ straight_channel: 0.159 });
  assert.equal(now.env.straight_channel, 0.159);
  assert.equal('channel' in now.env, false);
  assert.deepEqual(cfg({ channel: 0.159 }), now);
  // the full form, as an older config or checkpoint holds it
  const { straight_channel, ...env } = now.env;
  const t = sdk.LowTrainer.create({ env: { ...env, channel: straight_channel }, ppo: now.ppo });
  assert.deepEqual(t.config(), now);
  t.free();
  assert.throws(() => sdk.LowTrainer.create({ channel: 0.2, straight_channel: 0.2 }), /`channel` is the old name of `straight_channel`/);
});

test('the higher-level trainer takes the constriction by its name and by its old one, channel', () => {
  const base = JSON.parse(JSON.stringify(sdk.HighTrainer.create({ seed: 4, ppo: small }).config()));
  for (const key of ['constriction', 'channel']) {
    const t = sdk.HighTrainer.create({ env: { ...base.env, [key]: 0.3 }, ppo: base.ppo });
    assert.equal(t.config().env.constriction, 0.3, key);
    assert.equal('channel' in t.config().env, false, key);
    t.free();
  }
});

test('a training checkpoint is one JSON document, version 2, and resumes', () => {
  const t = sdk.LowTrainer.create({ hinges: 3, seed: 9, ppo: small });
  t.iterate();
  const text = t.checkpointJson();
  const c = JSON.parse(text);
  assert.equal(c.version, 2);
  assert.equal(typeof c.ppo, 'object');
  assert.equal(c.ppo.format, 'chemoswim-checkpoint');
  const resumed = sdk.LowTrainer.fromCheckpointJson(text);
  assert.deepEqual(resumed.iterate(), t.iterate());
  assert.equal(resumed.checkpointJson(), t.checkpointJson());
  assert.throws(() => sdk.LowTrainer.fromCheckpointJson({ ...c, ppo: JSON.stringify(c.ppo) }), /ppo must be a JSON object/);
  t.free();
  resumed.free();
});
