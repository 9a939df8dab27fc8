// `npm pack` / `npm publish --dry-run` of the repository: what the tarball holds, and that npm has
// nothing to warn about.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { ROOT, pack, tempDir, cleanup } from './helpers.mjs';

test('the tarball holds the wasm, the policies, the JS, the types, LICENSE and the guide', () => {
  const dir = tempDir('pack');
  try {
    const { files, size, entryCount } = pack(dir);
    const have = new Set(files);
    const policies = JSON.parse(execFileSync(process.execPath, ['-e', "import('./scripts/build.mjs').then((m) => console.log(JSON.stringify(m.policyNames())))"], { cwd: ROOT, encoding: 'utf8' }));
    const required = [
      'package.json', 'LICENSE', 'README.md', 'docs/web.md',
      'pkg/chemoswim.js', 'pkg/chemoswim_bg.wasm', 'pkg/chemoswim_bg_inline.js', 'pkg/worker-bundle.js', 'pkg/policies/index.js',
      ...policies.map((n) => `pkg/policies/${n}.js`),
      'www/sdk/index.js', 'www/sdk/node.js', 'www/sdk/client.js', 'www/sdk/worker.js', 'www/sdk/worker-core.js', 'www/sdk/assets.js',
      'www/sdk/index.d.ts', 'www/sdk/client.d.ts', 'www/sdk/node.d.ts', 'www/sdk/worker-core.d.ts', 'pkg/chemoswim.d.ts',
      'www/embed.js', 'www/embed.d.ts', 'www/embed.html', 'www/embed-page.js', 'www/render.js',
    ];
    for (const f of required) assert.ok(have.has(f), `${f} is in the tarball`);
    assert.ok(policies.length >= 9, `${policies.length} policies`);
    for (const f of files) assert.doesNotMatch(f, /^(src|tests|target|scripts|assets|results|examples)\/|\.gitignore$/, `${f} does not belong in the package`);
    assert.ok(size < 4 << 20, `tarball ${size} bytes`);
    console.log(`tarball: ${(size / 1024 / 1024).toFixed(2)} MiB, ${entryCount} files`);
  } finally {
    cleanup(dir);
  }
});

test('npm publish --dry-run is clean (no warning about the package)', () => {
  const r = spawnSync('npm', ['publish', '--dry-run'], { cwd: ROOT, encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  // the one warning a machine without npm credentials always gets is not about the package
  const warnings = r.stderr.split('\n').filter((l) => /\bwarn\b/i.test(l) && !/requires you to be logged in/.test(l));
  assert.deepEqual(warnings, [], r.stderr);
});
