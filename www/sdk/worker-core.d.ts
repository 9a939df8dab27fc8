/**
 * The worker side of the runtime protocol (`chemoswim/worker-core`), independent of where it runs:
 * {@link serve} answers requests `{id, method, args}` on a port with `{id, ok, result}` or
 * `{id, ok: false, error: {message, crash}}`, and pushes `{type: 'frame', frame}`,
 * `{type: 'train', stats}`, `{type: 'error', message}` and `{type: 'crash', message}`.
 * `chemoswim/worker`'s client talks to it; use it to host the simulation in a worker of your own.
 *
 * @module chemoswim/worker-core
 */
import type * as Sdk from './index.js';
import type { WorkerMethod } from './client.js';

/** Anything with `postMessage` and `addEventListener('message')`: a worker scope, a MessagePort. */
export interface PortLike {
  /**
   * Posts a reply, a frame or an event.
   * @param message The message.
   * @param transfer The typed arrays' buffers to transfer.
   */
  postMessage(message: unknown, transfer?: Transferable[]): void;
  /**
   * Receives the requests.
   * @param type Always `"message"`.
   * @param listener Gets each request as `ev.data`.
   */
  addEventListener(type: 'message', listener: (ev: { data: any }) => void): void;
  /** Starts a MessagePort's queue (called if present). */
  start?(): void;
}

/** Options of {@link serve}. */
export interface ServeOptions {
  /** Least time between two frames posted while running (ms; default 1000/60). */
  frameInterval?: number;
  /** Time spent stepping between two yields to the worker's event loop (ms; default 12). */
  budget?: number;
}

/** What {@link serve} returns. */
export interface Served {
  /** The protocol's request handlers by method name (for tests). */
  methods: Record<WorkerMethod, (...args: any[]) => unknown>;
}

/**
 * Serves the runtime protocol on `port` with an SDK whose `init()` is done; posts
 * `{type: 'ready', version}` at once.
 * @param port Where the requests come from and the replies go.
 * @param sdk The SDK module (`chemoswim`), initialised.
 * @param options Frame rate and stepping budget.
 */
export function serve(port: PortLike, sdk: typeof Sdk, options?: ServeOptions): Served;

/** Most control steps of one worker `step(n)` request (run in chunks that a `pause`/`stop` request ends). */
export const MAX_WORKER_STEPS: number;
/** Most iterations of one `trainIterate(n)` request. */
export const MAX_TRAIN_ITERATIONS: number;
