// The one installer of the project's prerequisites, shared by `npm test`, `npm start` and `.ci/run`.
//
//   node scripts/install.mjs [--for test|start] [--check]
//
// It first prints what it found, what it is about to install and what it cannot install (so a long
// cargo step never ends in a missing tool), then installs what is missing, each step skipped when it
// is already satisfied (idempotent: a warm machine pays a few hundred milliseconds). Tools installed
// with `cargo install` are found in `$CARGO_INSTALL_ROOT/bin`, `$CARGO_HOME/bin` or `~/.cargo/bin`
// even when that directory is not on PATH; `prepareEnv()` puts it first on PATH for every child.
//
// What each purpose needs:
//   start  wasm32 target, wasm-pack, wasm-bindgen-cli (the version in Cargo.lock), node_modules (which
//          brings wasm-opt: the npm package binaryen, used by scripts/build.mjs)
//   test   all of the above, plus Chromium (Debian's package) for the browser tests and the Python
//          packages of tests/python (when the project has a pyproject.toml)
import { spawnSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { homedir } from 'node:os';
import { delimiter, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));

/** Directories where `cargo install` puts binaries, in cargo's own order of precedence. */
export function cargoBinDirs(env = process.env) {
  const dirs = [];
  if (env.CARGO_INSTALL_ROOT) dirs.push(join(env.CARGO_INSTALL_ROOT, 'bin'));
  if (env.CARGO_HOME) dirs.push(join(env.CARGO_HOME, 'bin'));
  dirs.push(join(homedir(), '.cargo', 'bin'));
  return [...new Set(dirs)];
}

/** Puts the cargo bin directories first on PATH (of this process, hence of every child it spawns). */
export function prepareEnv(env = process.env) {
  const parts = (env.PATH ?? '').split(delimiter).filter(Boolean);
  const add = cargoBinDirs(env).filter((d) => existsSync(d) && !parts.includes(d));
  env.PATH = [...add, ...parts].join(delimiter);
  return env;
}

const quiet = (cmd, args, opts = {}) => spawnSync(cmd, args, { cwd: ROOT, encoding: 'utf8', ...opts });
const firstLine = (r) => (r.status === 0 ? `${r.stdout}${r.stderr}`.trim().split('\n')[0] : null);
const version = (cmd, args = ['--version']) => firstLine(quiet(cmd, args));

/** The exact version of a package in Cargo.lock (`wasm-bindgen` -> "0.2.130"), or null. */
export function lockedVersion(name) {
  const lock = readFileSync(join(ROOT, 'Cargo.lock'), 'utf8');
  const m = new RegExp(`\\[\\[package\\]\\]\\nname = "${name}"\\nversion = "([^"]+)"`).exec(lock);
  return m ? m[1] : null;
}

const isRoot = () => typeof process.getuid === 'function' && process.getuid() === 0;
const hasSudo = () => !isRoot() && quiet('sudo', ['-n', 'true']).status === 0;
const canApt = () => existsSync('/usr/bin/apt-get') && (isRoot() || hasSudo());
const apt = (pkgs) => {
  const pre = isRoot() ? [] : ['sudo', '-n'];
  const run = (args) => [...pre, 'apt-get', ...args];
  return [run(['update']), run(['install', '-y', '--no-install-recommends', ...pkgs])];
};
export const chromiumPath = () => process.env.CHROMIUM ?? ['/usr/bin/chromium', '/usr/bin/chromium-browser'].find(existsSync) ?? null;
const python = () => ['python3', 'python'].find((p) => quiet(p, ['--version']).status === 0) ?? null;
// A system Python that refuses `pip install` (PEP 668, e.g. Debian's) gets a virtual environment of
// the project's own: target/python-venv. `PYTHON` overrides the choice.
const VENV_PYTHON = join(ROOT, 'target', 'python-venv', 'bin', 'python');
const MANAGED = "import os, sys, sysconfig; sys.exit(0 if sys.prefix == sys.base_prefix and os.path.exists(os.path.join(sysconfig.get_path('stdlib'), 'EXTERNALLY-MANAGED')) else 1)";
const externallyManaged = (py) => quiet(py, ['-c', MANAGED]).status === 0;
/** The Python the tests run with: `PYTHON`, the project's venv if it exists or is needed, else python3. */
export function pythonFor() {
  if (process.env.PYTHON) return process.env.PYTHON;
  if (existsSync(VENV_PYTHON)) return VENV_PYTHON;
  const py = python();
  return py && externallyManaged(py) ? VENV_PYTHON : py;
}

/** Newest modification time (ms) of the files under `path` (or of the file itself), 0 when absent. */
export function newest(path) {
  if (!existsSync(path)) return 0;
  const st = statSync(path);
  if (!st.isDirectory()) return st.mtimeMs;
  let t = 0;
  for (const e of readdirSync(path)) t = Math.max(t, newest(join(path, e)));
  return t;
}

/**
 * The prerequisites of `purpose` with what to do about each: `{name, have, install, cannot, optional}`.
 * `have` is a version string or null; `install` a list of commands (argv arrays) when missing.
 */
export function plan(purpose = 'test') {
  const steps = [];
  const add = (s) => steps.push({ optional: false, install: [], cannot: null, ...s });

  const cargo = version('cargo');
  add({ name: 'cargo (Rust toolchain)', have: cargo, cannot: cargo ? null : 'install Rust from https://rustup.rs, then run this again' });

  const targets = quiet('rustup', ['target', 'list', '--installed']);
  const hasTarget = targets.status === 0 && targets.stdout.split('\n').includes('wasm32-unknown-unknown');
  add({
    name: 'rust target wasm32-unknown-unknown', have: hasTarget ? 'installed' : null,
    install: [['rustup', 'target', 'add', 'wasm32-unknown-unknown']],
    cannot: hasTarget || targets.status === 0 ? null : 'rustup not found: the wasm32 target cannot be added (install Rust with rustup)',
  });

  const wp = version('wasm-pack');
  add({ name: 'wasm-pack', have: wp, install: [['cargo', 'install', 'wasm-pack']], note: 'about 3 minutes' });

  const want = lockedVersion('wasm-bindgen');
  const wb = version('wasm-bindgen');
  const wbOk = wb && want && wb.split(/\s+/)[1] === want;
  add({
    name: `wasm-bindgen-cli ${want ?? '(not in Cargo.lock)'}`, have: wbOk ? wb : null,
    install: [['cargo', 'install', 'wasm-bindgen-cli', '--version', want, '--force']],
    cannot: want ? null : 'Cargo.lock has no wasm-bindgen entry',
    note: wb && !wbOk ? `found ${wb}, which does not match Cargo.lock` : 'about 3 minutes',
  });

  const lock = existsSync(join(ROOT, 'package-lock.json'));
  const nm = join(ROOT, 'node_modules', '.package-lock.json');
  // the API-docs workspace (tools/api-docs) keeps its own TypeScript, hence its own node_modules
  const workspaces = JSON.parse(readFileSync(join(ROOT, 'package.json'), 'utf8')).workspaces ?? [];
  const nmFresh = existsSync(nm) && (!lock || statSync(nm).mtimeMs >= statSync(join(ROOT, 'package-lock.json')).mtimeMs - 1)
    && workspaces.every((w) => existsSync(join(ROOT, w, 'node_modules')) || existsSync(join(ROOT, 'node_modules', JSON.parse(readFileSync(join(ROOT, w, 'package.json'), 'utf8')).name)));
  add({
    name: 'node_modules', have: nmFresh ? 'installed' : null,
    install: [['npm', lock ? 'ci' : 'install', '--no-audit', '--no-fund']],
  });

  if (purpose === 'test') {
    const chrome = chromiumPath();
    add({
      name: 'Chromium (browser tests)', have: chrome ? version(chrome) ?? chrome : null,
      install: canApt() ? apt(['chromium']) : [],
      cannot: chrome || canApt() ? null : 'no root or sudo for apt-get: install Debian\'s chromium (or set CHROMIUM=/path/to/chromium)',
    });

    if (existsSync(join(ROOT, 'pyproject.toml'))) {
      const sys = python();
      const py = sys ? pythonFor() : null;
      // the venv is made first when it is needed (Debian's python3 needs python3-venv for it)
      const venv = py === VENV_PYTHON && !existsSync(VENV_PYTHON)
        ? [...(quiet(sys, ['-c', 'import ensurepip']).status !== 0 && canApt() ? apt(['python3-venv']) : []), [sys, '-m', 'venv', join(ROOT, 'target', 'python-venv')]]
        : [];
      const stamp = join(ROOT, 'target', 'python-install.stamp');
      const src = Math.max(newest(join(ROOT, 'src')), newest(join(ROOT, 'python')), newest(join(ROOT, 'pyproject.toml')), newest(join(ROOT, 'Cargo.toml')));
      const fresh = existsSync(stamp) && statSync(stamp).mtimeMs >= src;
      add({
        name: 'Python package chemoswim[ray] + pytest', have: fresh ? 'installed' : null,
        install: py ? [...venv, [py, '-m', 'pip', 'install', '--quiet', '--disable-pip-version-check', '.[ray,test]'], ['touch', stamp]] : [],
        cannot: py ? null : 'no python3 found: the Python tests cannot run',
        note: py === VENV_PYTHON ? 'builds the extension with maturin, in target/python-venv (the system Python is externally managed)' : 'builds the extension with maturin',
      });
    }
  }
  return steps;
}

const show = (argv) => argv.join(' ');

/** Prints the plan, then installs what is missing. Throws (with a message naming the step) on failure. */
export function ensure({ purpose = 'test', check = false, log = console.log } = {}) {
  prepareEnv();
  const steps = plan(purpose);
  log(`prerequisites for npm ${purpose}:`);
  for (const s of steps) {
    const state = s.have ? `ok (${s.have})`
      : s.cannot ? `${s.optional ? 'skipped' : 'CANNOT INSTALL'}: ${s.cannot}`
        : `will install: ${s.install.map(show).join(' && ')}${s.note ? ` (${s.note})` : ''}`;
    log(`  ${s.name.padEnd(40)} ${state}`);
  }
  const blocked = steps.filter((s) => !s.have && s.cannot && !s.optional);
  if (blocked.length) throw new Error(`cannot continue: ${blocked.map((s) => `${s.name}: ${s.cannot}`).join('; ')}`);
  if (check) return steps;
  for (const s of steps) {
    if (s.have || s.install.length === 0) continue;
    for (const argv of s.install) {
      log(`$ ${show(argv)}`);
      const r = spawnSync(argv[0], argv.slice(1), { cwd: ROOT, stdio: 'inherit', env: process.env });
      if (r.status !== 0) {
        const msg = `installing ${s.name} failed: \`${show(argv)}\` exited with ${r.status ?? r.error?.message}`;
        if (s.optional) { log(`${msg} (optional: continuing without it)`); break; }
        throw new Error(msg);
      }
    }
    prepareEnv(); // a first `cargo install` creates ~/.cargo/bin
  }
  return steps;
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--for');
  const purpose = i > 0 ? process.argv[i + 1] : 'test';
  if (purpose !== 'test' && purpose !== 'start') {
    console.error(`install.mjs: --for must be "test" or "start" (got ${JSON.stringify(purpose)})`);
    process.exit(2);
  }
  try {
    ensure({ purpose, check: process.argv.includes('--check') });
  } catch (e) {
    console.error(`install.mjs: ${e.message}`);
    process.exit(1);
  }
}
