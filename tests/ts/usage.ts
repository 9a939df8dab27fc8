// Type-checked (tsc --noEmit) use of every public call of the SDK, the worker client and the element.
import { init, presets, preset, probe, version, Simulation, LowTrainer, HighTrainer, ChemoswimCrash, loadPretrained, withPretrained, pretrainedNames, isPretrainedLoaded, registerPretrained, type SceneConfig, type Metrics, type CurveRow, type HighTrainOptions } from 'chemoswim';
import { createClient, type WorkerFrame } from 'chemoswim/worker';
import { ChemoswimDemo } from 'chemoswim/embed';

export async function sdk(): Promise<number> {
  await init();
  const v: string = version();
  const list = presets();
  const cfg: SceneConfig = { ...preset(list[0].name), dt: 0.1, driver: { gait: 'triangle' } };
  const sim = Simulation.fromConfig(cfg);
  const other = Simulation.fromPreset('S4', { sources: [{ position: [3, 0], strength: 1 }], flow: { cellular_vortex: { strength: 0.01, cell: 1 } } });
  sim.step(10).setAction(new Float64Array(cfg.hinges)).setDriver('idle').setParam('uv', 0.01).setSource(0, 1, 2, 1);
  const xy: Float64Array = sim.nodes();
  const m: Metrics = sim.metrics();
  const d: number | null = m.distance_to_target;
  const grid: Float64Array = sim.sampleConcentration(-1, -1, 1, 1, 16, 16);
  const walls: [number, number][][] = sim.walls();
  const out = probe({ robot: 'flagellar', hinges: 3, angles: [0, 0, 0], rates: [0.1, 0, -0.1] });
  const t = LowTrainer.create({ robot: 'flagellar', hinges: 9, ppo: { num_envs: 2 } });
  const row: CurveRow = t.iterate();
  const policy: string = t.policyJson();
  await loadPretrained(['flagellar9-propel']);
  await loadPretrained();
  const names: string[] = pretrainedNames();
  const loaded: boolean = isPretrainedLoaded(names[0]);
  registerPretrained('flagellar9-propel', '{}');
  const lazy: Simulation = await Simulation.load('S4');
  const again: Simulation = await withPretrained(() => Simulation.fromPreset('S5'));
  const hc: HighTrainOptions = { robot: 'ameboid', hinges: 20, disturbance: 0.6, flow: { cellular_vortex: { strength: 0.005, cell: 1 } }, ppo: { num_envs: 2 } };
  const h: HighTrainer = await HighTrainer.load(hc);
  const hrow: CurveRow = h.iterate();
  const hp = JSON.parse(h.policyJson());
  lazy.setDriver({ chemotaxis_json: hp });
  const interval: number = h.config().env.interval;
  const resumed: HighTrainer = HighTrainer.fromCheckpointJson(h.checkpointJson());
  try { sim.step(1); } catch (e) { if (e instanceof ChemoswimCrash) console.log(e.message); }
  sim.free(); other.free(); t.free(); lazy.free(); again.free(); h.free(); resumed.free();
  return Number(loaded) + interval + (hrow.distance_to_target ?? 0) + xy.length + grid.length + walls.length + out.velocity[0] + row.mean_reward + policy.length + v.length + (d ?? 0);
}

export async function worker(): Promise<void> {
  const client = createClient();
  client.addEventListener('frame', (e) => { const f: WorkerFrame = e.detail; console.log(f.nodes.length, f.concentration?.data.length); });
  client.addEventListener('crash', (e) => console.log(e.detail.message));
  const r = await client.load('S4');
  console.log(r.config.hinges, r.preset?.movie);
  await client.setView({ x0: -1, y0: -1, x1: 1, y1: 1, nx: 32, ny: 32, concentration: true });
  await client.run({ stepsPerSecond: Infinity });
  const m = await client.step(5);
  console.log(m.time);
  await client.train.start({ skill: 'propel' });
  const rows = await client.train.iterate(2);
  console.log(rows[0].speed);
  await client.train.start({ level: 'high', hinges: 9, disturbance: 0.2 });
  await client.setDriver({ chemotaxis_json: JSON.parse(await client.train.policy()) });
  client.close();
}

export function element(): void {
  const el = document.createElement('chemoswim-demo');
  const same: ChemoswimDemo = el;
  el.setAttribute('scene', 'S1');
  void same.play();
}
