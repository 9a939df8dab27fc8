// `npm test`: every test of the project, in order, stopping at the first failure. It first installs
// what is missing (scripts/install.mjs, shared with `npm start` and `.ci/run`), then runs:
//   1. cargo test                          native library and CLI (the `test` profile: no LTO)
//   1b. python -m pytest tests/python       Python package (installed by scripts/install.mjs)
//   2. wasm-pack test --node -- --lib --test golden   the SDK surface (src/wasm/tests.rs) and tests/golden.rs in WASM
//   3. wasm-pack build (skipped when pkg/ is newer than the Rust sources)
//   4. node --test tests/js/                package import in Node ESM, worker protocol
//   5. tsc --noEmit                         the .d.ts files against tests/ts/usage.ts
//   6. typedoc --emit none                  the API reference from the .d.ts files, warnings as errors
//   7. node --test tests/npm/               the packed tarball installed into fresh projects: Vite dev and
//                                           build, webpack 5, Node ESM (pages run in Chromium)
//   8. node --test tests/browser/           demo, embed, training, crash recovery, frame times (Chromium)
// Skip steps with CHEMOSWIM_SKIP=cargo,wasm-test,... (names as printed).
import { spawnSync } from 'node:child_process';
import { ensure, pythonFor } from './install.mjs';

try {
  ensure({ purpose: 'test' });
} catch (e) {
  console.error(`npm test: ${e.message}`);
  process.exit(1);
}
// imported after the install: build.mjs and serve.mjs need nothing from node_modules, but the steps do
const { ROOT } = await import('./serve.mjs');
const { build } = await import('./build.mjs');

const skip = new Set((process.env.CHEMOSWIM_SKIP ?? '').split(',').filter(Boolean));
const node = process.execPath;
const steps = [
  ['cargo', 'cargo', ['test']],
  ['python', pythonFor() ?? 'python3', ['-m', 'pytest', 'tests/python', '-q'], { CHEMOSWIM_BIN: 'target/debug/chemoswim' }],
  ['wasm-test', 'wasm-pack', ['test', '--node', '--', '--lib', '--test', 'golden']],
  ['wasm-build', () => build()],
  ['node', node, ['--test', 'tests/js/']],
  ['tsc', node, ['node_modules/typescript/bin/tsc', '--noEmit', '-p', 'tests/ts/tsconfig.json']],
  ['typedoc', node, ['tools/api-docs/node_modules/typedoc/bin/typedoc', '--emit', 'none']],
  ['npm', node, ['--test', '--test-concurrency=1', 'tests/npm/']],
  ['browser', node, ['--test', '--test-concurrency=1', 'tests/browser/']],
];

const t0 = Date.now();
const times = [];
for (const [name, cmd, args, env] of steps) {
  if (skip.has(name)) { console.log(`\n=== ${name}: skipped (CHEMOSWIM_SKIP)`); continue; }
  const t = Date.now();
  console.log(`\n=== ${name}: ${typeof cmd === 'function' ? 'build' : `${cmd === node ? 'node' : cmd} ${args.join(' ')}`}`);
  if (typeof cmd === 'function') {
    try { cmd(); } catch (e) { console.error(e.message); process.exit(1); }
  } else {
    const r = spawnSync(cmd, args, { cwd: ROOT, stdio: 'inherit', env: { ...process.env, ...env } });
    if (r.status !== 0) {
      console.error(`\n=== ${name} FAILED (exit ${r.status ?? r.error})`);
      process.exit(1);
    }
  }
  times.push(`${name} ${((Date.now() - t) / 1000).toFixed(0)} s`);
}
console.log(`\n=== all tests passed in ${((Date.now() - t0) / 1000).toFixed(0)} s (${times.join(', ')})`);
