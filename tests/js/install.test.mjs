// The shared installer (scripts/install.mjs): where it looks for cargo-installed tools, what it reads
// from Cargo.lock, and that its check finds the tools with ~/.cargo/bin off PATH, as on a new machine.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, readFileSync, rmSync } from 'node:fs';
import { homedir, tmpdir } from 'node:os';
import { delimiter, join } from 'node:path';
import { cargoBinDirs, lockedVersion, prepareEnv, ROOT } from '../../scripts/install.mjs';

test('cargo bin directories follow cargo: CARGO_INSTALL_ROOT, then CARGO_HOME, then ~/.cargo', () => {
  assert.deepEqual(cargoBinDirs({}), [join(homedir(), '.cargo', 'bin')]);
  assert.deepEqual(cargoBinDirs({ CARGO_INSTALL_ROOT: '/opt/ci', CARGO_HOME: '/opt/cargo-home' }),
    ['/opt/ci/bin', '/opt/cargo-home/bin', join(homedir(), '.cargo', 'bin')]);
});

test('prepareEnv puts an existing cargo bin directory first on PATH, once', () => {
  const dir = mkdtempSync(join(tmpdir(), 'chemoswim-cargo-'));
  try {
    mkdirSync(join(dir, 'bin'));
    const env = { PATH: `/usr/bin${delimiter}/bin`, CARGO_INSTALL_ROOT: dir };
    prepareEnv(env);
    const parts = env.PATH.split(delimiter);
    assert.equal(parts[0], join(dir, 'bin'));
    assert.ok(parts.includes('/usr/bin') && parts.includes('/bin'));
    prepareEnv(env);
    assert.equal(env.PATH.split(delimiter).filter((p) => p === join(dir, 'bin')).length, 1, 'added once');
    // a directory that does not exist is not added
    const env2 = { PATH: '/usr/bin', CARGO_INSTALL_ROOT: join(dir, 'absent') };
    prepareEnv(env2);
    assert.ok(!env2.PATH.includes('absent'));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('the wasm-bindgen version is read from Cargo.lock', () => {
  const v = lockedVersion('wasm-bindgen');
  assert.match(v, /^\d+\.\d+\.\d+$/);
  assert.ok(readFileSync(join(ROOT, 'Cargo.lock'), 'utf8').includes(`name = "wasm-bindgen"\nversion = "${v}"`));
  assert.equal(lockedVersion('no-such-crate'), null);
});

test('--check finds the cargo-installed tools with ~/.cargo/bin hidden from PATH', () => {
  // what `npm test` sees on a machine whose shell profile never added ~/.cargo/bin
  const PATH = process.env.PATH.split(delimiter).filter((p) => !cargoBinDirs().includes(p)).join(delimiter);
  const r = spawnSync(process.execPath, ['scripts/install.mjs', '--check'], { cwd: ROOT, encoding: 'utf8', env: { ...process.env, PATH } });
  assert.equal(r.status, 0, r.stderr);
  assert.match(r.stdout, /^prerequisites for npm test:/m);
  for (const tool of ['wasm-pack', 'wasm-bindgen-cli']) {
    assert.match(r.stdout, new RegExp(`^  ${tool}.* ok \\(`, 'm'), `${tool} is found:\n${r.stdout}`);
  }
});

test('a bad --for is a usage error', () => {
  const r = spawnSync(process.execPath, ['scripts/install.mjs', '--for', 'deploy'], { cwd: ROOT, encoding: 'utf8' });
  assert.equal(r.status, 2);
  assert.match(r.stderr, /--for must be "test" or "start"/);
});

test('the Python of the tests: PYTHON if set; a venv of the project when python3 refuses pip (PEP 668)', () => {
  const which = (env) => spawnSync(process.execPath, ['--input-type=module', '-e',
    `import { pythonFor } from ${JSON.stringify(join(ROOT, 'scripts', 'install.mjs'))}; console.log(pythonFor());`],
  { env, encoding: 'utf8' }).stdout.trim();
  assert.equal(which({ ...process.env, PYTHON: '/opt/py/bin/python3' }), '/opt/py/bin/python3');
  // Debian's own python3 is externally managed: without PYTHON it must not be the one pip runs in
  const managed = spawnSync('/usr/bin/python3', ['-c', "import os, sys, sysconfig; sys.exit(0 if os.path.exists(os.path.join(sysconfig.get_path('stdlib'), 'EXTERNALLY-MANAGED')) else 1)"]).status === 0;
  const env = { ...process.env, PATH: '/usr/bin:/bin' };
  delete env.PYTHON;
  const got = which(env);
  if (managed) assert.match(got, /target\/python-venv\/bin\/python$/);
  else assert.ok(got === 'python3' || got.endsWith('target/python-venv/bin/python'), got);
});
