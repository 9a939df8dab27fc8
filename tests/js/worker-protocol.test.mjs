// The worker runtime protocol, run in-process: the client talks over a MessageChannel to serve().
import { test } from 'node:test';
import assert from 'node:assert/strict';
import * as sdk from '../../www/sdk/node.js';
import { serve } from '../../www/sdk/worker-core.js';
import { createClient } from '../../www/sdk/client.js';

await sdk.init();

// A fake Worker: a MessageChannel whose far end runs serve() with a fresh SDK view. A panic kills the
// shared instance, so the fake worker is given an SDK proxy whose crash flag it owns.
function fakeWorker(log, overrides = {}) {
  return () => {
    const { port1, port2 } = new MessageChannel();
    let dead = null;
    const wrapped = new Proxy(sdk, {
      get(target, key) {
        if (key in overrides) return overrides[key];
        if (key === '__panicForTest') return () => { dead = 'chemoswim panicked: deliberate panic (test hook)'; const e = new Error(dead); e.name = 'ChemoswimCrash'; throw e; };
        return target[key];
      },
    });
    serve(port2, wrapped);
    log.push('spawn');
    return {
      postMessage: (m, t) => port1.postMessage(m, t),
      addEventListener: (t, f) => { port1.addEventListener(t, f); port1.start(); },
      terminate: () => { port1.close(); port2.close(); log.push('terminate'); },
    };
  };
}

const nextFrame = (client) => new Promise((r) => client.addEventListener('frame', (e) => r(e.detail), { once: true }));

test('load, step and frames with typed arrays', async () => {
  const log = [];
  const client = createClient({ createWorker: fakeWorker(log) });
  const list = await client.presets();
  assert.ok(list.length >= 11);
  const f0 = nextFrame(client);
  const loaded = await client.load('S4');
  assert.equal(loaded.preset.movie, 'S4');
  const frame = await f0;
  assert.ok(frame.nodes instanceof Float64Array);
  assert.equal(frame.nodes.length, 2 * 11);
  assert.equal(typeof frame.metrics.time, 'number');
  const m = await client.step(5);
  assert.ok(Math.abs(m.time - 1.0) < 1e-9);
  client.close();
});

test('training through the worker streams learning-curve rows', async () => {
  const client = createClient({ createWorker: fakeWorker([]) });
  assert.equal(await client.hasTraining(), true);
  const rows = [];
  client.addEventListener('train', (e) => rows.push(e.detail));
  await client.train.start({ hinges: 3, ppo: { num_envs: 2, steps_per_env: 16, minibatch_size: 16, hidden: [8] } });
  const out = await client.train.iterate(2);
  assert.deepEqual(out.map((r) => r.iteration), [1, 2]);
  await new Promise((r) => setTimeout(r, 10));
  assert.equal(rows.length, 2);
  assert.equal(typeof JSON.parse(await client.train.policy()), 'object');
  client.close();
});

test('higher-level training through the worker; a trained policy drives the scene', async () => {
  const client = createClient({ createWorker: fakeWorker([]) });
  await client.load('S4');
  await client.train.start({ level: 'high', hinges: 9, ppo: { num_envs: 2, steps_per_env: 8, minibatch_size: 16, update_epochs: 1 } });
  const [row] = await client.train.iterate(1);
  assert.equal(row.iteration, 1);
  assert.ok(Number.isFinite(row.distance_to_target), JSON.stringify(row));
  await client.setDriver({ chemotaxis_json: JSON.parse(await client.train.policy()) });
  assert.ok((await client.step(5)).time > 0);
  await assert.rejects(client.train.start({ level: 'middle' }), /level must be "low" or "high"/);
  client.close();
});

test('requests run in arrival order, also behind a load that waits', async () => {
  // the load waits 30 ms as if it were fetching weights; the step sent after it must wait too
  const slow = async (fn) => { await new Promise((r) => setTimeout(r, 30)); return fn(); };
  const client = createClient({ createWorker: fakeWorker([], { withPretrained: slow }) });
  const [loaded, m] = await Promise.all([client.load('S5'), client.step(3)]);
  assert.equal(loaded.preset.movie, 'S5');
  assert.equal(m.steps, 3);
  client.close();
});

test('errors become rejected promises with the library message', async () => {
  const client = createClient({ createWorker: fakeWorker([]) });
  await assert.rejects(client.load('no-such-scene'), /unknown scene "no-such-scene"/);
  await assert.rejects(client.step(1), /no scene loaded/);
  await client.load('S1');
  await assert.rejects(client.setAction([0.1]), /action has 1 entries but the robot has 9 hinges/);
  await assert.rejects(client.call('nope'), /unknown method/);
  await assert.rejects(client.bench('flagellar', 9, 0), /seconds must be in \(0, 60\]/);
  await assert.rejects(client.bench('blob', 9, 0.05), /blob/);
  assert.ok((await client.bench('flagellar', 3, 0.05)) > 0);
  client.close();
});

test('run streams frames and pause stops them', async () => {
  const client = createClient({ createWorker: fakeWorker([]) });
  await client.load('S1');
  await client.setView({ x0: -1, y0: -1, x1: 1, y1: 1, nx: 8, ny: 6, concentration: true, vorticity: true });
  await client.run({});
  const a = await nextFrame(client);
  const b = await nextFrame(client);
  assert.ok(b.metrics.steps > a.metrics.steps, `steps grow: ${a.metrics.steps} -> ${b.metrics.steps}`);
  assert.ok(b.concentration.data instanceof Float32Array);
  assert.equal(b.concentration.data.length, 48);
  await client.pause();
  const s1 = (await client.metrics()).steps;
  await new Promise((r) => setTimeout(r, 50));
  assert.equal((await client.metrics()).steps, s1);
  client.close();
});

test('a crash rejects pending calls, emits crash, restarts and reloads the scene', async (t) => {
  const log = [];
  const client = createClient({ createWorker: fakeWorker(log) });
  t.after(() => client.close()); // also when an assertion fails, so the ports do not keep node alive
  await client.load('S4');
  await client.setParam('uv', 0.01);
  const crashed = new Promise((r) => client.addEventListener('crash', (e) => r(e.detail), { once: true }));
  const restarted = new Promise((r) => client.addEventListener('restart', (e) => r(e.detail), { once: true }));
  const panicked = client.__panic();
  const during = client.metrics(); // pending when the worker dies: rejected by the crash itself
  const isCrash = (e) => e instanceof sdk.ChemoswimCrash && e.name === 'ChemoswimCrash' && /deliberate panic/.test(e.message);
  await assert.rejects(panicked, isCrash);
  await assert.rejects(during, isCrash);
  assert.match((await crashed).message, /deliberate panic/);
  await restarted;
  assert.deepEqual(log, ['spawn', 'terminate', 'spawn']);
  const m = await client.metrics();
  assert.equal(m.steps, 0);
  assert.equal(m.distance_to_target, 4);
  client.close();
});
