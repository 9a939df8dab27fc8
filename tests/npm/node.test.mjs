// The packed tarball installed into a fresh project and imported by name from a Node ESM script:
// `init()`, `Simulation.load` of a preset driven by pretrained policies, `step`, `metrics`.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { pack, project, tempDir, run, cleanup } from './helpers.mjs';

const SCRIPT = `import { init, presets, Simulation } from 'chemoswim';
import { createClient } from 'chemoswim/worker';
await init();
const sim = await Simulation.load('S4');
const before = sim.nodes();
sim.step(20);
const after = sim.nodes();
const m = sim.metrics();
console.log(JSON.stringify({ presets: presets().length, steps: m.steps, time: m.time, moved: Math.max(...after.map((v, i) => Math.abs(v - before[i]))), client: typeof createClient }));
`;

test('a Node ESM script imports the installed package, loads a preset and steps it', { timeout: 120000 }, async () => {
  const packDir = tempDir('pack');
  const { tarball } = pack(packDir);
  const dir = project('node', tarball, { 'main.mjs': SCRIPT });
  try {
    const out = JSON.parse((await run(process.execPath, [join(dir, 'main.mjs')], { cwd: dir })).trim().split('\n').pop());
    assert.ok(out.presets >= 13, `presets: ${out.presets}`);
    assert.equal(out.steps, 20);
    assert.ok(out.time > 0);
    assert.ok(out.moved > 1e-3, `the robot moved (max node displacement ${out.moved})`);
    assert.equal(out.client, 'function', 'chemoswim/worker imports in Node');
  } finally {
    cleanup(dir, packDir);
  }
});
