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

// One benchSteps call runs `steps` control steps from the benchmark's initial state, exactly the
// sequence `chemoswim bench` runs natively; with --native both run the same number of steps.
function measure(robot, hinges, steps) {
  benchSteps(robot, hinges, 20); // warm up the JIT
  const t0 = performance.now(), c0 = process.cpuUsage();
  const solves = benchSteps(robot, hinges, steps);
  const wall = (performance.now() - t0) / 1000, c = process.cpuUsage(c0);
  return { steps, steps_per_s: steps / wall, cpu_steps_per_s: steps / ((c.user + c.system) / 1e6), solves_per_step: solves / steps };
}

let native = null;
if (process.argv.includes('--native')) {
  const r = spawnSync('cargo', ['run', '--release', '--quiet', '--', 'bench', '--json', '--seconds', String(seconds)], { cwd: ROOT, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });
  native = r.status === 0 ? JSON.parse(r.stdout) : { error: `cargo run -- bench failed (exit ${r.status})` };
}
// without --native: about `seconds` of work at typical WASM rates
const count = (key, typical) => Math.max(200, Math.round(native?.[key] ? native[key] * seconds : typical * seconds));
const chain = measure('flagellar', 9, count('chain_steps_per_s', 3000));
const ring = measure('ameboid', 20, count('ring_steps_per_s', 2000));
const sizes = Object.fromEntries(readdirSync(join(ROOT, 'pkg')).filter((f) => f.endsWith('.wasm')).map((f) => {
  const b = readFileSync(join(ROOT, 'pkg', f));
  return [f, { bytes: b.length, gzip_bytes: gzipSync(b, { level: 9 }).length }];
}));
const report = { wasm: { chain_steps_per_s: chain.steps_per_s, ring_steps_per_s: ring.steps_per_s, chain_cpu_steps_per_s: chain.cpu_steps_per_s, ring_cpu_steps_per_s: ring.cpu_steps_per_s, steps: [chain.steps, ring.steps], solves_per_step: [chain.solves_per_step, ring.solves_per_step] }, sizes };
if (native) {
  report.native = native.error ? native : { chain_steps_per_s: native.chain_steps_per_s, ring_steps_per_s: native.ring_steps_per_s };
  if (!native.error) report.native_over_wasm = { chain: native.chain_steps_per_s / chain.steps_per_s, ring: native.ring_steps_per_s / ring.steps_per_s };
}

if (process.argv.includes('--json')) console.log(JSON.stringify(report, null, 2));
else {
  console.log(`WASM (Node ${process.versions.node}, simd128): chain N=9 ${chain.steps_per_s.toFixed(0)} control steps/s, ring N=20 ${ring.steps_per_s.toFixed(0)} control steps/s`);
  if (report.native?.chain_steps_per_s) console.log(`native: chain ${report.native.chain_steps_per_s.toFixed(0)}, ring ${report.native.ring_steps_per_s.toFixed(0)} control steps/s; native/wasm = ${report.native_over_wasm.chain.toFixed(2)}x (chain), ${report.native_over_wasm.ring.toFixed(2)}x (ring)`);
  for (const [f, s] of Object.entries(sizes)) console.log(`pkg/${f}: ${(s.bytes / 1024).toFixed(0)} KiB, gzip -9 ${(s.gzip_bytes / 1024).toFixed(0)} KiB`);
}
