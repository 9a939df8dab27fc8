// Types of the chemoswim SDK (www/sdk/index.js, the package's main entry).

/** Topology of the robot. */
export type Topology = 'flagellar' | 'ameboid';
/** Admissible box of the joint angles. */
export type AngleBox = 'symmetric' | 'reorientation';

/** How a point source moves. */
export type SourcePath =
  | 'static'
  | { circle: { center: [number, number]; radius: number; speed: number } }
  | { figure_eight: { center: [number, number]; size: number; speed: number } };

/** A point source `C = Q / (4 pi r)`; the first source of a scene is the target. */
export interface PointSource {
  position: [number, number];
  strength: number;
  path?: SourcePath;
}

/** The background flow. */
export type BackgroundFlow = 'none' | { cellular_vortex: { strength: number; cell: number } };

/** What drives the robot's hinges. */
export type DriverConfig =
  | 'idle'
  | { action: number[] }
  | { gait: 'sine' | 'triangle' }
  | { policy: string }
  | { policy_json: unknown }
  | { chemotaxis: string }
  | { chemotaxis_json: unknown };

/** The Stokes discretisation. */
export interface Discretization {
  force_points_per_link: number;
  quadrature_points_per_link: number;
  epsilon: number;
}

/** A scene (snake_case fields, as in the Rust `chemoswim::sim::SceneConfig`). */
export interface SceneConfig {
  robot: Topology;
  hinges: number;
  angle_box?: AngleBox;
  start?: [number, number];
  heading?: number;
  sources?: PointSource[];
  flow?: BackgroundFlow;
  driver?: DriverConfig;
  success_radius?: number;
  discretization?: Discretization | null;
  dt?: number;
  /** The constricted channel of Fig. 6 with this gap d (walls, grid concentration, target patch). */
  channel_gap?: number | null;
  /** How the stroke meets the channel walls: the stroke done in full or not at all (`"rigid"`,
   * the default) or hinges slowing where the shape does not fit (`"compliant"`). */
  wall_stroke?: WallStroke;
}

/** How a robot's stroke meets the walls (Rust `chemoswim::dynamics::WallStroke`). */
export type WallStroke = "compliant" | "rigid";

/** Deep partial, for `Simulation.fromPreset(name, overrides)`. */
export type DeepPartial<T> = T extends object ? { [K in keyof T]?: DeepPartial<T[K]> } : T;

/** A named scene preset (one per paper movie). */
export interface ScenePreset {
  name: string;
  title: string;
  /** `"S1"` .. `"S13"`. */
  movie: string;
  description: string;
  config: SceneConfig;
}

/** Live figures of a simulation. */
export interface Metrics {
  time: number;
  centroid: [number, number];
  heading: number;
  speed: number;
  distance_to_target: number | null;
  success: boolean;
  steps: number;
  rejected_steps: number;
}

/** Result of `probe()`: one instantaneous Stokes solve. */
export interface ProbeOutput {
  velocity: [number, number];
  rotation_rate: number;
  pressure_at_nodes: number[];
  nodes: [number, number][];
}

/** Input of `probe()`. */
export interface ProbeInput {
  robot: Topology;
  hinges: number;
  angles: number[];
  rates: number[];
  discretization?: Discretization | null;
  background?: { cellular_vortex: { strength: number; cell?: number } } | null;
}

/** Everything a renderer needs after a step. */
export interface Frame {
  /** Flat `x0, y0, x1, y1, ...`. */
  nodes: Float64Array;
  concentrations: Float64Array;
  pressures: Float64Array;
  /** Flat `x, y, strength` per source. */
  sources: Float64Array;
  metrics: Metrics;
}

/** Thrown after the WebAssembly instance trapped (a panic); the instance must be replaced. */
export class ChemoswimCrash extends Error {
  name: 'ChemoswimCrash';
}

/** Anything wasm-bindgen's init accepts: URL, Response, bytes or a compiled module. */
export type InitInput = string | URL | Request | Response | BufferSource | WebAssembly.Module;

/** Loads the WebAssembly module (once). In Node, the default reads pkg/chemoswim_bg.wasm with fs. */
export function init(input?: InitInput | Promise<InitInput>): Promise<void>;
/** The message of the panic that killed the instance, or null. */
export function crashed(): string | null;
export function version(): string;
export function presets(): ScenePreset[];
/** The config of a preset, by name or movie id (`"S4"`). */
export function preset(name: string): SceneConfig;
export function probe(input: string | ProbeInput): ProbeOutput;
/** Runs `steps` control steps of the native benchmark scene; returns the number of Stokes solves. */
export function benchSteps(robot: Topology, hinges: number, steps: number): number;
export function hasTraining(): boolean;
/** Names of the shipped pretrained policies. */
export function pretrainedNames(): string[];
/** Whether the weights of the shipped policy `name` are loaded into the instance. */
export function isPretrainedLoaded(name: string): boolean;
/** Hands the instance a shipped policy's JSON text (e.g. fetched from your own server). */
export function registerPretrained(name: string, json: string): void;
/**
 * Loads shipped policies (all without an argument); the .wasm leaves the weights out and fetches each
 * from `pkg/policies/<name>.js` on first use. The Node entry's `init()` loads them all.
 */
export function loadPretrained(names?: string | string[]): Promise<void>;
/** Runs a synchronous call, loading the pretrained policies it turns out to need first. */
export function withPretrained<T>(fn: () => T): Promise<T>;
/** Most control steps of one `Simulation.step(n)` or `benchSteps` call (10000); the worker chunks longer runs. */
export const MAX_STEPS_PER_CALL: number;
/** Most points along one side of a sampled grid (`nx`, `ny`: 1024). */
export const MAX_GRID_SIDE: number;
export function __panicForTest(): never;

/** A running scene. Call `free()` when done. */
export class Simulation {
  private constructor(raw: unknown);
  static fromPreset(name: string, overrides?: DeepPartial<SceneConfig> | null): Simulation;
  static fromConfig(config: SceneConfig): Simulation;
  /** `fromPreset` after loading the pretrained policies the scene needs. */
  static load(name: string, overrides?: DeepPartial<SceneConfig> | null): Promise<Simulation>;
  config(): SceneConfig;
  /** Advances `n` (an integer in [1, MAX_STEPS_PER_CALL], default 1) control steps; RangeError otherwise. */
  step(n?: number): this;
  setAction(action: Float64Array | ArrayLike<number>): this;
  setDriver(driver: DriverConfig): this;
  nodes(): Float64Array;
  pressures(): Float64Array;
  concentrations(): Float64Array;
  metrics(): Metrics;
  sources(): Float64Array;
  setSource(index: number, x: number, y: number, strength: number): this;
  /** `"qd"` (disturbing source strength), `"uv"` (vortex strength), `"us"` (source speed), `"gap"`. */
  setParam(name: 'qd' | 'uv' | 'us' | 'gap' | (string & {}), value: number): this;
  sampleConcentration(x0: number, y0: number, x1: number, y1: number, nx: number, ny: number): Float64Array;
  sampleVorticity(x0: number, y0: number, x1: number, y1: number, nx: number, ny: number): Float64Array;
  walls(): [number, number][][];
  frame(): Frame;
  free(): void;
  [Symbol.dispose](): void;
}

/** PPO settings (see `chemoswim::rl::ppo::PpoConfig`); all optional in the short form. */
export interface PpoConfig {
  seed?: number;
  num_envs?: number;
  steps_per_env?: number;
  hidden?: number[];
  learning_rate?: number;
  gamma?: number;
  gae_lambda?: number;
  clip_coef?: number;
  update_epochs?: number;
  minibatch_size?: number;
  [key: string]: unknown;
}

/** Short form of a lower-level training config. */
export interface LowTrainOptions {
  robot?: Topology;
  hinges?: number;
  skill?: 'propel' | 'reorient';
  lambda?: number;
  /** Reward taken per rejected step (default: 0 chain, 1 ring). */
  rejection_penalty?: number;
  /** Width (L) across the motion above which `width_penalty` per L is taken each step. */
  width_limit?: number;
  width_penalty?: number;
  /** At the box limit: reject the step (default) or hold the hinges there; recorded in the policy. */
  at_bound?: AtBound;
  /** Train inside a straight channel of this gap (L) instead of free space (~100x dearer per step). */
  channel?: number | null;
  seed?: number;
  ppo?: PpoConfig;
}

/** What a step that would take a hinge out of its box does. */
export type AtBound = 'reject' | 'hold';

/** One row of the learning curve (the paper's Fig. 2D-F). */
export interface CurveRow {
  iteration: number;
  env_steps: number;
  mean_reward: number;
  entropy: number;
  /** Lower level: mean centroid velocity along the robot's axis (the `forward_velocity` metric). */
  speed?: number;
  /** The trainer's other metrics by name (lower level: `pressure_difference`, `rotation_rate`,
   * `rejected`; higher level: `distance_to_target`, `reached`, `log_concentration`). */
  pressure_difference?: number;
  rotation_rate?: number;
  distance_to_target?: number;
  reached?: number;
  [metric: string]: number | undefined;
}

/** What both trainers share. */
declare class Trainer {
  protected constructor(raw: unknown);
  /** One PPO iteration; returns its learning-curve row. */
  iterate(): CurveRow;
  curve(): CurveRow[];
  iteration(): number;
  policyJson(): string;
  checkpointJson(): string;
  free(): void;
  [Symbol.dispose](): void;
}

/** The lower-level PPO trainer (primitive skills), one iteration at a time. */
export class LowTrainer extends Trainer {
  static create(config?: LowTrainOptions | { env: object; ppo: PpoConfig }): LowTrainer;
  static fromCheckpointJson(text: string): LowTrainer;
  config(): { env: { robot: Topology; hinges: number; skill: 'propel' | 'reorient'; lambda: number }; ppo: PpoConfig };
}

/** Short form of a higher-level training config. */
export interface HighTrainOptions {
  robot?: Topology;
  hinges?: number;
  /** Strength of a disturbing source at a right angle to the target (0: none). */
  disturbance?: number;
  flow?: BackgroundFlow;
  /** Control steps per decision (chain 5, ring 20). */
  interval?: number;
  source_distance?: number;
  success_radius?: number;
  reward_scale?: number;
  seed?: number;
  ppo?: PpoConfig;
}

/** The higher-level (chemotaxis) PPO trainer over the pretrained primitives, one iteration at a time. */
export class HighTrainer extends Trainer {
  /** Needs the robot's primitives loaded (`loadPretrained`, or use `HighTrainer.load`). */
  static create(config?: HighTrainOptions | { env: object; ppo: PpoConfig }): HighTrainer;
  static fromCheckpointJson(text: string): HighTrainer;
  /** `create` after loading the robot's pretrained primitives. */
  static load(config?: HighTrainOptions | { env: object; ppo: PpoConfig }): Promise<HighTrainer>;
  config(): { env: Required<Omit<HighTrainOptions, 'seed' | 'ppo'>> & { relocate: boolean }; ppo: PpoConfig };
}
