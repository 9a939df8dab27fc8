// Types of the worker runtime client (chemoswim/worker).
import type { CurveRow, DeepPartial, DriverConfig, Frame, HighTrainOptions, LowTrainOptions, Metrics, SceneConfig, ScenePreset } from './index.js';

/** A field sampled on a grid, row-major from y0. */
export interface FieldGrid { x0: number; y0: number; x1: number; y1: number; nx: number; ny: number; data: Float32Array }

/** A frame posted by the worker (typed arrays are transferred, not copied). */
export interface WorkerFrame extends Frame {
  concentration?: FieldGrid;
  vorticity?: FieldGrid;
  running: boolean;
  sent: number;
}

/** The grid the worker samples the fields on with every frame. */
export interface ViewSpec { x0: number; y0: number; x1: number; y1: number; nx: number; ny: number; concentration?: boolean; vorticity?: boolean }

export interface LoadResult {
  config: SceneConfig;
  walls: [number, number][][];
  metrics: Metrics;
  preset: { name: string; title: string; movie: string; description: string } | null;
}

export interface ClientEvents {
  frame: CustomEvent<WorkerFrame>;
  train: CustomEvent<CurveRow>;
  crash: CustomEvent<{ message: string }>;
  restart: CustomEvent<{ restarts: number }>;
  ready: CustomEvent<{ version: string }>;
  error: CustomEvent<{ message: string }>;
}

/** Anything that behaves like a Worker (tests pass a MessagePort wrapper). */
export interface WorkerLike {
  postMessage(message: unknown, transfer?: Transferable[]): void;
  addEventListener(type: string, listener: (ev: any) => void): void;
  terminate(): void;
}

export interface ClientOptions {
  createWorker?: () => WorkerLike;
  maxRestarts?: number;
}

export interface Client {
  addEventListener<K extends keyof ClientEvents>(type: K, listener: (ev: ClientEvents[K]) => void, options?: AddEventListenerOptions): void;
  removeEventListener<K extends keyof ClientEvents>(type: K, listener: (ev: ClientEvents[K]) => void): void;
  call(method: string, ...args: unknown[]): Promise<unknown>;
  version(): Promise<string>;
  presets(): Promise<ScenePreset[]>;
  hasTraining(): Promise<boolean>;
  load(preset: string, overrides?: DeepPartial<SceneConfig>): Promise<LoadResult>;
  load(scene: { preset: string; overrides?: DeepPartial<SceneConfig> } | { config: SceneConfig }): Promise<LoadResult>;
  step(n?: number): Promise<Metrics>;
  /** Runs until pause(); stepsPerSecond defaults to Infinity (as fast as possible). */
  run(options?: { stepsPerSecond?: number }): Promise<boolean>;
  pause(): Promise<boolean>;
  setSpeed(stepsPerSecond: number): Promise<boolean>;
  setParam(name: 'qd' | 'uv' | 'us' | 'gap' | (string & {}), value: number): Promise<boolean>;
  setSource(index: number, x: number, y: number, strength: number): Promise<boolean>;
  setDriver(driver: DriverConfig): Promise<boolean>;
  setAction(action: ArrayLike<number>): Promise<boolean>;
  setView(view: ViewSpec | null): Promise<boolean>;
  metrics(): Promise<Metrics>;
  train: {
    /** `level` "low" (default: a primitive skill) or "high" (chemotaxis over the pretrained primitives). */
    start(config?: ({ level?: 'low' } & LowTrainOptions) | ({ level: 'high' } & HighTrainOptions)): Promise<boolean>;
    iterate(n?: number): Promise<CurveRow[]>;
    policy(): Promise<string>;
  };
  /** Control steps/s of the native benchmark's scene (`chemoswim bench`) inside the worker; blocks it for `seconds`. */
  bench(robot?: 'flagellar' | 'ameboid', hinges?: number, seconds?: number): Promise<number>;
  __panic(): Promise<never>;
  readonly restarts: number;
  close(): void;
}

export function createClient(options?: ClientOptions): Client;
