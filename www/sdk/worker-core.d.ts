// The worker side of the runtime protocol (runs anywhere: a worker scope, a MessagePort).
export interface PortLike {
  postMessage(message: unknown, transfer?: Transferable[]): void;
  addEventListener(type: 'message', listener: (ev: { data: any }) => void): void;
  start?(): void;
}
export function serve(port: PortLike, sdk: typeof import('./index.js'), options?: { frameInterval?: number; budget?: number }): { methods: Record<string, (...args: any[]) => unknown> };
/** Most control steps of one worker `step(n)` request (run in chunks that a `pause`/`stop` request ends). */
export const MAX_WORKER_STEPS: number;
/** Most iterations of one `trainIterate(n)` request. */
export const MAX_TRAIN_ITERATIONS: number;
