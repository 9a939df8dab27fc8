// The .d.ts files declare exactly what the entry points export at run time: a value export missing
// from the declarations (or declared but absent) fails here, before TypeDoc documents the wrong API.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';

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

/** The fields of the interface `name` in a declaration file (index.d.ts by default): `{ required, optional }`,
 *  and apart the `deprecated` ones: old names the library still reads but never returns. */
function fields(name, file = 'www/sdk/index.d.ts') {
  const m = read(file).match(new RegExp(`^export interface ${name}(?: extends [^{]*)? \\{([\\s\\S]*?)\\n\\}`, 'm'));
  assert.ok(m, `${file} declares ${name}`);
  const deprecated = [...m[1].matchAll(/\/\*\*[^*]*@deprecated[\s\S]*?\*\/\s*\n\s+(\w+)\??:/g)].map((x) => x[1]);
  const body = m[1].replace(/\/\*\*[\s\S]*?\*\//g, '');
  const all = [...body.matchAll(/^\s+(\w+)(\??):/gm)].filter((x) => !deprecated.includes(x[1]));
  return { required: all.filter((x) => !x[2]).map((x) => x[1]), optional: all.filter((x) => x[2]).map((x) => x[1]), deprecated };
}
const every = (f) => sorted([...f.required, ...f.optional]);

test('Metrics, PpoConfig, the environment configs and the curve rows have the fields the build returns', async () => {
  const sdk = await import(new URL('www/sdk/node.js', root));
  await sdk.init();
  const sim = sdk.Simulation.fromPreset('S4');
  assert.deepEqual(every(fields('Metrics')), sorted(Object.keys(sim.step(1).metrics())));
  // a preset leaves out the optional fields it does not set (the seed): the declared required ones
  // are all there, and every field it has is declared
  const scene = fields('SceneConfig');
  const preset = Object.keys(sdk.preset('S12'));
  for (const k of scene.required) assert.ok(preset.includes(k), `preset S12 has ${k}`);
  for (const k of preset) assert.ok(every(scene).includes(k), `SceneConfig declares ${k}`);
  const seeded = Object.keys(sdk.Simulation.fromPreset('S4', { seed: 7 }).config());
  assert.ok(seeded.includes('seed') && every(scene).includes('seed'), 'a seeded scene returns its seed');
  sim.free();
  const ppo = { num_envs: 1, steps_per_env: 4, minibatch_size: 4, hidden: [4], update_epochs: 1 };
  const low = sdk.LowTrainer.create({ hinges: 3, ppo });
  const curve = fields('CurveRow');
  const lowRow = Object.keys(low.iterate());
  assert.deepEqual(sorted(lowRow), sorted([...curve.required, ...literals('LowCurveRow')]));
  assert.deepEqual(every(fields('PpoConfig')), sorted(Object.keys(low.config().ppo)));
  // the environment configs leave out the fields at their defaults that the Rust side does not
  // write out (`layout`, `ring_box`): the declared required ones are all there, every one returned
  // is declared, and the optional ones are returned when set (below)
  const lowEnv = Object.keys(low.config().env);
  for (const k of fields('LowEnvConfig').required) assert.ok(lowEnv.includes(k), `LowTrainer.config().env has ${k}`);
  for (const k of lowEnv) assert.ok(every(fields('LowEnvConfig')).includes(k), `LowEnvConfig declares ${k}`);
  low.free();
  const high = sdk.HighTrainer.create({ ppo });
  assert.deepEqual(sorted(Object.keys(high.iterate())), sorted([...curve.required, ...literals('HighCurveRow')]));
  const env = Object.keys(high.config().env);
  const declared = fields('HighEnvConfig');
  for (const k of declared.required) assert.ok(env.includes(k), `HighTrainer.config().env has ${k}`);
  for (const k of env) assert.ok(every(declared).includes(k), `HighEnvConfig declares ${k}`);
  high.free();
  // the old names of the channels are declared as deprecated, each naming its current field
  for (const [iface, old, now] of [['SceneConfig', 'channel_gap', 'constriction'], ['LowEnvConfig', 'channel', 'straight_channel'], ['HighEnvConfig', 'channel', 'constriction']]) {
    const f = fields(iface);
    assert.deepEqual(f.deprecated, [old], iface);
    assert.ok(every(f).includes(now), `${iface} declares ${now}`);
    assert.match(read('www/sdk/index.d.ts'), new RegExp(`@deprecated The old name of \`${now}\``));
  }
});

test('a scene in the nodes layout runs through the Node entry, and the environments take the layout and the ring box', async () => {
  const sdk = await import(new URL('www/sdk/node.js', root));
  await sdk.init();
  const disc = { force_points_per_link: 4, quadrature_points_per_link: 8, epsilon: 0.0025 };
  const sine = (discretization) => {
    // a fixed seed: otherwise each scene draws its own from the platform, and the configs differ in it
    const sim = sdk.Simulation.fromConfig({ robot: 'flagellar', hinges: 9, driver: { gait: 'sine' }, discretization, seed: 7 });
    const config = sim.config();
    const { centroid } = sim.step(25).metrics();
    sim.free();
    return { config, centroid };
  };
  const nodes = sine({ ...disc, layout: 'nodes' });
  const centres = sine(disc);
  assert.equal(nodes.config.discretization.layout, 'nodes');
  assert.equal('layout' in centres.config.discretization, false, 'the default layout is not written out');
  assert.deepEqual(sine({ ...disc, layout: 'centres' }), centres);
  assert.notDeepEqual(nodes.centroid, centres.centroid, 'the layout reaches the solve');
  assert.deepEqual(every(fields('Discretization')), sorted(Object.keys(nodes.config.discretization)));
  assert.throws(() => sdk.Simulation.fromConfig({ robot: 'flagellar', hinges: 9, discretization: { ...disc, layout: 'vertices' } }), /vertices/);
  const ppo = { num_envs: 1, steps_per_env: 4, minibatch_size: 4, hidden: [4], update_epochs: 1 };
  const low = sdk.LowTrainer.create({ robot: 'ameboid', hinges: 6, layout: 'nodes', ring_box: 'hinge', ppo });
  const env = low.config().env;
  assert.equal(env.layout, 'nodes');
  assert.equal(env.ring_box, 'hinge');
  for (const k of Object.keys(env)) assert.ok(every(fields('LowEnvConfig')).includes(k), `LowEnvConfig declares ${k}`);
  low.iterate();
  low.free();
  const high = await sdk.HighTrainer.load({ robot: 'ameboid', hinges: 20, layout: 'nodes', ring_box: 'hinge', ppo });
  assert.equal(high.config().env.layout, 'nodes');
  assert.equal(high.config().env.ring_box, 'hinge');
  for (const k of Object.keys(high.config().env)) assert.ok(every(fields('HighEnvConfig')).includes(k), `HighEnvConfig declares ${k}`);
  high.free();
  assert.throws(() => sdk.LowTrainer.create({ hinges: 3, ring_box: 'hinge', ppo }), /ring_box/);
  assert.throws(() => sdk.LowTrainer.create({ hinges: 3, lenght: 2, ppo }), /unknown field `lenght`/);
});

/** The members (properties and methods at the first indentation level) of an interface or class of a declaration file. */
function members(file, kind, name) {
  const m = read(file).match(new RegExp(`^export ${kind} ${name}(?: extends [^{]*)? \\{([\\s\\S]*?)\\n\\}`, 'm'));
  assert.ok(m, `${file} declares ${kind} ${name}`);
  const body = m[1].replace(/\/\*\*[\s\S]*?\*\//g, '');
  return new Set([...body.matchAll(/^ {2}(?:static |readonly |private )*(\w+|\[Symbol\.\w+\])\??[:(<]/gm)].map((x) => x[1]));
}

test("the worker client's members, options, failure and error details are the declared ones", async () => {
  const { createClient } = await import(new URL('www/sdk/client.js', root));
  // a worker that never answers, whose 'message' listener the test drives
  let onMessage = null;
  const stub = { postMessage() {}, addEventListener(type, f) { if (type === 'message') onMessage = f; }, terminate() {} };
  const client = createClient({ createWorker: () => stub });
  assert.deepEqual(sorted(Object.keys(client)), sorted(members('www/sdk/client.d.ts', 'interface', 'Client')));
  assert.deepEqual(sorted(Object.keys(client.train)), sorted(members('www/sdk/client.d.ts', 'interface', 'ClientTraining')));
  assert.equal(client.failure, null);
  // the worker reports that it cannot start: a fatal error event, and `failure` is the Error every request rejects with
  const errors = [];
  client.addEventListener('error', (e) => errors.push(e.detail));
  const pending = client.version();
  onMessage({ data: { type: 'fatal', message: 'could not instantiate the WebAssembly module: test' } });
  assert.equal(errors.length, 1);
  const detail = fields('ErrorDetail', 'www/sdk/client.d.ts');
  assert.deepEqual(sorted(Object.keys(errors[0])), every(detail));
  assert.deepEqual(detail.optional, ['fatal']);
  assert.equal(errors[0].fatal, true);
  assert.ok(client.failure instanceof Error);
  await assert.rejects(pending, (e) => e === client.failure);
  await assert.rejects(client.metrics(), (e) => e === client.failure);
  client.close();

  // the options createClient reads are the declared ones
  const options = new Set([...read('www/sdk/client.js').matchAll(/options\.(\w+)/g)].map((x) => x[1]));
  assert.deepEqual(sorted(options), every(fields('ClientOptions', 'www/sdk/client.d.ts')));

  // a worker that cannot be constructed (a CSP without worker-src blob:): failure set at once, naming the CSP
  const csp = createClient({ createWorker: () => { throw new DOMException('refused', 'SecurityError'); } });
  assert.ok(csp.failure instanceof Error);
  assert.match(csp.failure.message, /worker-src blob:/);
  await assert.rejects(csp.load('S1'), (e) => e === csp.failure);
  csp.close();
});

test("the element's members, observed attributes and documented attributes are the declared ones", async () => {
  // enough of the DOM to define the class in Node (nothing is constructed)
  globalThis.HTMLElement ??= class {};
  globalThis.customElements ??= { get: () => undefined, define() {} };
  const { ChemoswimDemo } = await import(new URL('www/embed.js', root));
  const lifecycle = ['constructor', 'connectedCallback', 'disconnectedCallback', 'attributeChangedCallback'];
  const runtime = [...Object.getOwnPropertyNames(ChemoswimDemo.prototype).filter((n) => !lifecycle.includes(n)), 'observedAttributes'];
  // addEventListener/removeEventListener are HTMLElement's, declared again only to type the event map
  const declared = [...members('www/embed.d.ts', 'class', 'ChemoswimDemo')].filter((n) => !/^(add|remove)EventListener$/.test(n));
  assert.deepEqual(sorted(runtime), sorted(declared));
  const d = read('www/embed.d.ts');
  const union = [...d.match(/^export type ChemoswimDemoAttribute =([^;]*);/m)[1].matchAll(/'([^']+)'/g)].map((x) => x[1]);
  assert.deepEqual(sorted(union), sorted(ChemoswimDemo.observedAttributes));
  // every attribute the element reads is in the module comment's list
  const src = read('www/embed.js');
  const used = new Set([...src.matchAll(/(?:get|has)Attribute\('(\w+)'\)/g)].map((x) => x[1]));
  const listed = new Set([...d.slice(0, d.indexOf('@module')).matchAll(/^ \* - `(\w+)`:/gm)].map((x) => x[1]));
  assert.deepEqual(sorted(listed), sorted(used));
});

test('every JavaScript entry point of package.json has its declarations; the SDK internals are not exported', () => {
  const pkg = JSON.parse(read('package.json'));
  const targets = [];
  for (const [sub, target] of Object.entries(pkg.exports)) {
    if (typeof target === 'string') { targets.push(target); continue; }
    assert.ok(target.types, `exports["${sub}"] has "types"`);
    assert.ok(existsSync(new URL(target.types, root)), `${target.types} exists`);
    for (const cond of Object.values(target)) {
      if (typeof cond === 'object') { assert.ok(cond.types, `exports["${sub}"] (${JSON.stringify(cond)}) has "types"`); targets.push(cond.default); } else targets.push(cond);
    }
  }
  // www/sdk/assets.js (wasm and policy sources), errors.js and worker.js are reached only through the
  // entry points (their exports are re-exported or internal), and pkg/* are wasm-pack's and the build's
  for (const internal of ['assets.js', 'errors.js', 'worker.js']) {
    assert.ok(!targets.some((t) => t === `./www/sdk/${internal}` || t.startsWith('./www/sdk/*')), `www/sdk/${internal} is not an entry point`);
  }
  assert.ok(existsSync(new URL(pkg.types, root)));
});
