// Node entry of the chemoswim SDK: same API as ./index.js, and `init()` reads the .wasm with fs.
import { readFile } from 'node:fs/promises';
import { init as initWeb } from './index.js';
export * from './index.js';

export async function init(input) {
  return initWeb(input ?? (await readFile(new URL('../../pkg/chemoswim_bg.wasm', import.meta.url))));
}
