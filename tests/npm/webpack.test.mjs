// The packed tarball installed into a fresh project and bundled by webpack 5 in production mode with
// its zero-config defaults (entry src/index.js, output dist/main.js), served and run in Chromium.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { BIN, pack, project, appFile, tempDir, run, checkBuilt, cleanup } from './helpers.mjs';

test('a webpack 5 production build of the installed package runs in Chromium', { timeout: 300000 }, async () => {
  const packDir = tempDir('pack');
  let dir;
  try {
    const { tarball } = pack(packDir);
    dir = project('webpack', tarball, { 'src/index.js': appFile('main.js') });
    await run(process.execPath, [BIN.webpack, '--mode', 'production', '--no-stats'], { cwd: dir });
    const out = readdirSync(join(dir, 'dist'));
    assert.ok(out.includes('main.js'), `dist/main.js: ${out}`);
    assert.ok(out.filter((f) => f.endsWith('.js')).length >= 10, `the policies are separate chunks: ${out}`);
    writeFileSync(join(dir, 'dist', 'index.html'), appFile('index.html').replace('<script type="module" src="./main.js"></script>', '<script src="./main.js"></script>'));
    await checkBuilt(assert, join(dir, 'dist'), 'webpack');
  } finally {
    cleanup(dir, packDir);
  }
});
