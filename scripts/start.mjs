// `npm start`: installs what is missing (wasm32 target, wasm-pack, node_modules), builds pkg/ when
// the Rust sources changed, and serves the demo on http://localhost:8080.
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, serve } from './serve.mjs';
import { build } from './build.mjs';

const run = (cmd, args) => spawnSync(cmd, args, { cwd: ROOT, encoding: 'utf8' });
function must(cmd, args) {
  console.log(`$ ${cmd} ${args.join(' ')}`);
  const r = spawnSync(cmd, args, { cwd: ROOT, stdio: 'inherit' });
  if (r.status !== 0) { console.error(`${cmd} failed`); process.exit(1); }
}

const targets = run('rustup', ['target', 'list', '--installed']);
if (targets.status !== 0) { console.error('rustup not found: install Rust from https://rustup.rs'); process.exit(1); }
if (!targets.stdout.includes('wasm32-unknown-unknown')) must('rustup', ['target', 'add', 'wasm32-unknown-unknown']);
if (run('wasm-pack', ['--version']).status !== 0) must('cargo', ['install', 'wasm-pack']);
if (!existsSync(join(ROOT, 'node_modules'))) must('npm', [existsSync(join(ROOT, 'package-lock.json')) ? 'ci' : 'install']);
build();
await serve({ port: +(process.env.PORT ?? 8080), host: process.env.HOST ?? '127.0.0.1' });
