// Builds pkg/ with wasm-pack (release, simd128 via .cargo/config.toml) unless pkg/ is newer than the
// Rust sources. wasm-opt is skipped (--no-opt): wasm-pack would download binaryen from GitHub.
import { spawnSync } from 'node:child_process';
import { readdirSync, statSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT } from './serve.mjs';

function newest(dir) {
  let t = 0;
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    t = Math.max(t, e.isDirectory() ? newest(p) : statSync(p).mtimeMs);
  }
  return t;
}

export function upToDate() {
  const wasm = join(ROOT, 'pkg', 'chemoswim_bg.wasm');
  if (!existsSync(wasm) || !existsSync(join(ROOT, 'pkg', 'chemoswim.js'))) return false;
  const src = Math.max(newest(join(ROOT, 'src')), statSync(join(ROOT, 'Cargo.toml')).mtimeMs, statSync(join(ROOT, 'Cargo.lock')).mtimeMs);
  return statSync(wasm).mtimeMs > src;
}

export function build({ force = false } = {}) {
  if (!force && upToDate()) { console.log('pkg/ is up to date'); return; }
  console.log('building pkg/ with wasm-pack …');
  const r = spawnSync('wasm-pack', ['build', '--target', 'web', '--release', '--no-opt'], { cwd: ROOT, stdio: 'inherit' });
  if (r.status !== 0) throw new Error(`wasm-pack build failed (exit ${r.status ?? r.error})`);
}

if (import.meta.url === `file://${process.argv[1]}`) build({ force: process.argv.includes('--force') });
