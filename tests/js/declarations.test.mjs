// The .d.ts files declare exactly what the entry points export at run time: a value export missing
// from the declarations (or declared but absent) fails here, before TypeDoc documents the wrong API.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';

const root = new URL('../../', import.meta.url);
const read = (path) => readFileSync(new URL(path, root), 'utf8');

/** Value (not type-only) exports of a declaration or module file, following `export * from`. */
function declaredValues(path) {
  const text = read(path);
  const names = new Set();
  for (const m of text.matchAll(/^export (?:declare )?(?:abstract )?(?:function|class|const|let|var) (\w+)/gm)) names.add(m[1]);
  for (const m of text.matchAll(/^export \{([^}]*)\}/gm)) {
    for (const part of m[1].split(',')) {
      const name = part.trim().split(/\s+as\s+/).pop();
      if (name && !part.trim().startsWith('type ')) names.add(name);
    }
  }
  for (const m of text.matchAll(/^export \* from '([^']+)'/gm)) {
    const target = new URL(m[1].replace(/\.js$/, path.endsWith('.d.ts') ? '.d.ts' : '.js'), new URL(path, root));
    for (const n of declaredValues(target.pathname.slice(new URL(root).pathname.length))) names.add(n);
  }
  return names;
}

const sorted = (s) => [...s].sort();

for (const entry of ['www/sdk/node', 'www/sdk/index', 'www/sdk/client', 'www/sdk/worker-core']) {
  test(`${entry}.d.ts declares the run-time exports of ${entry}.js`, async () => {
    const runtime = Object.keys(await import(new URL(`${entry}.js`, root)));
    assert.deepEqual(sorted(declaredValues(`${entry}.d.ts`)), sorted(runtime));
  });
}

test('www/embed.d.ts declares the exports of www/embed.js (a custom element: read, not imported)', () => {
  assert.deepEqual(sorted(declaredValues('www/embed.d.ts')), sorted(declaredValues('www/embed.js')));
});

/** The string literals of the union type `name` in index.d.ts. */
function literals(name) {
  const m = read('www/sdk/index.d.ts').match(new RegExp(`^export type ${name} =([^;]*);`, 'm'));
  assert.ok(m, `index.d.ts declares ${name}`);
  return [...m[1].replace(/\/\*\*[\s\S]*?\*\//g, '').matchAll(/'([^']+)'/g)].map((x) => x[1]);
}

test('the literal unions of index.d.ts list the presets, movie ids and shipped policies of the build', async () => {
  const sdk = await import(new URL('www/sdk/node.js', root));
  await sdk.init();
  const list = sdk.presets();
  assert.deepEqual(literals('PresetName'), list.map((p) => p.name));
  assert.deepEqual(literals('MovieId'), list.map((p) => p.movie).sort((a, b) => (a.startsWith('S') && b.startsWith('S') ? +a.slice(1) - +b.slice(1) : a.startsWith('S') ? -1 : 1)));
  assert.deepEqual(sorted([...literals('LowPolicyName'), ...literals('ChemotaxisPolicyName')]), sorted(sdk.pretrainedNames()));
  // the lower-level names are those with a continuous action, the chemotaxis ones the discrete
  for (const name of literals('LowPolicyName')) assert.ok(JSON.parse(read(`assets/policies/${name}.json`)).action_space.continuous, name);
  for (const name of literals('ChemotaxisPolicyName')) assert.ok(JSON.parse(read(`assets/policies/${name}.json`)).action_space.discrete, name);
});

/** The fields of the interface `name` in index.d.ts: `{ required, optional }`. */
function fields(name) {
  const m = read('www/sdk/index.d.ts').match(new RegExp(`^export interface ${name}(?: extends [^{]*)? \\{([\\s\\S]*?)\\n\\}`, 'm'));
  assert.ok(m, `index.d.ts declares ${name}`);
  const body = m[1].replace(/\/\*\*[\s\S]*?\*\//g, '');
  const all = [...body.matchAll(/^\s+(\w+)(\??):/gm)];
  return { required: all.filter((x) => !x[2]).map((x) => x[1]), optional: all.filter((x) => x[2]).map((x) => x[1]) };
}
const every = (f) => sorted([...f.required, ...f.optional]);

test('Metrics, PpoConfig, the environment configs and the curve rows have the fields the build returns', async () => {
  const sdk = await import(new URL('www/sdk/node.js', root));
  await sdk.init();
  const sim = sdk.Simulation.fromPreset('S4');
  assert.deepEqual(every(fields('Metrics')), sorted(Object.keys(sim.step(1).metrics())));
  assert.deepEqual(every(fields('SceneConfig')), sorted(Object.keys(sdk.preset('S12'))));
  sim.free();
  const ppo = { num_envs: 1, steps_per_env: 4, minibatch_size: 4, hidden: [4], update_epochs: 1 };
  const low = sdk.LowTrainer.create({ hinges: 3, ppo });
  const curve = fields('CurveRow');
  const lowRow = Object.keys(low.iterate());
  assert.deepEqual(sorted(lowRow), sorted([...curve.required, ...literals('LowCurveRow')]));
  assert.deepEqual(every(fields('PpoConfig')), sorted(Object.keys(low.config().ppo)));
  assert.deepEqual(every(fields('LowEnvConfig')), sorted(Object.keys(low.config().env)));
  low.free();
  const high = sdk.HighTrainer.create({ ppo });
  assert.deepEqual(sorted(Object.keys(high.iterate())), sorted([...curve.required, ...literals('HighCurveRow')]));
  const env = Object.keys(high.config().env);
  const declared = fields('HighEnvConfig');
  for (const k of declared.required) assert.ok(env.includes(k), `HighTrainer.config().env has ${k}`);
  for (const k of env) assert.ok(every(declared).includes(k), `HighEnvConfig declares ${k}`);
  high.free();
});
