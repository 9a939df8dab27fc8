/**
 * The chemoswim SDK (`import … from 'chemoswim'`): regularized-Stokeslet microrobot swimmers and
 * their chemotaxis policies, compiled to WebAssembly.
 *
 * Units, everywhere in this package (the model's nondimensionalisation):
 * - **length**: L, the robot's contour length (L = 1);
 * - **time**: 1/Ω̂, the inverse of the maximum hinge rate (Ω̂ = 1); one control step is `dt = 0.2`
 *   time units by default;
 * - **speed**: L per time unit (Ω̂ L); **angle**: radians, counter-clockwise positive;
 *   **angular rate**: radians per time unit;
 * - **pressure**: μ Ω̂ (viscosity μ = 1);
 * - **concentration**: a point source of strength Q gives `C = Q / (4 π r)` with r in L; in the
 *   channel scenes C is relative to its value on the source patch (C = 1 there, 0 at the far end).
 *
 * Browsers, module workers and bundlers use this entry; Node resolves `chemoswim` to the Node
 * entry (`chemoswim (Node)`), whose {@link init} reads the `.wasm` from disk.
 *
 * @module chemoswim
 */

/** The robot: `"flagellar"` (an open chain of N + 1 links) or `"ameboid"` (a closed ring of N links). */
export type Topology = 'flagellar' | 'ameboid';

/**
 * Admissible box of the joint angles (Rust `chemoswim::robot::AngleBox`), with θ̂ = 2π/(N + 1) for
 * the chain and π/3 for the ring.
 */
export type AngleBox =
  /** `[-θ̂, θ̂]^N`: chain propulsion, and the ring's link deviations θ_i (its option). */
  | 'symmetric'
  /** `[-θ̂/2, θ̂]^N`: the chain turning. */
  | 'reorientation'
  /** `[-θ̂, θ̂/2]^N`, the mirror image of `"reorientation"` (where the chain's mirrored turns run). */
  | 'reorientationmirrored'
  /** Ring only: every hinge angle within θ̂ of the regular polygon's, `|θ_i − θ_{i−1}| ≤ θ̂` (the authors' reading of the paper's bound; the ring's default). */
  | 'hinges';

/**
 * Which angles of the ring its π/3 box bounds (Rust `chemoswim::RingBox`; docs/model.md section 2):
 * the ring's {@link AngleBox} `"symmetric"` or `"hinges"`.
 */
export type RingBox =
  /** The link deviations θ_i from the regular polygon (the option). */
  | 'link'
  /** The hinge angles β_i = 2π/N + θ_i − θ_{i−1} (the authors', the default); a policy trained so observes the hinge deviations. */
  | 'hinge';

/**
 * Where the force and quadrature points of the Stokes discretisation sit (Rust
 * `chemoswim::stokes::PointLayout`; docs/model.md section 3, "Point layouts").
 */
export type PointLayout =
  /** Points at the centres of equal sub-segments of every link; a quadrature point carries the traction of its own link's nearest force point (the default). */
  | 'centres'
  /** The authors' layout: points at arclengths `k l/n_f` and `k l/n_q` along the whole body (hinges and tips carry one point shared by their links), each quadrature point taking the traction of the nearest force point along the arclength. */
  | 'nodes';

/** How a robot's stroke meets the channel walls (Rust `chemoswim::dynamics::WallStroke`). */
export type WallStroke =
  /** The step is done in full or not at all (the paper's rigid joints; the default). */
  | 'rigid'
  /** The hinges slow to 1/2, 1/4 or 0 of their rates where the shape does not fit. */
  | 'compliant';

/** What a control step that would take a hinge out of its box does. */
export type AtBound =
  /** The whole step is replaced by the null action (the default). */
  | 'reject'
  /** Those hinges hold at their stops and the others go on. */
  | 'hold';

/** Stable names of the scene presets (one per paper movie, and Fig. 3B), in movie order; as {@link presets} lists them. */
export type PresetName =
  | 'flagellar-propulsion'
  | 'flagellar-reorientation'
  | 'ameboid-propulsion'
  | 'flagellar-static'
  | 'ameboid-static'
  | 'flagellar-disturbed'
  | 'flagellar-circle'
  | 'ameboid-figure-eight'
  | 'flagellar-vortex-weak'
  | 'flagellar-vortex-strong'
  | 'ameboid-vortex-weak'
  | 'ameboid-vortex-strong'
  | 'flagellar-channel'
  | 'ameboid-channel';

/**
 * The paper figure each preset reproduces: Movies `"S1"` to `"S13"`, and `"Fig. 3B"` (the
 * disturbing source, `flagellar-disturbed`, which has no movie).
 */
export type MovieId =
  | 'S1' | 'S2' | 'S3' | 'S4' | 'S5' | 'S6' | 'S7' | 'S8' | 'S9' | 'S10' | 'S11' | 'S12' | 'S13'
  | 'Fig. 3B';

/** A scene by preset name (`"flagellar-static"`) or by movie id (`"S4"`). */
export type SceneName = PresetName | MovieId;

/** Lower-level policies shipped with the package (they act on the joint angles). */
export type LowPolicyName =
  | 'flagellar9-propel'
  | 'flagellar9-reorient'
  | 'ameboid20-propel'
  | 'flagellar4-propel'
  | 'flagellar4-reorient';

/** Higher-level (chemotaxis) policies shipped with the package, one per training scenario. */
export type ChemotaxisPolicyName =
  | 'flagellar9-chemotaxis'
  | 'ameboid20-chemotaxis'
  | 'flagellar9-static'
  | 'flagellar9-vortex'
  | 'flagellar9-channel';

/** Every shipped pretrained policy (`pkg/policies/<name>.js`). */
export type PretrainedName = LowPolicyName | ChemotaxisPolicyName;

/**
 * A primitive of the shipped libraries: the chain's `"F"` (forward), `"LF"`, `"LB"`, `"B"`
 * (backward), `"RB"`, `"RF"` (left/right, forward/backward), or the ring's polarity `"1"` .. `"N"`.
 */
export type PrimitiveName = 'F' | 'LF' | 'LB' | 'B' | 'RB' | 'RF' | `${number}`;

/** How a point source moves. */
export type SourcePath =
  /** Fixed at its `position`. */
  | 'static'
  | {
      /** Counter-clockwise on a circle, starting at angle 0. */
      circle: CirclePath;
    }
  | {
      /** The paper's figure-eight `r(t) = center + size (sin w t, sin w t cos w t)` with `w = speed / size`. */
      figure_eight: FigureEightPath;
    };

/** A circular source path. */
export interface CirclePath {
  /** Centre of the circle (L). */
  center: [number, number];
  /** Radius (L). */
  radius: number;
  /** Speed along the path `U_s` (L per time unit). */
  speed: number;
}

/** A figure-eight source path. */
export interface FigureEightPath {
  /** Centre (L). */
  center: [number, number];
  /** Half-width `a` (L). */
  size: number;
  /** Speed parameter `a w` (L per time unit): the angular frequency is `w = speed / size`. */
  speed: number;
}

/** A point source of concentration `C = Q / (4 π r)`; the first source of a scene is the target. */
export interface PointSource {
  /** Position at time 0 (L); a static source stays there. */
  position: [number, number];
  /** Strength Q (concentration × L). */
  strength: number;
  /** How it moves (default `"static"`). */
  path?: SourcePath;
}

/** Cellular vortices `u = U_v sin(πx/a) cos(πy/a)`, `v = -U_v cos(πx/a) sin(πy/a)`. */
export interface CellularVortex {
  /** Vortex strength `U_v` (L per time unit). */
  strength: number;
  /** Cell size `a` (L; the paper uses 1). */
  cell: number;
}

/** The background flow: `"none"` (quiescent fluid) or cellular vortices. */
export type BackgroundFlow =
  | 'none'
  | {
      /** Cellular vortices. */
      cellular_vortex: CellularVortex;
    };

/**
 * What drives the robot's hinges (Rust `chemoswim::sim::DriverConfig`); exactly one variant.
 * Drivers naming a shipped policy need its weights loaded ({@link loadPretrained},
 * {@link withPretrained}, or {@link Simulation.load}).
 */
export type DriverConfig =
  /** No actuation: the robot only drifts with the background flow. */
  | 'idle'
  | {
      /** A held manual action, one entry per hinge in [-1, 1] (hinge rate = action × Ω̂). */
      action: number[];
    }
  | {
      /** A prescribed travelling wave (flagellar robot only), tracked with held actions. */
      gait: 'sine' | 'triangle';
    }
  | {
      /** A primitive of this robot's shipped library. */
      primitive: PrimitiveName;
    }
  | {
      /** A shipped lower-level policy, acting on the joint angles. */
      policy: LowPolicyName;
    }
  | {
      /** An imported lower-level policy: the parsed JSON of a {@link LowTrainer}'s `policyJson()` or of `chemoswim train low`. It runs in the box it was trained in (a ring policy's `meta.ring_box`; a chain policy trained with `--box-scale` in its scaled box). */
      policy_json: object;
    }
  | {
      /** Chemotaxis over the shipped primitives: `"coarse"` (the random coarse pick alone) or a shipped higher-level policy. */
      chemotaxis: 'coarse' | ChemotaxisPolicyName;
    }
  | {
      /** Chemotaxis with an imported higher-level policy (the parsed JSON of a {@link HighTrainer}'s `policyJson()`). */
      chemotaxis_json: object;
    };

/** The regularized-Stokeslet discretisation (defaults: ε = 0.0025 L; chain N=9 4/40, ring N=20 2/20). */
export interface Discretization {
  /** Force points (unknown tractions) per link, at least 1. */
  force_points_per_link: number;
  /** Quadrature points per link, a positive multiple of `force_points_per_link`. */
  quadrature_points_per_link: number;
  /** Regularisation blob size ε (L), > 0. */
  epsilon: number;
  /** Point layout (default `"centres"`, which {@link Simulation.config} does not write out; `"nodes"` is the authors'). */
  layout?: PointLayout;
}

/** A scene (snake_case fields, as the Rust `chemoswim::sim::SceneConfig`); unknown fields are errors. */
export interface SceneConfig {
  /** The robot. */
  robot: Topology;
  /** Number of hinges N (chain 2-200, ring 3-200). */
  hinges: number;
  /** Admissible box of the joint angles (not written out when not given: the chain's `"symmetric"`; the ring runs in the box its learned driver was trained in, else in `"hinges"`). Given, the robot runs in it whatever its driver was trained in. */
  angle_box?: AngleBox;
  /** Initial centroid (L; default the origin). */
  start?: [number, number];
  /** Initial heading, the mean link orientation (rad; default 0). */
  heading?: number;
  /** Chemical sources; the first is the target (default none). */
  sources?: PointSource[];
  /** Background flow (default `"none"`). */
  flow?: BackgroundFlow;
  /** What drives the hinges (default `"idle"`). */
  driver?: DriverConfig;
  /** The target counts as reached within this distance of the centroid (L; default 0.25). */
  success_radius?: number;
  /** Stokes discretisation; `null` or absent: the defaults for this robot. */
  discretization?: Discretization | null;
  /** Control step: time the action is held (time units; default 0.2). */
  dt?: number;
  /**
   * The constricted channel of Fig. 6 with this gap d (L): no-slip walls, the grid concentration and
   * the target on the source patch; `start`, `sources` and `success_radius` then come from the channel.
   */
  constriction?: number | null;
  /** @deprecated The old name of `constriction`, still read (give one of the two); `config()` reports `constriction`. */
  channel_gap?: number | null;
  /** How the stroke meets the channel walls (default `"rigid"`). */
  wall_stroke?: WallStroke;
  /** Seed of the scene's random choices (the chemotaxis navigator's), a non-negative integer below 2^32; absent: drawn from the platform's entropy and reported by `config()`, so the run can be replayed. */
  seed?: number | null;
}

/** A scene config as the simulation reports it: every field present (`constriction` only in the constricted channel). */
export type ResolvedSceneConfig = Required<Omit<SceneConfig, 'constriction' | 'channel_gap'>> & Pick<SceneConfig, 'constriction'>;

/**
 * Overrides for {@link Simulation.fromPreset}, deep-merged into the preset's config: objects merge
 * key by key, anything else (arrays, strings, numbers) replaces.
 */
export interface SceneOverrides extends Partial<Omit<SceneConfig, 'discretization'>> {
  /** Discretisation fields to change (the others keep the preset's, or the defaults'). */
  discretization?: Partial<Discretization> | null;
}

/** A named scene preset (one per paper movie). */
export interface ScenePreset {
  /** Stable identifier (the CLI's, the SDK's and the demo's). */
  name: PresetName;
  /** Short human title. */
  title: string;
  /** The paper figure it reproduces. */
  movie: MovieId;
  /** What the scene shows and what drives the robot. */
  description: string;
  /** The scene. */
  config: ResolvedSceneConfig;
}

/** Live figures of a simulation. */
export interface Metrics {
  /** Simulated time (time units; `dt` per control step). */
  time: number;
  /** Centroid, the mean of the link midpoints (L). */
  centroid: [number, number];
  /** Heading, the mean link orientation (rad). */
  heading: number;
  /** Centroid speed over the last 50 control steps: net displacement / elapsed time (L per time unit). */
  speed: number;
  /** Distance from the centroid to the target, the first source (L); `null` without sources. */
  distance_to_target: number | null;
  /** Whether the centroid has ever come within `success_radius` of the target. */
  success: boolean;
  /** Control steps taken. */
  steps: number;
  /** Control steps whose action was inadmissible and replaced by the null action. */
  rejected_steps: number;
}

/** Input of {@link probe}: one instantaneous Stokes solve, the body placed with node X_0 at the origin and ψ_0 = 0. */
export interface ProbeInput {
  /** The robot. */
  robot: Topology;
  /** Number of hinges N. */
  hinges: number;
  /** Joint angles (rad): chain θ_1..θ_N, ring θ_0..θ_{N-1} (deviations from the regular polygon). */
  angles: number[];
  /** Hinge rates (rad per time unit), used as given (ring: already projected). */
  rates: number[];
  /** Stokes discretisation; `null` or absent: the defaults. */
  discretization?: Discretization | null;
  /** Background flow: cellular vortices (`cell` defaults to 1 L) or `null`. */
  background?: {
    /** Cellular vortices. */
    cellular_vortex: Pick<CellularVortex, 'strength'> & Partial<Pick<CellularVortex, 'cell'>>;
  } | null;
}

/** Result of {@link probe}. */
export interface ProbeOutput {
  /** Velocity of the centroid, the mean of the link midpoints (L per time unit). */
  velocity: [number, number];
  /** Rate of the mean link orientation (rad per time unit). */
  rotation_rate: number;
  /** Pressure at every node (μ Ω̂): chain X_0..X_{N+1}, ring X_0..X_{N-1}. */
  pressure_at_nodes: number[];
  /** Node positions (L). */
  nodes: [number, number][];
}

/** Everything a renderer needs after a step ({@link Simulation.frame}). */
export interface Frame {
  /** Node positions, flat `x0, y0, x1, y1, …` (L). */
  nodes: Float64Array;
  /** Concentration at every node now (model concentration units). */
  concentrations: Float64Array;
  /** Pressure at every node, averaged over the last control step (μ Ω̂). */
  pressures: Float64Array;
  /** Sources now, flat `x, y, strength` per source (L, L, Q). */
  sources: Float64Array;
  /** Live figures. */
  metrics: Metrics;
}

/**
 * Thrown after the WebAssembly instance trapped (a panic, i.e. a bug): every later call throws it
 * again, and the instance must be replaced (the worker client does so itself). The worker client
 * (`chemoswim/worker`) rejects with the same class.
 */
export class ChemoswimCrash extends Error {
  /** Always `"ChemoswimCrash"`. */
  name: 'ChemoswimCrash';
  /** @param message The panic message (or what is known of the trap). */
  constructor(message: string);
}

/**
 * A WebAssembly module to run instead of the one inlined in the package: the URL of a
 * `chemoswim_bg.wasm` (fetched; relative to the page), its bytes, or a compiled module. Anything
 * else is rejected at run time with a `TypeError` (TypeScript cannot: its `WebAssembly.Module` is
 * an empty interface, which every value matches).
 */
export type WasmSource = string | URL | BufferSource | WebAssembly.Module;

/**
 * What {@link init} accepts: a {@link WasmSource}, or a `Response` of the `.wasm` (e.g.
 * `fetch(url)`'s, compiled as it streams in).
 */
export type InitInput = WasmSource | Response;

/**
 * Where the shipped pretrained policies come from (the `.wasm` leaves their weights out): the base
 * URL of a folder holding `<name>.json` for each {@link PretrainedName} (fetched as
 * `<base>/<name>.json`, relative to the page; e.g. `dist/chemoswim/pkg/policies/` of `npm run dist`),
 * or a loader returning the policy's JSON text (`assets/policies/<name>.json`). Without it the
 * policies are the package's own modules `pkg/policies/<name>.js`, imported on first use. In Node,
 * whose `fetch` cannot read `file:` URLs, pass a loader for files on disk.
 */
export type PolicySource = string | URL | ((name: PretrainedName) => string | Promise<string>);

/** Options of {@link init}. */
export interface InitOptions {
  /**
   * Where {@link loadPretrained} (and {@link Simulation.load}, {@link withPretrained}) get the
   * shipped policies. Given on a later call, it replaces the earlier source for the policies not
   * yet loaded.
   */
  policies?: PolicySource;
}

/**
 * Loads the WebAssembly module, once: later calls return the same promise (their `input` is
 * ignored); every other call needs it done. Without `input` it is the `.wasm` inlined in the
 * package (`pkg/chemoswim_bg_inline.js`, imported on first use): no URL to resolve, so it works
 * from any bundler chunk, dev server or origin. A page whose Content-Security-Policy restricts
 * scripts needs `'wasm-unsafe-eval'`. If it fails (an HTTP error, not a WebAssembly module) the
 * promise rejects with an `Error` naming the URL and the cause, and `init` can be called again.
 * @param input The module to run instead of the inlined one, or a promise of its `Response`,
 * bytes or compiled module.
 * @param options Where the pretrained policies come from.
 */
export function init(input?: InitInput | Promise<Response | BufferSource | WebAssembly.Module>, options?: InitOptions): Promise<void>;

/** The message of the panic that killed the instance, or `null` while it is alive. */
export function crashed(): string | null;

/** The crate version, e.g. `"0.1.0"`. */
export function version(): string;

/** All scene presets, in movie order. */
export function presets(): ScenePreset[];

/**
 * The config of a preset.
 * @param name A preset name or a movie id (`"S4"`).
 */
export function preset(name: SceneName): ResolvedSceneConfig;

/**
 * One instantaneous Stokes solve, as `chemoswim probe`.
 * @param input The request, as an object or as its JSON text.
 */
export function probe(input: string | ProbeInput): ProbeOutput;

/**
 * Runs control steps of the native benchmark's scene (`chemoswim bench`: default discretisation,
 * the same travelling-wave actions); time it yourself.
 * @param robot The robot.
 * @param hinges Number of hinges N.
 * @param steps Control steps to run.
 * @returns The number of Stokes solves done.
 */
export function benchSteps(robot: Topology, hinges: number, steps: number): number;

/** Whether this build has the in-browser trainers ({@link LowTrainer}, {@link HighTrainer}). */
export function hasTraining(): boolean;

/** Names of the shipped pretrained policies. */
export function pretrainedNames(): PretrainedName[];

/**
 * Whether the weights of a shipped policy are loaded into the instance.
 * @param name The policy.
 */
export function isPretrainedLoaded(name: PretrainedName): boolean;

/**
 * Hands the instance a shipped policy's JSON text yourself (e.g. fetched from your own server).
 * @param name The policy.
 * @param json Its JSON text (`assets/policies/<name>.json`).
 */
export function registerPretrained(name: PretrainedName, json: string): void;

/**
 * Loads shipped policies into the instance, each once, from where {@link init}'s
 * `options.policies` says (default: the package's module `pkg/policies/<name>.js`, imported on first
 * use). The Node entry's `init()` loads them all. Rejects with an `Error` naming the policy if it
 * is not shipped or cannot be fetched.
 * @param names One policy or a list; all shipped policies without an argument.
 */
export function loadPretrained(names?: PretrainedName | PretrainedName[]): Promise<void>;

/**
 * Runs a synchronous SDK call, loading the shipped policies it turns out to need first.
 * @param fn The call, e.g. `() => Simulation.fromPreset('S4')`.
 * @returns Its result.
 */
export function withPretrained<T>(fn: () => T): Promise<T>;
/** Most control steps of one `Simulation.step(n)` or `benchSteps` call (10000); the worker chunks longer runs. */
export const MAX_STEPS_PER_CALL: number;
/** Most points along one side of a sampled grid (`nx`, `ny`: 1024). */
export const MAX_GRID_SIDE: number;

/** Test hook: makes the instance panic (it throws {@link ChemoswimCrash}; the instance is dead afterwards). */
export function __panicForTest(): never;

/**
 * A running scene: a robot, what drives it, the fields and the walls. Methods that change the
 * scene return `this`, so calls chain. Call {@link Simulation.free} when done (or declare it with
 * `using`).
 */
export class Simulation {
  private constructor(raw: unknown);
  /**
   * A simulation of a preset (synchronous: the policies it needs must be loaded; see {@link Simulation.load}).
   * @param name A preset name or a movie id.
   * @param overrides Deep-merged into the preset's config.
   */
  static fromPreset(name: SceneName, overrides?: SceneOverrides | null): Simulation;
  /**
   * A simulation of a full scene config (as {@link preset} or {@link Simulation.config} return it).
   * @param config The scene.
   */
  static fromConfig(config: SceneConfig): Simulation;
  /**
   * {@link Simulation.fromPreset} after loading the pretrained policies the scene needs.
   * @param name A preset name or a movie id.
   * @param overrides Deep-merged into the preset's config.
   */
  static load(name: SceneName, overrides?: SceneOverrides | null): Promise<Simulation>;
  /** The scene config, with the parameters changed live since. */
  config(): ResolvedSceneConfig;
  /**
   * Advances control steps under the current driver (each `dt` time units).
   * @param n Control steps: an integer in [1, {@link MAX_STEPS_PER_CALL}] (default 1); RangeError otherwise.
   */
  step(n?: number): this;
  /**
   * Switches to a held manual action.
   * @param action One entry per hinge in [-1, 1] (hinge rate = action × Ω̂).
   */
  setAction(action: Float64Array | ArrayLike<number>): this;
  /**
   * Replaces what drives the hinges.
   * @param driver The new driver.
   */
  setDriver(driver: DriverConfig): this;
  /** Node positions, flat `x0, y0, x1, y1, …` (L): chain N + 2 nodes from the rear tip, ring N. */
  nodes(): Float64Array;
  /** Pressure at every node, averaged over the last control step (μ Ω̂). */
  pressures(): Float64Array;
  /** Concentration at every node now (model concentration units). */
  concentrations(): Float64Array;
  /** Live figures. */
  metrics(): Metrics;
  /** Sources now, flat `x, y, strength` per source (L, L, Q). */
  sources(): Float64Array;
  /**
   * Moves a source (a moving source's path is shifted so that it passes through the point now) and
   * sets its strength.
   * @param index Which source (0: the target).
   * @param x New position, x (L).
   * @param y New position, y (L).
   * @param strength New strength Q.
   */
  setSource(index: number, x: number, y: number, strength: number): this;
  /**
   * Sets a live parameter: `"qd"` the strength Q_d of the disturbing (second) source, `"uv"` the
   * vortex strength U_v (L per time unit), `"us"` the target's path speed U_s (L per time unit),
   * `"gap"` the channel's gap d (L; rebuilds the channel).
   * @param name The parameter.
   * @param value Its new value.
   */
  setParam(name: 'qd' | 'uv' | 'us' | 'gap', value: number): this;
  /**
   * The concentration on a grid of `nx × ny` points spanning `[x0, x1] × [y0, y1]` (corners
   * included), row-major from `y0` (model concentration units). Coordinates in L; nx × ny ≤ 4 194 304.
   * @param x0 Left edge (L).
   * @param y0 Bottom edge (L).
   * @param x1 Right edge (L).
   * @param y1 Top edge (L).
   * @param nx Points across.
   * @param ny Points up.
   */
  sampleConcentration(x0: number, y0: number, x1: number, y1: number, nx: number, ny: number): Float64Array;
  /**
   * The background flow's vorticity `∂v/∂x − ∂u/∂y` on a grid, as {@link Simulation.sampleConcentration}
   * (1 per time unit).
   * @param x0 Left edge (L).
   * @param y0 Bottom edge (L).
   * @param x1 Right edge (L).
   * @param y1 Top edge (L).
   * @param nx Points across.
   * @param ny Points up.
   */
  sampleVorticity(x0: number, y0: number, x1: number, y1: number, nx: number, ny: number): Float64Array;
  /** Wall polylines to draw, `[[[x, y], …], …]` (L): empty in free space; the channel's top wall, then its bumped bottom. */
  walls(): [number, number][][];
  /** Everything a renderer needs after a step. */
  frame(): Frame;
  /** Releases the WebAssembly memory; any later call throws. */
  free(): void;
  /** {@link Simulation.free}, for `using`. */
  [Symbol.dispose](): void;
}

/** PPO settings (Rust `chemoswim::rl::ppo::PpoConfig`); every field optional, defaults per trainer. */
export interface PpoConfig {
  /** Seed for initialisation, per-environment action noise and minibatch shuffling (non-negative integer). */
  seed?: number;
  /** Environments stepped per iteration (lower level default 8, higher 8). */
  num_envs?: number;
  /** Rollout length per environment per iteration, in environment steps (lower 128, higher 64). */
  steps_per_env?: number;
  /** Hidden layer widths of actor and critic (default `[64, 64]`). */
  hidden?: number[];
  /** Adam learning rate, constant (default 3e-4). */
  learning_rate?: number;
  /** Discount factor per environment step, in [0, 1] (lower 0.99, higher 0.95). */
  gamma?: number;
  /** GAE λ, in [0, 1] (default 0.95). */
  gae_lambda?: number;
  /** PPO ratio clip ε, also the value clip (default 0.2). */
  clip_coef?: number;
  /** Value-loss coefficient (default 0.5). */
  vf_coef?: number;
  /** Use the clipped value loss (default true). */
  clip_vloss?: boolean;
  /** Entropy bonus coefficient (lower 0, higher 0.01). */
  ent_coef?: number;
  /** Passes over the rollout per iteration (default 5). */
  update_epochs?: number;
  /** Minibatch size in samples; the last of an epoch may be smaller (lower 256, higher 128). */
  minibatch_size?: number;
  /** Global gradient-norm clip, 0 disables (default 0.5). */
  max_grad_norm?: number;
  /** Normalise advantages per minibatch (default true). */
  norm_adv?: boolean;
  /** Running observation normalisation (default true; the ring's lower level: false). */
  obs_norm?: boolean;
  /** Clip of the normalised observations (default 10). */
  obs_clip?: number;
  /** Initial log standard deviation of the Gaussian policy (lower level: chain -0.5, ring -1.6; higher level 0). */
  init_log_std?: number;
  /** Rewards are multiplied by this before GAE; the curve reports raw rewards (default 1). */
  reward_scale?: number;
  /** Subtract a running average reward in GAE (default true for both trainers). */
  reward_centering?: boolean;
  /** Step size of the running average-reward estimate per iteration, in [0, 1] (default 0.1). */
  reward_centering_rate?: number;
  /** Collect rollouts on threads (native only; the WebAssembly build runs them in turn, with identical results). */
  parallel?: boolean;
}

/** The skill a lower-level policy learns: swim forward, or turn (the chain in the reorientation box). */
export type Skill = 'propel' | 'reorient';

/** The lower-level environment (Rust `chemoswim::env::low::LowEnvConfig`). */
export interface LowEnvConfig {
  /** The robot. */
  robot: Topology;
  /** Number of hinges N. */
  hinges: number;
  /** The skill. */
  skill: Skill;
  /** Reward scale λ: the reward per step is λ (p_front − p_rear), pressures in μ Ω̂ (default 10). */
  lambda: number;
  /** Reward taken per rejected or stalled step (default: chain 0, ring 1). */
  rejection_penalty?: number;
  /** Width across the direction of motion above which `width_penalty` applies (L; default 0). */
  width_limit?: number;
  /** Reward taken per L of width above `width_limit`, every step (0, the default, turns it off). */
  width_penalty?: number;
  /** At the box limit: reject the step (default) or hold those hinges; the policy records it. */
  at_bound?: AtBound;
  /** Train inside a straight channel of this width (L) instead of free space (every step then solves the walls, ~25× dearer); `null`: free space. */
  straight_channel?: number | null;
  /** @deprecated The old name of `straight_channel`, still read (give one of the two); `config()` reports `straight_channel`. */
  channel?: number | null;
  /** Point layout of the Stokes discretisation (default `"centres"`, not written out); recorded in the policy's `meta` when `"nodes"`. */
  layout?: PointLayout;
  /** The ring's admissible box (ameboid only; default `"hinge"`, the authors', not written out): under `"hinge"` the ring observes its hinge deviations, under `"link"` its link deviations; a ring policy records its box in its `meta`. The chain refuses it. */
  ring_box?: RingBox;
  /** Force points per link of the Stokes discretisation, an integer >= 1 (default: the robot's, 4 chain, 2 ring; alone, with its default quadrature); with `quadrature_points_per_link: 8` and `layout: "nodes"`, the authors' 4/8. Recorded in the policy's `meta` when given. */
  force_points_per_link?: number | null;
  /** Quadrature points per link, a positive multiple of the force points (default: the smallest with a spacing of at most ε). */
  quadrature_points_per_link?: number | null;
  /** Reward taken every step per boxed angle near its stop, rising quadratically from 0 at `stop_margin` of the bound to this at the stop (default 1 for the ring, 0 for the chain; 0 is not written out); the barrier that lets the ring learn in the hinge box. */
  stop_penalty?: number;
  /** The fraction of each bound, in [0, 1), from which `stop_penalty` starts (default 0.75, not written out). */
  stop_margin?: number;
  /** Reward taken every step per rad/time of the body's rotation rate (default 0: none, not written out); the shipped ring was fine-tuned with it to swim straight (docs/training.md). */
  rotation_penalty?: number;
}

/** Which training presets a short-form config starts from (docs/training.md, "In the browser"). */
export type TrainBudget = 'browser' | 'cli';

/**
 * Short form of a lower-level training config (defaults: flagellar, 9 hinges, `"propel"`, a drawn seed,
 * the other environment keys as {@link LowEnvConfig}'s). `ppo` is deep-merged into the trainer's
 * PPO defaults (those of `budget`), e.g. `{ num_envs: 2 }`.
 */
export interface LowTrainOptions extends Partial<LowEnvConfig> {
  /** Seed of the run (non-negative integer below 2^32; default: drawn from the platform's entropy and reported in `config().ppo.seed`, so the run can be replayed). */
  seed?: number;
  /** The presets: `"browser"` (default: 4 environments × 64 steps, the chain holding at its limits: learns within minutes in a page) or `"cli"` (the native CLI's defaults). */
  budget?: TrainBudget;
  /** PPO settings to change. */
  ppo?: PpoConfig;
}

/** A full lower-level training config, as {@link LowTrainer.config} returns it. */
export interface LowTrainConfig {
  /** The environment. */
  env: LowEnvConfig;
  /** PPO settings (the seed included). */
  ppo: PpoConfig;
}

/** The higher-level environment (Rust `chemoswim::env::high::HighEnvConfig`). */
export interface HighEnvConfig {
  /** The robot. */
  robot: Topology;
  /** Number of hinges N. */
  hinges: number;
  /** Control steps per higher-level decision T (default: chain 5, ring 20). */
  interval: number;
  /** Distance at which a relocated target is placed (L; default 4). */
  source_distance: number;
  /** Strength of a disturbing source placed at a right angle to the target, relative to its Q (0, the default: none). */
  disturbance: number;
  /** Background flow during training (default `"none"`). */
  flow: BackgroundFlow;
  /** The target counts as reached within this distance of the centroid (L; default 0.25). */
  success_radius: number;
  /** Reward = this × the rise of the log of the node-averaged concentration over a decision (default 100). */
  reward_scale: number;
  /** Move the sources once the target is reached (default true; off for evaluation trials). */
  relocate?: boolean;
  /** Train in the constricted channel of Fig. 6 with this gap d (L); absent: free space (full form only). */
  constriction?: number;
  /** @deprecated The old name of `constriction`, still read (give one of the two). */
  channel?: number;
  /** How the stroke meets the channel walls (default `"rigid"`). */
  wall_stroke?: WallStroke;
  /** The learned policies the primitives derive from (chain `[propel, reorient]`, ring `[propel]`); absent: the shipped ones. */
  primitives?: LowPolicyName[];
  /** Point layout of the Stokes discretisation (default `"centres"`, not written out); primitives trained in either layout run in this one. */
  layout?: PointLayout;
  /** The ring's admissible box its primitives run in (ameboid only; absent: the box their policy was trained in); what they observe stays as trained. */
  ring_box?: RingBox;
  /** Force points per link of the Stokes discretisation, an integer >= 1 (absent: the robot's, 4 chain, 2 ring); with `quadrature_points_per_link: 8` and `layout: "nodes"`, the authors' 4/8. */
  force_points_per_link?: number | null;
  /** Quadrature points per link, a positive multiple of the force points (absent: the smallest with a spacing of at most ε). */
  quadrature_points_per_link?: number | null;
}

/**
 * Short form of a higher-level training config (defaults: flagellar, 9 hinges, no disturbance, no
 * flow, a drawn seed, the other environment keys as {@link HighEnvConfig}'s); `ppo` is deep-merged into
 * the trainer's PPO defaults. The constriction and custom primitives take the full form.
 */
export interface HighTrainOptions extends Partial<Omit<HighEnvConfig, 'constriction' | 'channel' | 'wall_stroke' | 'primitives'>> {
  /** Seed of the run (non-negative integer below 2^32; default: drawn from the platform's entropy and reported in `config().ppo.seed`). */
  seed?: number;
  /** The presets: `"browser"` (default: 4 × 32 decisions, learning rate 1e-3) or `"cli"` (the native CLI's defaults). */
  budget?: TrainBudget;
  /** PPO settings to change. */
  ppo?: PpoConfig;
}

/** A full higher-level training config, as {@link HighTrainer.config} returns it. */
export interface HighTrainConfig {
  /** The environment. */
  env: HighEnvConfig;
  /** PPO settings (the seed included). */
  ppo: PpoConfig;
}

/**
 * One row of a learning curve (the paper's Fig. 2D-F): the iteration's means over its rollout.
 * A lower-level row has the fields of {@link LowCurveRow}, a higher-level one those of {@link HighCurveRow}.
 */
export interface CurveRow {
  /** Iteration, from 1. */
  iteration: number;
  /** Environment steps so far (lower level: control steps; higher level: decisions). */
  env_steps: number;
  /** Mean raw reward per environment step. */
  mean_reward: number;
  /** Mean policy entropy (nats). */
  entropy: number;
  /** Lower level: the mean centroid velocity along the direction of motion, as `forward_velocity` (L per time unit). */
  speed?: number;
  /** Lower level: the mean centroid velocity along the direction of motion (L per time unit). */
  forward_velocity?: number;
  /** Lower level: mean front-minus-rear pressure (μ Ω̂). */
  pressure_difference?: number;
  /** Lower level: mean rate of the heading (rad per time unit). */
  rotation_rate?: number;
  /** Lower level: fraction of steps rejected (0-1). */
  rejected?: number;
  /** Lower level: mean width across the direction of motion (L). */
  width?: number;
  /** Lower level: mean number of hinges held at their stops per step (`at_bound: "hold"`). */
  held?: number;
  /** Lower level: fraction of steps that stalled against channel walls (0-1). */
  stalled?: number;
  /** Higher level: mean distance from the centroid to the target after a decision (L). */
  distance_to_target?: number;
  /** Higher level: fraction of decisions after which the target was reached (0-1). */
  reached?: number;
  /** Higher level: mean natural log of the node-averaged concentration after a decision. */
  log_concentration?: number;
}

/** A lower-level learning-curve row: {@link CurveRow} with its lower-level fields present. */
export type LowCurveRow = CurveRow & Required<Pick<CurveRow,
  'speed' | 'forward_velocity' | 'pressure_difference' | 'rotation_rate' | 'rejected' | 'width' | 'held' | 'stalled'>>;

/** A higher-level learning-curve row: {@link CurveRow} with its higher-level fields present. */
export type HighCurveRow = CurveRow & Required<Pick<CurveRow, 'distance_to_target' | 'reached' | 'log_concentration'>>;

/** What both PPO trainers do (type only: {@link LowTrainer} and {@link HighTrainer} are the classes). */
export interface Trainer<Row extends CurveRow, Config> {
  /** One PPO iteration (a rollout and its updates); returns its learning-curve row. */
  iterate(): Row;
  /** The learning curve so far, one row per iteration. */
  curve(): Row[];
  /** Iterations completed. */
  iteration(): number;
  /** The full configuration. */
  config(): Config;
  /** The deployable policy as JSON text (a driver: `{ policy_json: JSON.parse(text) }` or `{ chemotaxis_json: … }`). */
  policyJson(): string;
  /** A resumable checkpoint as JSON text (resume with `fromCheckpointJson`). */
  checkpointJson(): string;
  /** Releases the WebAssembly memory; any later call throws. */
  free(): void;
  /** `free()`, for `using`. */
  [Symbol.dispose](): void;
}

/** The lower-level PPO trainer (a primitive skill from the pressure reward), one iteration at a time. */
export interface LowTrainer extends Trainer<LowCurveRow, LowTrainConfig> {}
/** The lower-level PPO trainer (a primitive skill from the pressure reward), one iteration at a time. */
export class LowTrainer {
  private constructor(raw: unknown);
  /**
   * Starts a run.
   * @param config The short form, or a full config `{ env, ppo }`.
   */
  static create(config?: LowTrainOptions | LowTrainConfig): LowTrainer;
  /**
   * Resumes a run.
   * @param text The JSON of {@link Trainer.checkpointJson}.
   */
  static fromCheckpointJson(text: string): LowTrainer;
}

/** The higher-level (chemotaxis) PPO trainer over the pretrained primitives, one iteration at a time. */
export interface HighTrainer extends Trainer<HighCurveRow, HighTrainConfig> {}
/** The higher-level (chemotaxis) PPO trainer over the pretrained primitives, one iteration at a time. */
export class HighTrainer {
  private constructor(raw: unknown);
  /**
   * Starts a run; needs the robot's primitives loaded ({@link loadPretrained}, or use {@link HighTrainer.load}).
   * @param config The short form, or a full config `{ env, ppo }`.
   */
  static create(config?: HighTrainOptions | HighTrainConfig): HighTrainer;
  /**
   * Resumes a run.
   * @param text The JSON of {@link Trainer.checkpointJson}.
   */
  static fromCheckpointJson(text: string): HighTrainer;
  /**
   * {@link HighTrainer.create} after loading the robot's pretrained primitives.
   * @param config The short form, or a full config `{ env, ppo }`.
   */
  static load(config?: HighTrainOptions | HighTrainConfig): Promise<HighTrainer>;
}
