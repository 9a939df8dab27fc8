// The methods of the worker protocol, declared once. The client (client.js) builds its members from
// this list, the worker (worker-core.js) its dispatch, defaults and argument checks; the
// declarations (client.d.ts: `WorkerMethod`, `Client`, `ClientTraining`) cannot be generated at run
// time, so tests/js/methods.test.mjs fails when they and this list disagree.
//
// An entry:
//   name        the protocol's method: a request is `{id, method: name, args}`.
//   kind        'query'   reads, changes nothing (a restart does not replay it);
//               'command' changes the worker's state;
//               'stream'  runs a while, posting `frame` or `train` events (ended early by a 'control');
//               'control' ends a stream in progress: counted when it arrives, before it is served.
//   member      the client's member: 'step', 'train.start' (a member of `client.train`); null: none
//               (the request is sent with `client.call(name)`).
//   args        the protocol's arguments in order: `{name, default, check}`. The worker fills in a
//               missing (undefined) argument with `default` and runs `check(label, value)` before the
//               handler (label: `name(arg): arg`, as in the SDK's messages); what `check` returns is
//               what the handler gets. Without `check` the SDK call the handler makes checks it. The
//               client member takes the same arguments and defaults.
//   forward     'sdk': the worker calls the SDK's function of this name; 'scene': the loaded scene's
//               method of this name (a query resolves to its result, a command to `true`, and
//               with `frame: true` posts a frame when the scene is not running). Without it the
//               method has a handler of its own in worker-core.js.
//   wire        (member arguments) => protocol arguments, for a member whose signature differs.
//   replay      how the client remembers the request, to send it again to a new worker after a crash:
//                 key(args)   one remembered request per key (setParam per name), else the last one;
//                 forgets     the remembered requests of these methods are dropped;
//                 amends      instead of being remembered, it updates the remembered request of
//                             that method (if any) with `with(rememberedArgs, args)`.
//               A request whose arguments are all null or undefined is forgotten instead (the new
//               worker starts without it). Remembered requests are replayed in the order of this
//               list (the scene first, running last), and only if a scene was loaded.
import * as check from './validate.js';

/** Most control steps of one worker `step(n)` request (run in stoppable chunks). */
export const MAX_WORKER_STEPS = 1e9;
/** Most iterations of one `trainIterate(n)` request. */
export const MAX_TRAIN_ITERATIONS = 100000;

export const METHODS = Object.freeze([
  { name: 'version', kind: 'query', member: 'version', args: [], forward: 'sdk' },
  { name: 'presets', kind: 'query', member: 'presets', args: [], forward: 'sdk' },
  { name: 'hasTraining', kind: 'query', member: 'hasTraining', args: [], forward: 'sdk' },
  {
    name: 'load', kind: 'command', member: 'load',
    args: [{ name: 'spec', default: {}, check: (label, spec) => check.object(label, spec) }],
    // `load(name, overrides)` or `load({preset, overrides} | {config})`
    wire: (scene, overrides) => [typeof scene === 'string' ? { preset: scene, overrides } : scene],
    replay: { forgets: ['setDriver', 'setAction', 'setParam', 'setSource', 'run'] },
  },
  {
    name: 'setDriver', kind: 'command', member: 'setDriver',
    args: [{ name: 'driver' }],
    replay: { forgets: ['setAction'] },
  },
  {
    name: 'setAction', kind: 'command', member: 'setAction', forward: 'scene',
    args: [{ name: 'a' }],
    wire: (a) => [Array.from(a)], // a typed array crosses as a plain array
    replay: {},
  },
  {
    name: 'setParam', kind: 'command', member: 'setParam', forward: 'scene', frame: true,
    args: [{ name: 'name' }, { name: 'value' }],
    replay: { key: ([name]) => name },
  },
  {
    name: 'setSource', kind: 'command', member: 'setSource', forward: 'scene', frame: true,
    args: [{ name: 'i' }, { name: 'x' }, { name: 'y' }, { name: 'strength' }],
    replay: { key: ([i]) => i },
  },
  {
    name: 'setView', kind: 'command', member: 'setView',
    args: [{
      name: 'view',
      check(label, v) {
        if (v !== undefined && v !== null) {
          check.object(label, v);
          check.grid(v.x0, v.y0, v.x1, v.y1, v.nx, v.ny);
        }
        return v;
      },
    }],
    replay: {},
  },
  {
    name: 'run', kind: 'stream', member: 'run',
    // stepsPerSecond (Infinity: as fast as possible) is checked by the handler, once a scene is there
    args: [{ name: 'opts', default: {}, check: (label, opts) => check.options(label, opts) }],
    replay: {},
  },
  {
    name: 'step', kind: 'stream', member: 'step',
    args: [{ name: 'n', default: 1, check: (label, n) => check.integer(label, n, 1, MAX_WORKER_STEPS) }],
  },
  { name: 'pause', kind: 'control', member: 'pause', args: [], replay: { forgets: ['run'] } },
  /** `pause` that no client member sends: for a host of its own that stops a long request. */
  { name: 'stop', kind: 'control', member: null, args: [] },
  {
    name: 'setSpeed', kind: 'command', member: 'setSpeed',
    args: [{ name: 'stepsPerSecond' }],
    replay: { amends: 'run', with: ([opts], [stepsPerSecond]) => [{ ...opts, stepsPerSecond }] },
  },
  { name: 'metrics', kind: 'query', member: 'metrics', args: [], forward: 'scene' },
  {
    name: 'trainStart', kind: 'command', member: 'train.start',
    args: [{ name: 'config', default: {}, check: (label, config) => check.object(label, config) }],
  },
  {
    name: 'trainIterate', kind: 'stream', member: 'train.iterate',
    args: [{ name: 'n', default: 1, check: (label, n) => check.integer(label, n, 1, MAX_TRAIN_ITERATIONS) }],
  },
  { name: 'trainPolicy', kind: 'query', member: 'train.policy', args: [] },
  {
    name: 'bench', kind: 'query', member: 'bench',
    args: [
      { name: 'robot', default: 'flagellar' },
      { name: 'hinges', default: 9 },
      {
        name: 'seconds', default: 2,
        check(_label, seconds) {
          if (!(seconds > 0 && seconds <= 60)) throw new Error(`bench: seconds must be in (0, 60] (got ${seconds})`);
          return seconds;
        },
      },
    ],
  },
  /** Test hook: makes the worker's instance panic. */
  { name: '__panic', kind: 'command', member: '__panic', args: [] },
].map((m) => Object.freeze(m)));

/** The declared arguments of a request with the missing ones defaulted (extra ones dropped). */
export function withDefaults(method, args) {
  // a fresh copy of an object default for every request, as a default parameter would give
  const fallback = (d) => (d !== null && typeof d === 'object' ? { ...d } : d);
  return method.args.map((a, i) => (args[i] === undefined ? fallback(a.default) : args[i]));
}

/** `args` of a request defaulted and checked as declared, ready for the handler. */
export function checkedArgs(method, args) {
  return withDefaults(method, args).map((v, i) => {
    const a = method.args[i];
    return a.check ? a.check(`${method.name}(${a.name}): ${a.name}`, v) : v;
  });
}
