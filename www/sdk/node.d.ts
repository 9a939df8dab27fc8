/**
 * The Node entry of the SDK (`import … from 'chemoswim'` in Node resolves here): the same API as
 * the browser entry, except {@link init}, which reads the `.wasm` from disk and loads every shipped
 * pretrained policy, so the synchronous calls never wait for one.
 *
 * @module chemoswim (Node)
 */
import type { InitInput, InitOptions } from './index.js';

export * from './index.js';

/**
 * Loads the WebAssembly module (once) and every shipped pretrained policy.
 * @param input Where the `.wasm` is (a URL is fetched: http(s) only in Node), or its bytes or
 * module; default: the package's `pkg/chemoswim_bg.wasm`, read with `fs`.
 * @param options Where the pretrained policies come from (default: the package's modules); for
 * files on disk, a loader such as `(name) => readFile(dir + name + '.json', 'utf8')`.
 */
export function init(input?: InitInput | Promise<Response | BufferSource | WebAssembly.Module>, options?: InitOptions): Promise<void>;
