/**
 * The worker runtime's main-thread client (`import { createClient } from 'chemoswim/worker'`): a
 * module worker owns the WebAssembly instance and steps the scene; the page gets promises for
 * requests and events for frames, so it stays at 60 fps however fast the simulation runs.
 *
 * If the worker dies (a wasm panic, an uncaught error, a failed load) every pending promise is
 * rejected with a {@link ChemoswimCrash}, a `crash` event is dispatched, a new worker is started
 * and the last scene is reloaded with the same driver, parameters, view and run state (`restart`
 * event when done). Units as in the SDK (`chemoswim`): lengths in L, time in 1/Ω̂.
 *
 * @module chemoswim/worker
 */
import type {
  CurveRow,
  DriverConfig,
  Frame,
  HighTrainConfig,
  HighTrainOptions,
  LowTrainConfig,
  LowTrainOptions,
  Metrics,
  ResolvedSceneConfig,
  SceneConfig,
  SceneName,
  SceneOverrides,
  ScenePreset,
  Topology,
} from './index.js';
import { ChemoswimCrash } from './index.js';

export { ChemoswimCrash };

/** A field sampled on a grid of `nx × ny` points spanning `[x0, x1] × [y0, y1]` (corners included). */
export interface FieldGrid {
  /** Left edge (L). */
  x0: number;
  /** Bottom edge (L). */
  y0: number;
  /** Right edge (L). */
  x1: number;
  /** Top edge (L). */
  y1: number;
  /** Points across. */
  nx: number;
  /** Points up. */
  ny: number;
  /** The values, row-major from `y0` (concentration: model units; vorticity: 1 per time unit). */
  data: Float32Array;
}

/** A frame posted by the worker (its typed arrays are transferred, not copied). */
export interface WorkerFrame extends Frame {
  /** The concentration on the grid of the last {@link Client.setView}, if it asked for it. */
  concentration?: FieldGrid;
  /** The background vorticity on that grid, if it asked for it. */
  vorticity?: FieldGrid;
  /** Whether the worker is running the scene (between `run()` and `pause()`). */
  running: boolean;
  /** When the worker posted it: `performance.now()` of the worker's clock (ms). */
  sent: number;
}

/** The grid the worker samples the fields on with every frame (coordinates in L). */
export interface ViewSpec {
  /** Left edge (L). */
  x0: number;
  /** Bottom edge (L). */
  y0: number;
  /** Right edge (L). */
  x1: number;
  /** Top edge (L). */
  y1: number;
  /** Points across. */
  nx: number;
  /** Points up. */
  ny: number;
  /** Sample the concentration (default no). */
  concentration?: boolean;
  /** Sample the background vorticity (default no). */
  vorticity?: boolean;
}

/** What {@link Client.load} resolves to. */
export interface LoadResult {
  /** The scene's full config. */
  config: ResolvedSceneConfig;
  /** Wall polylines (L); empty in free space. */
  walls: [number, number][][];
  /** The figures at the start. */
  metrics: Metrics;
  /** The preset loaded (without its config), or `null` for a config. */
  preset: Omit<ScenePreset, 'config'> | null;
}

/** The events of a {@link Client}, by type. */
export interface ClientEventMap {
  /** A frame: at most one per 16 ms while running, and one after each request that changes the scene. */
  frame: CustomEvent<WorkerFrame>;
  /** A learning-curve row, one per training iteration. */
  train: CustomEvent<CurveRow>;
  /** The worker died (its pending requests are rejected); a restart follows unless the client is closed or out of restarts. */
  crash: CustomEvent<CrashDetail>;
  /** A new worker has reloaded the last scene; `restarts` counts them. */
  restart: CustomEvent<RestartDetail>;
  /** A worker has loaded the WebAssembly module. */
  ready: CustomEvent<ReadyDetail>;
  /** A failure outside a request: an error while running, a failed restart, or giving up after `maxRestarts`. */
  error: CustomEvent<ErrorDetail>;
}

/** The `detail` of a `crash` event. */
export interface CrashDetail {
  /** Why the worker died (a panic's message, an uncaught error). */
  message: string;
}

/** The `detail` of a `restart` event. */
export interface RestartDetail {
  /** Restarts so far. */
  restarts: number;
}

/** The `detail` of a `ready` event. */
export interface ReadyDetail {
  /** The crate version of the worker's instance. */
  version: string;
}

/** The `detail` of an `error` event. */
export interface ErrorDetail {
  /** What failed. */
  message: string;
}

/** The methods of the worker protocol, as {@link Client.call} names them. */
export type WorkerMethod =
  | 'version' | 'presets' | 'hasTraining' | 'load' | 'step' | 'run' | 'pause' | 'setSpeed'
  | 'setParam' | 'setSource' | 'setDriver' | 'setAction' | 'setView' | 'metrics'
  | 'trainStart' | 'trainIterate' | 'trainPolicy' | 'bench' | '__panic';

/** Anything that behaves like a Worker (tests pass a MessagePort wrapper). */
export interface WorkerLike {
  /**
   * Sends a message to the worker.
   * @param message The message.
   * @param transfer Objects to transfer.
   */
  postMessage(message: unknown, transfer?: Transferable[]): void;
  /**
   * Listens to `message`, `error` and `messageerror`.
   * @param type The event type.
   * @param listener The listener.
   */
  addEventListener(type: string, listener: (ev: any) => void): void;
  /** Stops the worker. */
  terminate(): void;
}

/** Options of {@link createClient}. */
export interface ClientOptions {
  /** Starts a worker (default: the package's module worker `chemoswim/worker`'s `worker.js`). */
  createWorker?: () => WorkerLike;
  /** Restarts after crashes before giving up with an `error` event (default 5). */
  maxRestarts?: number;
}

/** A training run's config for {@link Client.train}: the trainer's config with a `level`. */
export type TrainStartConfig =
  | ({
      /** The lower level (the default): a primitive skill. */
      level?: 'low';
    } & (LowTrainOptions | LowTrainConfig))
  | ({
      /** The higher level: chemotaxis over the pretrained primitives. */
      level: 'high';
    } & (HighTrainOptions | HighTrainConfig));

/** Training in the worker: one trainer at a time. */
export interface ClientTraining {
  /**
   * Starts a run (replacing the previous one).
   * @param config `level` `"low"` (the default: a primitive skill) or `"high"` (chemotaxis over
   * the pretrained primitives), and the trainer's short-form or full config.
   */
  start(config?: TrainStartConfig): Promise<boolean>;
  /**
   * Runs iterations (a `train` event each); blocks the worker meanwhile.
   * @param n Iterations (default 1).
   * @returns Their learning-curve rows.
   */
  iterate(n?: number): Promise<CurveRow[]>;
  /** The current policy as JSON text. */
  policy(): Promise<string>;
}

/** The client of one simulation worker. Requests run in the worker one after another, in the order sent. */
export interface Client {
  /**
   * Listens to one of the client's events.
   * @param type The event type.
   * @param listener Receives the event; its `detail` is the payload.
   * @param options As `EventTarget.addEventListener`'s.
   */
  addEventListener<K extends keyof ClientEventMap>(type: K, listener: (ev: ClientEventMap[K]) => void, options?: boolean | AddEventListenerOptions): void;
  /**
   * Removes a listener added with {@link Client.addEventListener}.
   * @param type The event type.
   * @param listener The listener.
   * @param options As `EventTarget.removeEventListener`'s.
   */
  removeEventListener<K extends keyof ClientEventMap>(type: K, listener: (ev: ClientEventMap[K]) => void, options?: boolean | EventListenerOptions): void;
  /**
   * Sends a raw request of the worker protocol.
   * @param method The method.
   * @param args Its arguments.
   */
  call(method: WorkerMethod, ...args: unknown[]): Promise<unknown>;
  /** The crate version. */
  version(): Promise<string>;
  /** All scene presets. */
  presets(): Promise<ScenePreset[]>;
  /** Whether the worker's build has the trainers. */
  hasTraining(): Promise<boolean>;
  /**
   * Loads a preset, replacing the scene (and what a restart replays); the worker loads the
   * policies it needs.
   * @param preset A preset name or a movie id.
   * @param overrides Deep-merged into the preset's config.
   */
  load(preset: SceneName, overrides?: SceneOverrides): Promise<LoadResult>;
  /**
   * Loads a preset with overrides, or a full config.
   * @param scene `{ preset, overrides }` or `{ config }`.
   */
  load(scene: { preset: SceneName; overrides?: SceneOverrides } | { config: SceneConfig }): Promise<LoadResult>;
  /**
   * Advances control steps (each `dt` time units) and posts a frame.
   * @param n Control steps (default 1).
   */
  step(n?: number): Promise<Metrics>;
  /**
   * Runs the scene until {@link Client.pause}.
   * @param options `stepsPerSecond`: control steps per second of wall time (default `Infinity`, as
   * fast as the worker can; 5 is real time at the default dt = 0.2, one time unit per second).
   */
  run(options?: { stepsPerSecond?: number }): Promise<boolean>;
  /** Stops running (and posts a frame). */
  pause(): Promise<boolean>;
  /**
   * Changes the running speed.
   * @param stepsPerSecond Control steps per second of wall time (`Infinity`: as fast as possible).
   */
  setSpeed(stepsPerSecond: number): Promise<boolean>;
  /**
   * Sets a live parameter (see `Simulation.setParam`): `"qd"` (Q), `"uv"`, `"us"` (L per time unit), `"gap"` (L).
   * @param name The parameter.
   * @param value Its new value.
   */
  setParam(name: 'qd' | 'uv' | 'us' | 'gap', value: number): Promise<boolean>;
  /**
   * Moves a source and sets its strength.
   * @param index Which source (0: the target).
   * @param x New position, x (L).
   * @param y New position, y (L).
   * @param strength New strength Q.
   */
  setSource(index: number, x: number, y: number, strength: number): Promise<boolean>;
  /**
   * Replaces what drives the hinges (the worker loads the policies it needs).
   * @param driver The new driver.
   */
  setDriver(driver: DriverConfig): Promise<boolean>;
  /**
   * Switches to a held manual action.
   * @param action One entry per hinge in [-1, 1] (hinge rate = action × Ω̂).
   */
  setAction(action: ArrayLike<number>): Promise<boolean>;
  /**
   * Sets the grid the fields are sampled on with every frame.
   * @param view The grid, or `null` for none.
   */
  setView(view: ViewSpec | null): Promise<boolean>;
  /** Live figures. */
  metrics(): Promise<Metrics>;
  /** Training in the worker. */
  train: ClientTraining;
  /**
   * Control steps per second of the native benchmark's scene (`chemoswim bench`) inside the
   * worker; blocks it meanwhile.
   * @param robot The robot (default `"flagellar"`).
   * @param hinges Number of hinges (default 9).
   * @param seconds How long to measure (s of wall time, in (0, 60]; default 2).
   */
  bench(robot?: Topology, hinges?: number, seconds?: number): Promise<number>;
  /** Test hook: makes the worker's instance panic (rejects with {@link ChemoswimCrash}, then the worker restarts). */
  __panic(): Promise<never>;
  /** Restarts after crashes so far. */
  readonly restarts: number;
  /** Stops the worker for good; pending and later requests reject. */
  close(): void;
}

/**
 * Starts a simulation worker and returns its client.
 * @param options How to start the worker and how often to restart it.
 */
export function createClient(options?: ClientOptions): Client;
