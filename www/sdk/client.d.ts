/**
 * The worker runtime's main-thread client (`import { createClient } from 'chemoswim/worker'`): a
 * worker owns the WebAssembly instance and steps the scene; the page gets promises for requests
 * and events for frames, so it stays at 60 fps however fast the simulation runs.
 *
 * The worker is a classic worker started from a `blob:` URL holding the bundled worker script
 * (`pkg/worker-bundle.js`), so no URL is resolved relative to the package: it works from a
 * bundler's chunk, a dev server's pre-bundled dependency and another origin alike. The page
 * compiles the WebAssembly module (once per page and source, shared by every client) and hands it
 * to the worker, and answers the worker's requests for pretrained policies. A page with a
 * Content-Security-Policy needs `worker-src blob:` and `script-src … 'wasm-unsafe-eval'`.
 *
 * If a running worker dies (a wasm panic, an uncaught error) every pending promise is rejected
 * with a {@link ChemoswimCrash}, a `crash` event is dispatched, a new worker is started and the
 * last scene is reloaded with the same driver, parameters, view and run state (`restart` event when
 * done). If the worker cannot start at all (the module does not load, the CSP forbids `blob:`
 * workers) the client fails for good: an `error` event with `fatal: true`, {@link Client.failure}
 * holds the `Error`, and every pending and later request rejects with it.
 * Units as in the SDK (`chemoswim`): lengths in L, time in 1/Ω̂.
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
  PolicySource,
  ResolvedSceneConfig,
  SceneConfig,
  SceneName,
  SceneOverrides,
  ScenePreset,
  Topology,
  WasmSource,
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
  /** A worker has instantiated the WebAssembly module and serves requests. */
  ready: CustomEvent<ReadyDetail>;
  /**
   * A failure outside a request: an error while running, a failed restart, giving up after
   * `maxRestarts`, or (with `fatal: true`) the worker could not start.
   */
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
  /**
   * `true` when the worker could not start (the WebAssembly module did not load or instantiate,
   * a CSP forbids the `blob:` worker): the client has failed for good ({@link Client.failure});
   * absent for the other errors.
   */
  fatal?: boolean;
}

/**
 * The methods of the worker protocol that the client's members send, as {@link Client.call} names
 * them (the list is `www/sdk/methods.js`; `tests/js/methods.test.mjs` keeps the two equal). The
 * protocol also has `stop`: `pause` for a host of its own, sent with `call('stop')`.
 */
export type WorkerMethod =
  | 'version' | 'presets' | 'hasTraining' | 'load' | 'step' | 'run' | 'pause' | 'setSpeed'
  | 'setParam' | 'setSource' | 'setDriver' | 'setAction' | 'setView' | 'metrics'
  | 'trainStart' | 'trainIterate' | 'trainPolicy' | 'bench' | '__panic';

/**
 * Anything that behaves like a Worker (tests pass a MessagePort wrapper). It either serves the
 * protocol at once (posts `{type: 'ready'}`, as `serve()` of `chemoswim/worker-core` does) or
 * starts as the package's worker does: it posts `{type: 'hello'}`, receives
 * `{type: 'init', module}` (a compiled `WebAssembly.Module`), and asks for policies with
 * `{type: 'policy-request', rid, name}`, answered by `{type: 'policy', rid, text}` or
 * `{type: 'policy', rid, error}`; `{type: 'fatal', message}` reports that it cannot start.
 */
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
  /**
   * Starts a worker (default: a classic worker from a `blob:` URL of the bundled worker script).
   * A `SecurityError` it throws (a CSP without `worker-src blob:`) makes the client fail for good.
   */
  createWorker?: () => WorkerLike;
  /** Restarts after crashes before giving up with an `error` event (default 5). */
  maxRestarts?: number;
  /**
   * The WebAssembly module to run instead of the one inlined in the package (as {@link chemoswim!init | init}'s
   * `input`). It is compiled once per page and source (a URL by its text), and the module is shared
   * by every client and restart; a failed compile is retried by the next client.
   */
  wasm?: WasmSource;
  /** Where the worker's pretrained policies come from (as {@link chemoswim!init | init}'s `options.policies`). */
  policies?: PolicySource;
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

/** What {@link ClientTraining.start} resolves to. */
export interface TrainStarted {
  /** The run's seed (non-negative integer below 2^32). */
  seed: number;
}

/** Training in the worker: one trainer at a time. */
export interface ClientTraining {
  /**
   * Starts a run (replacing the previous one).
   * @param config `level` `"low"` (the default: a primitive skill) or `"high"` (chemotaxis over
   * the pretrained primitives), and the trainer's short-form or full config.
   * @returns The run's seed (the given one, or the one drawn from the platform's entropy): pass it
   * back as `seed` to replay the run.
   */
  start(config?: TrainStartConfig): Promise<TrainStarted>;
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
  /**
   * The `Error` the client failed with for good (the worker could not start: see the `error`
   * event's `fatal`), else `null`. Once set, every request rejects with it.
   */
  readonly failure: Error | null;
  /** Stops the worker for good; pending and later requests reject. */
  close(): void;
}

/**
 * Starts a simulation worker and returns its client. It does not throw: if the worker cannot start,
 * {@link Client.failure} is set and every request rejects with it. An `error` event with
 * `fatal: true` reports it too, except when the worker's constructor itself throws (a CSP without
 * `worker-src blob:`): that happens inside `createClient`, before a listener can be added.
 * @param options How to start the worker, how often to restart it, and where the WebAssembly
 * module and the pretrained policies come from.
 */
export function createClient(options?: ClientOptions): Client;
