// The packed tarball installed into a fresh project, built with `vite build` and Vite's default
// config (no config file), the output served as static files and run in Chromium.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, pack, project, appFile, tempDir, run, checkBuilt, cleanup } from './helpers.mjs';

test('a Vite production build (default config) of the installed package runs in Chromium', { timeout: 300000 }, async () => {
  const packDir = tempDir('pack');
  let dir;
  try {
    const { tarball } = pack(packDir);
    dir = project('vite-build', tarball, { 'index.html': appFile('index.html'), 'main.js': appFile('main.js') });
    await run(process.execPath, [BIN.vite, 'build', '--logLevel', 'warn'], { cwd: dir });
    const assets = readdirSync(join(dir, 'dist', 'assets'));
    // every shipped policy is its own chunk, loaded on demand; the .wasm is inlined (no extra asset)
    assert.ok(assets.filter((f) => /^(flagellar|ameboid)\d+-.*\.js$/.test(f)).length >= 9, `a chunk per policy: ${assets}`);
    assert.ok(!assets.some((f) => f.endsWith('.wasm')), `no separate .wasm asset: ${assets}`);
    await checkBuilt(assert, join(dir, 'dist'), 'vite build');
  } finally {
    cleanup(dir, packDir);
  }
});
