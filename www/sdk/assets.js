// Where the SDK's two large assets come from: the WebAssembly module and the pretrained policies.
// Defaults need no URL to resolve (so they survive any bundler, dev server or CDN): the .wasm is
// inlined as base64 in pkg/chemoswim_bg_inline.js, and each policy is its own module reached through
// one literal dynamic import per policy (pkg/policies/index.js). Both are loaded only when used.
// Either can be pointed at files you host: a URL of the .wasm, a base URL of the policies' .json.

/** The inlined .wasm as bytes (fetched as a separate chunk/module on first use). */
export async function inlineWasm() {
  const { default: b64 } = await import('../../pkg/chemoswim_bg_inline.js');
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return bytes;
}

const base = () => globalThis.document?.baseURI ?? globalThis.location?.href;
const where = (url) => { try { return new URL(url, base()).href; } catch { return String(url); } };

/**
 * Compiles the module from `source`: undefined (the inlined .wasm), a URL (string or URL) of a
 * .wasm file, its bytes (ArrayBuffer or typed array) or a compiled WebAssembly.Module.
 */
export async function compileWasm(source) {
  if (source instanceof WebAssembly.Module) return source;
  if (source === undefined || source === null) return WebAssembly.compile(await inlineWasm());
  if (typeof source === 'string' || source instanceof URL) {
    const url = where(source);
    let res;
    try { res = await fetch(url); } catch (e) { throw new Error(`could not fetch the WebAssembly module ${url}: ${e.message}`); }
    if (!res.ok) throw new Error(`could not fetch the WebAssembly module ${url}: HTTP ${res.status}`);
    try { return await WebAssembly.compile(await res.arrayBuffer()); } catch (e) { throw new Error(`${url} is not a valid WebAssembly module: ${e.message}`); }
  }
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) return WebAssembly.compile(source);
  throw new TypeError(`wasm: expected a URL, bytes or a WebAssembly.Module (got ${typeof source})`);
}

/**
 * A function name -> Promise<JSON text of the policy>: from the shipped modules (`source` undefined),
 * from `<source>/<name>.json` (a base URL, string or URL), or `source` itself when it is a function.
 */
export function policyLoader(source) {
  if (typeof source === 'function') return async (name) => {
    const text = await source(name);
    if (typeof text !== 'string') throw new TypeError(`policies: the loader returned ${typeof text} for "${name}", expected the JSON text`);
    return text;
  };
  if (source === undefined || source === null) return async (name) => (await import('../../pkg/policies/index.js')).loadPolicy(name);
  if (typeof source !== 'string' && !(source instanceof URL)) throw new TypeError(`policies: expected a base URL or a function (got ${typeof source})`);
  let dir = where(source);
  if (!dir.endsWith('/')) dir += '/';
  return async (name) => {
    const url = new URL(`${encodeURIComponent(name)}.json`, dir).href;
    let res;
    try { res = await fetch(url); } catch (e) { throw new Error(`could not fetch the pretrained policy "${name}" from ${url}: ${e.message}`); }
    if (!res.ok) throw new Error(`could not fetch the pretrained policy "${name}" from ${url}: HTTP ${res.status}`);
    return res.text();
  };
}
