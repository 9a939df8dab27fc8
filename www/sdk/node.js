// Node entry of the chemoswim SDK: same API as ./index.js; `init()` reads the .wasm with fs and loads
// every shipped pretrained policy, so the synchronous calls never have to wait for one.
import { readFile } from 'node:fs/promises';
import { init as initWeb, loadPretrained } from './index.js';
export * from './index.js';

/** `input` and `options` as in ./index.js; without `input` the package's .wasm is read from disk. */
export async function init(input, options) {
  await initWeb(input ?? (await readFile(new URL('../../pkg/chemoswim_bg.wasm', import.meta.url))), options);
  await loadPretrained();
}
