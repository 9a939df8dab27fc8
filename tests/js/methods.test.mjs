// The worker protocol's method list (www/sdk/methods.js) is the one the client, the worker and the
// declarations use: a method in the list and missing from client.d.ts (or declared and missing from
// the list) fails here, and so does a client member that sends another request than the worker serves.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { METHODS } from '../../www/sdk/methods.js';
import { serve } from '../../www/sdk/worker-core.js';
import { createClient } from '../../www/sdk/client.js';

const root = new URL('../../', import.meta.url);
const read = (path) => readFileSync(new URL(path, root), 'utf8');
const sorted = (s) => [...s].sort();

/** The members (properties and methods at the first indentation level) of an interface of client.d.ts. */
function members(name) {
  const m = read('www/sdk/client.d.ts').match(new RegExp(`^export interface ${name}(?: extends [^{]*)? \\{([\\s\\S]*?)\\n\\}`, 'm'));
  assert.ok(m, `client.d.ts declares interface ${name}`);
  const body = m[1].replace(/\/\*\*[\s\S]*?\*\//g, '');
  return new Set([...body.matchAll(/^ {2}(?:readonly )?(\w+)\??[:(<]/gm)].map((x) => x[1]));
}

/** The string literals of the union type `name` of client.d.ts. */
function literals(name) {
  const m = read('www/sdk/client.d.ts').match(new RegExp(`^export type ${name} =([^;]*);`, 'm'));
  assert.ok(m, `client.d.ts declares ${name}`);
  return [...m[1].matchAll(/'([^']+)'/g)].map((x) => x[1]);
}

// the Client's own members, not requests of the protocol
const OWN = ['addEventListener', 'removeEventListener', 'call', 'train', 'restarts', 'failure', 'close'];
const withMember = METHODS.filter((m) => m.member);
const topLevel = withMember.filter((m) => !m.member.includes('.'));
const training = withMember.filter((m) => m.member.startsWith('train.'));

test('the method list is well formed', () => {
  const kinds = new Set(['query', 'command', 'stream', 'control']);
  assert.equal(new Set(METHODS.map((m) => m.name)).size, METHODS.length, 'names are unique');
  assert.equal(new Set(withMember.map((m) => m.member)).size, withMember.length, 'members are unique');
  for (const m of METHODS) {
    assert.ok(kinds.has(m.kind), `${m.name}: kind ${m.kind}`);
    assert.ok(Array.isArray(m.args), `${m.name}: args`);
    if (m.member) assert.match(m.member, /^(train\.)?\w+$/, m.name);
    // a query changes nothing, so a restart has nothing of it to replay
    if (m.kind === 'query') assert.equal(m.replay, undefined, `${m.name} is a query`);
    for (const name of [...(m.replay?.forgets ?? []), m.replay?.amends].filter(Boolean)) {
      assert.ok(METHODS.some((x) => x.name === name && x.replay), `${m.name}: replay names ${name}, a replayed method`);
    }
  }
  assert.deepEqual(training.map((m) => m.member), withMember.filter((m) => m.member.includes('.')).map((m) => m.member), 'train.* is the only group');
});

/** The members of an exported class of index.d.ts. */
function classMembers(name) {
  const m = read('www/sdk/index.d.ts').match(new RegExp(`^export (?:declare )?class ${name}(?: extends [^{]*)? \\{([\\s\\S]*?)\\n\\}`, 'm'));
  assert.ok(m, `index.d.ts declares class ${name}`);
  return new Set([...m[1].replace(/\/\*\*[\s\S]*?\*\//g, '').matchAll(/^ {2}(?:static )?(\w+)\??[(<]/gm)].map((x) => x[1]));
}

test('a forwarded method is a function of the SDK or a method of its Simulation', () => {
  const sim = classMembers('Simulation');
  for (const m of METHODS.filter((x) => x.forward)) {
    assert.ok(['sdk', 'scene'].includes(m.forward), `${m.name}: forward ${m.forward}`);
    if (m.forward === 'sdk') assert.match(read('www/sdk/index.d.ts'), new RegExp(`^export function ${m.name}\\(`, 'm'), m.name);
    else assert.ok(sim.has(m.name), `Simulation.${m.name} is declared`);
  }
  for (const m of METHODS.filter((x) => x.frame)) assert.equal(m.forward, 'scene', `${m.name}: frame goes with forward 'scene'`);
});

test('client.d.ts declares exactly the methods of the list', () => {
  // WorkerMethod (what Client.call takes) is every method a client member sends
  assert.deepEqual(sorted(literals('WorkerMethod')), sorted(withMember.map((m) => m.name)));
  // the Client's members are its own ones and the list's; ClientTraining's are the train.* ones
  assert.deepEqual(sorted(members('Client')), sorted([...OWN, ...topLevel.map((m) => m.member)]));
  assert.deepEqual(sorted(members('ClientTraining')), sorted(training.map((m) => m.member.slice('train.'.length))));
  // a method without a client member is documented for the hosts that send it
  for (const m of METHODS.filter((x) => !x.member)) assert.match(read('www/sdk/worker-core.d.ts'), new RegExp(`\`${m.name}\``), m.name);
});

test('the worker serves every method of the list, and no other', () => {
  const { port1, port2 } = new MessageChannel();
  const served = serve(port2, { version: () => '0.0.0' });
  assert.deepEqual(sorted(Object.keys(served.methods)), sorted(METHODS.map((m) => m.name)));
  port1.close();
  port2.close();
});

/** A worker that answers every request with `true` and logs `[method, ...args]`; `crash()` kills it. */
function stubWorkers(log) {
  const workers = [];
  const spawn = () => {
    let listener = null;
    const w = {
      postMessage(msg) {
        if (msg?.id === undefined) return;
        log.push([msg.method, ...msg.args]);
        queueMicrotask(() => listener?.({ data: { id: msg.id, ok: true, result: true } }));
      },
      addEventListener(type, f) {
        if (type !== 'message') return;
        listener = f;
        queueMicrotask(() => f({ data: { type: 'ready', version: '0.0.0' } }));
      },
      terminate() { listener = null; },
      crash: () => listener({ data: { type: 'crash', message: 'test crash' } }),
    };
    workers.push(w);
    return w;
  };
  return { spawn, workers };
}

test('every client member sends the request of its method, with the declared defaults', async () => {
  const log = [];
  const { spawn } = stubWorkers(log);
  const client = createClient({ createWorker: spawn });
  const sample = { load: ['S1'], setAction: [[0.5]], setParam: ['uv', 1], setSource: [0, 1, 2, 3], setDriver: ['idle'], setSpeed: [5] };
  for (const m of withMember) {
    const [group, name] = m.member.includes('.') ? m.member.split('.') : [null, m.member];
    const fn = group ? client[group][name] : client[name];
    assert.equal(typeof fn, 'function', m.member);
    log.length = 0;
    await fn(...(sample[m.member] ?? []));
    assert.equal(log.length, 1, m.member);
    const [method, ...args] = log[0];
    assert.equal(method, m.name, `client.${m.member} sends ${m.name}`);
    if (!m.wire) assert.deepEqual(args, m.args.map((a, i) => (sample[m.member] ?? [])[i] ?? a.default), `${m.member}: defaults`);
  }
  assert.deepEqual(log[0], ['__panic']);
  client.close();
});

test('a restarted worker gets the scene, its changes and the run again, in order', async () => {
  const log = [];
  const { spawn, workers } = stubWorkers(log);
  const client = createClient({ createWorker: spawn });
  const driver = { gait: 'sine' };
  const view = { x0: 0, y0: 0, x1: 1, y1: 1, nx: 2, ny: 2 };
  await client.setView(view); // before the load: kept by it
  await client.load('S4', { dt: 0.1 });
  await client.setAction(new Float64Array([0.5, -0.5]));
  await client.setDriver(driver); // forgets the action
  await client.setAction([0.1]);
  await client.setParam('uv', 1);
  await client.setParam('qd', 2);
  await client.setParam('uv', 3); // replaces uv, in its place
  await client.setSource(1, 4, 5, 6);
  await client.setSource(0, 1, 2, 3);
  await client.run({ stepsPerSecond: 5 });
  await client.setSpeed(10);
  await client.metrics();
  await client.step(3);
  const restarted = new Promise((r) => client.addEventListener('restart', (e) => r(e.detail), { once: true }));
  log.length = 0;
  workers.at(-1).crash();
  assert.deepEqual(await restarted, { restarts: 1 });
  assert.deepEqual(log, [
    ['load', { preset: 'S4', overrides: { dt: 0.1 } }],
    ['setDriver', driver],
    ['setAction', [0.1]],
    ['setParam', 'uv', 3],
    ['setParam', 'qd', 2],
    ['setSource', 1, 4, 5, 6],
    ['setSource', 0, 1, 2, 3],
    ['setView', view],
    ['run', { stepsPerSecond: 10 }],
  ]);

  // a pause forgets the run, a new scene its changes (not the view), and a null view is none
  await client.pause();
  await client.setSpeed(20);
  await client.load({ config: { robot: 'flagellar', hinges: 3 } });
  await client.setSource(0, 1, 1, 1);
  await client.load('S1');
  await client.setView(null);
  const again = new Promise((r) => client.addEventListener('restart', (e) => r(e.detail), { once: true }));
  log.length = 0;
  workers.at(-1).crash();
  assert.deepEqual(await again, { restarts: 2 });
  assert.deepEqual(log, [['load', { preset: 'S1', overrides: undefined }]]);

  // no scene loaded: nothing to replay
  const fresh = createClient({ createWorker: spawn });
  await fresh.setView(view);
  await fresh.run();
  const none = new Promise((r) => fresh.addEventListener('restart', (e) => r(e.detail), { once: true }));
  log.length = 0;
  workers.at(-1).crash();
  await none;
  assert.deepEqual(log, []);
  client.close();
  fresh.close();
});
