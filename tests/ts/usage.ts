// Type-checked (tsc --noEmit) use of every public call of the SDK, the worker client and the element.
// The `@ts-expect-error` lines are mistakes the declarations must reject: tsc fails if one of them
// type-checks (the directive is then unused).
import {
  init, presets, preset, probe, version, crashed, benchSteps, hasTraining, Simulation, LowTrainer, HighTrainer,
  ChemoswimCrash, loadPretrained, withPretrained, pretrainedNames, isPretrainedLoaded, registerPretrained,
  type SceneConfig, type Metrics, type CurveRow, type LowCurveRow, type HighCurveRow, type HighTrainOptions,
  type PresetName, type SceneName, type MovieId, type PpoConfig, type DriverConfig, type ScenePreset,
  type PolicySource, type WasmSource, type InitOptions, type PretrainedName, type Discretization, type PointLayout,
  type RingBox, type LowEnvConfig,
} from 'chemoswim';
import {
  createClient, ChemoswimCrash as ClientCrash, type WorkerFrame, type LoadResult, type Client, type ClientOptions, type ErrorDetail,
} from 'chemoswim/worker';
import { serve } from 'chemoswim/worker-core';
import { ChemoswimDemo, type ChemoswimDemoEventMap } from 'chemoswim/embed';
import { init as initNode, Simulation as NodeSimulation } from '../../www/sdk/node.js';

export async function sdk(): Promise<number> {
  await init();
  // where the module and the policies come from: a URL, bytes, a module, a Response (or a promise of one)
  const base: PolicySource = new URL('https://cdn.example/chemoswim/pkg/policies/');
  const fromDisk: PolicySource = async (name: PretrainedName) => `{"name": "${name}"}`;
  const opts: InitOptions = { policies: base };
  await init('https://cdn.example/chemoswim/pkg/chemoswim_bg.wasm', opts);
  await init(new URL('../pkg/chemoswim_bg.wasm', 'https://lab.example/'), { policies: 'policies/' });
  await init(fetch('chemoswim_bg.wasm'), { policies: fromDisk });
  await init(await fetch('chemoswim_bg.wasm'));
  await init(new Uint8Array(8), { policies: (name) => `${name}.json` });
  await init(await WebAssembly.compile(new ArrayBuffer(8)));
  const source: WasmSource = new ArrayBuffer(8);
  await init(source);
  const v: string = version();
  const dead: string | null = crashed();
  const list: ScenePreset[] = presets();
  const first: PresetName = list[0].name;
  const movie: MovieId = list[0].movie;
  const cfg: SceneConfig = { ...preset(first), dt: 0.1, driver: { gait: 'triangle' } };
  const sim = Simulation.fromConfig(cfg);
  const other = Simulation.fromPreset('S4', { sources: [{ position: [3, 0], strength: 1 }], flow: { cellular_vortex: { strength: 0.01, cell: 1 } } });
  const byName = Simulation.fromPreset('flagellar-channel', { constriction: 0.25, wall_stroke: 'compliant', discretization: { epsilon: 0.003 } });
  // the authors' point layout, in a full scene and as an override; the ring's hinge box
  const nodes: Discretization = { force_points_per_link: 4, quadrature_points_per_link: 8, epsilon: 0.0025, layout: 'nodes' };
  const layout: PointLayout | undefined = Simulation.fromConfig({ robot: 'flagellar', hinges: 9, discretization: nodes }).config().discretization?.layout;
  const ring = Simulation.fromPreset('S3', { angle_box: 'hinges', discretization: { layout: 'centres' } });
  const lowEnv: LowEnvConfig = { robot: 'ameboid', hinges: 20, skill: 'propel', lambda: 10, layout: 'nodes', ring_box: 'hinge' };
  const ringBox: RingBox | undefined = LowTrainer.create({ ...lowEnv, ppo: { num_envs: 1 } }).config().env.ring_box;
  const highRing: HighTrainOptions = { robot: 'ameboid', hinges: 20, layout: 'nodes', ring_box: 'link' };
  const highBox: RingBox | undefined = (await HighTrainer.load(highRing)).config().env.ring_box;
  console.log(layout, ringBox, highBox);
  ring.free();
  sim.step(10).setAction(new Float64Array(cfg.hinges)).setDriver('idle').setParam('uv', 0.01).setSource(0, 1, 2, 1);
  const xy: Float64Array = sim.nodes();
  const m: Metrics = sim.metrics();
  const d: number | null = m.distance_to_target;
  const grid: Float64Array = sim.sampleConcentration(-1, -1, 1, 1, 16, 16);
  const walls: [number, number][][] = sim.walls();
  const out = probe({ robot: 'flagellar', hinges: 3, angles: [0, 0, 0], rates: [0.1, 0, -0.1] });
  const solves: number = benchSteps('ameboid', 20, 2);
  const t = LowTrainer.create({ robot: 'flagellar', hinges: 9, at_bound: 'hold', ppo: { num_envs: 2, ent_coef: 0.01, reward_centering: false } });
  const row: LowCurveRow = t.iterate();
  const speed: number = row.speed;
  const lambda: number = t.config().env.lambda;
  const policy: string = t.policyJson();
  const full = LowTrainer.create(t.config());
  await loadPretrained(['flagellar9-propel']);
  await loadPretrained();
  const names: string[] = pretrainedNames();
  const loaded: boolean = isPretrainedLoaded('flagellar9-chemotaxis');
  registerPretrained('flagellar9-propel', '{}');
  const lazy: Simulation = await Simulation.load('S4');
  const again: Simulation = await withPretrained(() => Simulation.fromPreset('S5'));
  const drivers: DriverConfig[] = ['idle', { primitive: 'LF' }, { primitive: '3' }, { policy: 'ameboid20-propel' }, { chemotaxis: 'coarse' }, { chemotaxis: 'flagellar9-vortex' }];
  const hc: HighTrainOptions = { robot: 'ameboid', hinges: 20, disturbance: 0.6, flow: { cellular_vortex: { strength: 0.005, cell: 1 } }, ppo: { num_envs: 2 } };
  const h: HighTrainer = await HighTrainer.load(hc);
  const hrow: HighCurveRow = h.iterate();
  const rows: CurveRow[] = [row, hrow, ...h.curve()];
  const hp = JSON.parse(h.policyJson());
  lazy.setDriver({ chemotaxis_json: hp });
  const interval: number = h.config().env.interval;
  const resumed: HighTrainer = HighTrainer.fromCheckpointJson(h.checkpointJson());
  try { sim.step(1); } catch (e) { if (e instanceof ChemoswimCrash) console.log(e.name, e.message); }
  {
    using scoped = Simulation.fromPreset('S1');
    scoped.step(1);
  }
  sim.free(); other.free(); byName.free(); t.free(); full.free(); lazy.free(); again.free(); h.free(); resumed.free();
  return Number(loaded) + interval + hrow.distance_to_target + xy.length + grid.length + walls.length + out.velocity[0]
    + row.mean_reward + policy.length + v.length + (d ?? 0) + solves + speed + lambda + names.length + drivers.length
    + rows.length + movie.length + (dead?.length ?? 0) + Number(hasTraining());
}

export async function node(): Promise<number> {
  await initNode();
  await initNode(undefined, { policies: async (name) => `${name}.json` });
  const sim: Simulation = NodeSimulation.fromPreset('S3');
  return sim.step(1).metrics().time;
}

export async function worker(): Promise<void> {
  const client: Client = createClient({ maxRestarts: 2 });
  const options: ClientOptions = { wasm: new URL('https://cdn.example/chemoswim_bg.wasm'), policies: 'https://cdn.example/policies/' };
  const custom: Client = createClient(options);
  custom.addEventListener('error', (e) => { const d: ErrorDetail = e.detail; if (d.fatal) console.log(d.message, custom.failure?.message); });
  const failed: Error | null = custom.failure;
  console.log(failed === null);
  custom.close();
  createClient({ wasm: new Uint8Array(8), policies: async (name) => name }).close();
  client.addEventListener('frame', (e) => { const f: WorkerFrame = e.detail; console.log(f.nodes.length, f.concentration?.data.length, f.running); });
  client.addEventListener('crash', (e) => console.log(e.detail.message));
  client.addEventListener('restart', (e) => console.log(e.detail.restarts));
  client.addEventListener('train', (e) => console.log(e.detail.mean_reward, e.detail.speed));
  const r: LoadResult = await client.load('S4');
  console.log(r.config.hinges, r.preset?.movie);
  await client.load({ preset: 'ameboid-channel', overrides: { wall_stroke: 'compliant' } });
  await client.setView({ x0: -1, y0: -1, x1: 1, y1: 1, nx: 32, ny: 32, concentration: true });
  await client.run({ stepsPerSecond: Infinity });
  const m = await client.step(5);
  console.log(m.time);
  const { seed }: { seed: number } = await client.train.start({ skill: 'propel', budget: 'browser' });
  await client.train.start({ skill: 'propel', seed, budget: 'cli' });
  const rows = await client.train.iterate(2);
  console.log(rows[0].speed);
  await client.train.start({ level: 'high', hinges: 9, disturbance: 0.2 });
  await client.setDriver({ chemotaxis_json: JSON.parse(await client.train.policy()) });
  await client.__panic().catch((e: unknown) => { if (e instanceof ClientCrash && e instanceof ChemoswimCrash) console.log(e.message); });
  client.close();
}

export function workerCore(port: MessagePort): void {
  const served = serve(port, { init, presets, preset, probe, version } as unknown as Parameters<typeof serve>[1], { frameInterval: 50 });
  void served.methods.load;
}

export function element(): void {
  const el = document.createElement('chemoswim-demo');
  const same: ChemoswimDemo = el;
  el.setAttribute('scene', 'S1');
  el.addEventListener('load', (e) => { const r: LoadResult = e.detail; console.log(r.config.robot, el.running, el.client?.restarts); });
  el.addEventListener('error', (e) => console.log(e.detail.message));
  el.setAttribute('wasm', 'https://cdn.example/chemoswim_bg.wasm');
  el.setAttribute('policies', 'https://cdn.example/policies/');
  const playing: boolean = el.playing;
  const advancing: boolean = el.running;
  console.log(playing && !advancing);
  el.addEventListener('click', (e) => console.log(e.clientX));
  const map: ChemoswimDemoEventMap['load'] = new CustomEvent('load', { detail: null as unknown as LoadResult });
  void map;
  void same.play();
  void same.load('ameboid-vortex-weak');
}

// Mistakes the types must catch.
export function mistakes(sim: Simulation, client: Client, el: ChemoswimDemo, div: HTMLDivElement): void {
  // @ts-expect-error a preset name that does not exist
  Simulation.fromPreset('flagellar-propulsoin');
  // @ts-expect-error a movie id that does not exist
  void Simulation.load('S14');
  // @ts-expect-error a scene name that is not a SceneName
  const scene: SceneName = 'S0';
  void scene;
  // @ts-expect-error a wrong preset name through the worker client
  void client.load('ameboid');
  // @ts-expect-error an unknown PpoConfig key
  LowTrainer.create({ ppo: { num_env: 2 } });
  // @ts-expect-error an unknown PpoConfig key in a PpoConfig
  const ppo: PpoConfig = { learning_rat: 1e-3 };
  void ppo;
  // @ts-expect-error a point layout that does not exist
  Simulation.fromConfig({ robot: 'flagellar', hinges: 9, discretization: { force_points_per_link: 4, quadrature_points_per_link: 8, epsilon: 0.0025, layout: 'vertices' } });
  // @ts-expect-error the ring's box is "link" or "hinge" (the AngleBox is "hinges")
  LowTrainer.create({ robot: 'ameboid', hinges: 20, ring_box: 'hinges' });
  // @ts-expect-error an unknown key of a scene config
  Simulation.fromConfig({ robot: 'flagellar', hinges: 9, speed: 1 });
  // @ts-expect-error a live parameter that does not exist
  sim.setParam('qq', 1);
  // @ts-expect-error a driver that does not exist
  sim.setDriver({ gait: 'square' });
  // @ts-expect-error a client event type that does not exist
  client.addEventListener('frames', () => {});
  // @ts-expect-error the wrong payload for a client event
  client.addEventListener('crash', (e: CustomEvent<number>) => console.log(e.detail));
  // @ts-expect-error the element's load event carries a LoadResult, not a number
  el.addEventListener('load', (e: CustomEvent<number>) => console.log(e.detail));
  // @ts-expect-error no global augmentation: another element's load event is a plain Event without detail
  div.addEventListener('load', (e) => console.log(e.detail));
  // @ts-expect-error the element's error event is a CustomEvent<Error>, not an ErrorEvent
  el.addEventListener('error', (e) => console.log(e.filename));
  // @ts-expect-error a training level that does not exist
  void client.train.start({ level: 'middle' });
  // @ts-expect-error: budget is 'browser' or 'cli'
  void client.train.start({ budget: 'gpu' });
  // @ts-expect-error policies is a base URL or a loader, not a number
  void init(undefined, { policies: 5 });
  // @ts-expect-error a policy loader gets the policy's name and returns its JSON text, not an object
  void init(undefined, { policies: async (name: string) => ({ name }) });
  // @ts-expect-error an unknown init option
  void init(undefined, { wasm: 'chemoswim_bg.wasm' });
  // (a wrong `wasm` or `init` input cannot be caught here: lib.dom's WebAssembly.Module is an empty
  // interface, which every non-null value matches; the SDK rejects one at run time with a TypeError)
  // @ts-expect-error the client's policies are a base URL or a loader, not a list
  createClient({ policies: ['flagellar9-propel'] });
  // @ts-expect-error the client's failure is read-only
  client.failure = new Error('x');
  // @ts-expect-error the element's playing is read-only
  el.playing = true;
}
