/**
 * The Node entry of the SDK (`import … from 'chemoswim'` in Node resolves here): the same API as
 * the browser entry, except {@link init}, which reads the `.wasm` from disk and loads every shipped
 * pretrained policy, so the synchronous calls never wait for one.
 *
 * @module chemoswim (Node)
 */
import type { InitInput } from './index.js';

export * from './index.js';

/**
 * Loads the WebAssembly module (once) and every shipped pretrained policy.
 * @param input Where the `.wasm` is, or its bytes or module; default: the package's
 * `pkg/chemoswim_bg.wasm`, read with `fs`.
 */
export function init(input?: InitInput | Promise<InitInput>): Promise<void>;
