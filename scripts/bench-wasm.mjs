// Control steps per second of the WASM build in Node (chain N=9, ring N=20, the native benchmark's
// scene and actions), optionally next to `cargo run --release -- bench --json`, and the gzipped size
// of pkg/*.wasm.
//   node scripts/bench-wasm.mjs [--seconds 2] [--native] [--json]
import { readFileSync, readdirSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { ROOT } from './serve.mjs';
import { init, benchSteps } from '../www/sdk/node.js';

const arg = (name, d) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : d; };
const seconds = +arg('--seconds', 2);
await init();

function measure(robot, hinges) {
  benchSteps(robot, hinges, 5); // warm up
  let steps = 0, solves = 0;
  const t0 = performance.now();
  let batch = 5;
  while (performance.now() - t0 < seconds * 1000) {
    solves += benchSteps(robot, hinges, batch);
    steps += batch;
    batch = Math.min(batch * 2, 200);
  }
  const s = (performance.now() - t0) / 1000;
  return { steps_per_s: steps / s, solves_per_step: solves / steps };
}

const chain = measure('flagellar', 9);
const ring = measure('ameboid', 20);
const sizes = Object.fromEntries(readdirSync(join(ROOT, 'pkg')).filter((f) => f.endsWith('.wasm')).map((f) => {
  const b = readFileSync(join(ROOT, 'pkg', f));
  return [f, { bytes: b.length, gzip_bytes: gzipSync(b, { level: 9 }).length }];
}));
const report = { wasm: { chain_steps_per_s: chain.steps_per_s, ring_steps_per_s: ring.steps_per_s, solves_per_step: [chain.solves_per_step, ring.solves_per_step] }, sizes };

if (process.argv.includes('--native')) {
  const r = spawnSync('cargo', ['run', '--release', '--quiet', '--', 'bench', '--json'], { cwd: ROOT, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });
  if (r.status === 0) {
    const n = JSON.parse(r.stdout);
    report.native = { chain_steps_per_s: n.chain_steps_per_s, ring_steps_per_s: n.ring_steps_per_s };
    report.native_over_wasm = { chain: n.chain_steps_per_s / chain.steps_per_s, ring: n.ring_steps_per_s / ring.steps_per_s };
  } else report.native = { error: `cargo run -- bench failed (exit ${r.status})` };
}

if (process.argv.includes('--json')) console.log(JSON.stringify(report, null, 2));
else {
  console.log(`WASM (Node ${process.versions.node}, simd128): chain N=9 ${chain.steps_per_s.toFixed(0)} control steps/s, ring N=20 ${ring.steps_per_s.toFixed(0)} control steps/s`);
  if (report.native?.chain_steps_per_s) console.log(`native: chain ${report.native.chain_steps_per_s.toFixed(0)}, ring ${report.native.ring_steps_per_s.toFixed(0)} control steps/s; native/wasm = ${report.native_over_wasm.chain.toFixed(2)}x (chain), ${report.native_over_wasm.ring.toFixed(2)}x (ring)`);
  for (const [f, s] of Object.entries(sizes)) console.log(`pkg/${f}: ${(s.bytes / 1024).toFixed(0)} KiB, gzip -9 ${(s.gzip_bytes / 1024).toFixed(0)} KiB`);
}
