// The packed tarball installed into a fresh project and served by the Vite dev server with Vite's
// default config (no config file): dependency pre-bundling moves the package's modules into
// node_modules/.vite/deps/, so nothing in it may resolve a URL relative to its own module.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { BIN, pack, project, appFile, tempDir, startServer, stopServer, launch, checkApp, assertApp, cleanup } from './helpers.mjs';

test('Vite dev server (default config) runs the installed package in Chromium', { timeout: 300000 }, async () => {
  const packDir = tempDir('pack');
  let dir, vite, ctx;
  try {
    const { tarball } = pack(packDir);
    dir = project('vite-dev', tarball, { 'index.html': appFile('index.html'), 'main.js': appFile('main.js') });
    vite = await startServer(process.execPath, [BIN.vite, '--host', '127.0.0.1', '--port', '0'], { cwd: dir, ready: /Local:\s+(http:\/\/127\.0\.0\.1:\d+\/)/ });
    ctx = await launch();
    const result = await checkApp(ctx, vite.url);
    assertApp(assert, result, 'vite dev');
    // the package really ran pre-bundled, from where the optimizer moved it
    assert.ok(result.requested.some((u) => /\/node_modules\/\.vite\/deps\/chemoswim.*\.js/.test(u)), `pre-bundled: ${result.requested.join(' ')}`);
  } finally {
    await ctx?.close();
    if (vite) await stopServer(vite.child);
    cleanup(dir, packDir);
  }
});
